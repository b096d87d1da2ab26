"""3-D circuits (elevation, slope, banking) from the XML ribbon format of the fastest-lap
project's track database: ``<circuit format="discrete" type="closed" dimensions="3">``.

Found by name on the track search path (``<name>.xml``, case-insensitive) or opened by path.
The file's frame has z down and y to the south; aerokit's has z up (docs/modelling-choices.md,
"Three-dimensional roads"): x stays, y and z change sign, the heading is minus the file's yaw,
and slope (the file's pitch, positive uphill) and banking (its roll, positive with the right edge
lower) keep their sign.

Parsed with the standard library's XML parser after refusing any DOCTYPE or ENTITY declaration:
without them the parser expands no entities and fetches nothing, so a hostile file can neither
inflate itself nor read other files.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from aerokit import RibbonTrack, Track, TrackError, TrackInfo, TrackSource, hookimpl

from .csv_track import MAX_SPACING, check_crossings, searched_for, track_file, track_files

MAX_BYTES = 64_000_000  # bytes; larger files are not track files
MAX_ANGLE = 0.5  # rad (29 deg): steeper slope or banking is not a road
FORMAT = ('a 3-D track file is XML: <circuit format="discrete" type="closed" dimensions="3"> with '
          '<data number_of_points="N"> holding comma-separated arrays of N values: arclength, '
          'centerline/x, centerline/y, centerline/z, nl, nr, yaw, pitch, roll')


def _root(path: Path) -> ET.Element:
    try:
        size = path.stat().st_size
        if size > MAX_BYTES:
            raise TrackError(f"{path}: {size / 1e6:.0f} MB is too large for a track file (at most "
                             f"{MAX_BYTES / 1e6:.0f} MB)")
        raw = path.read_bytes()
    except OSError as exc:
        raise TrackError(f"{path}: cannot read the track file: {exc}") from None
    if re.search(rb"<!\s*(DOCTYPE|ENTITY)", raw, re.IGNORECASE):
        raise TrackError(f"{path}: DOCTYPE and ENTITY declarations are not allowed in a track file (they "
                         "can expand or fetch content); remove them")
    try:
        return ET.fromstring(raw)
    except ET.ParseError as exc:
        raise TrackError(f"{path}: not well-formed XML: {exc}; {FORMAT}") from None


def _array(path: Path, data: ET.Element, field: str, n: int) -> np.ndarray:
    el = data.find(field)
    if el is None or el.text is None or not el.text.strip():
        raise TrackError(f"{path}: field data/{field} is missing; {FORMAT}")
    try:
        vals = np.array([float(v) for v in el.text.split(",")])
    except ValueError:
        bad = next(v for v in el.text.split(",") if not _is_number(v))
        raise TrackError(f"{path}: field data/{field}: {bad.strip()[:40]!r} is not a number") from None
    if vals.size != n:
        raise TrackError(f"{path}: field data/{field} has {vals.size} values; number_of_points says {n}")
    if not np.isfinite(vals).all():
        i = int(np.argmin(np.isfinite(vals)))
        raise TrackError(f"{path}: field data/{field}: value {i + 1} is {vals[i]}; values must be finite")
    return vals


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def read_ribbon(path: Path) -> dict[str, np.ndarray | float | int]:
    """Read and check a 3-D track file; the arrays in aerokit's frame (z up), and its length."""
    root = _root(path)
    if root.tag != "circuit" or root.get("dimensions") != "3" or root.get("type", "closed") != "closed":
        found = f"<{root.tag} " + " ".join(f'{k}="{v}"' for k, v in root.attrib.items()) + ">"
        raise TrackError(f"{path}: the root element is {found}; expected <circuit type=\"closed\" "
                         f"dimensions=\"3\">; {FORMAT}")
    data = root.find("data")
    if data is None:
        raise TrackError(f"{path}: no <data> element; {FORMAT}")
    try:
        n = int(data.get("number_of_points", ""))
    except ValueError:
        raise TrackError(f"{path}: data/number_of_points must be a whole number (got "
                         f"{data.get('number_of_points')!r})") from None
    if n < 10:
        raise TrackError(f"{path}: data/number_of_points is {n}; a closed track needs at least 10 points")
    a = {f: _array(path, data, f, n) for f in ("arclength", "centerline/x", "centerline/y", "centerline/z",
                                                "nl", "nr", "yaw", "pitch", "roll")}
    s = a["arclength"]
    ds = np.diff(s)
    if abs(s[0]) > 1e-9 or np.any(ds <= 0):
        i = int(np.argmax(ds <= 0)) + 1 if np.any(ds <= 0) else 0
        raise TrackError(f"{path}: field data/arclength must start at 0 and increase (value {i + 1} is "
                         f"{s[i]:g} m)")
    header = root.find("header/track_length")
    if header is not None and header.text and header.text.strip():
        try:
            length = float(header.text)
        except ValueError:
            raise TrackError(f"{path}: header/track_length: {header.text.strip()[:40]!r} is not a number") from None
        if not (math.isfinite(length) and length > s[-1]):
            raise TrackError(f"{path}: header/track_length ({length:g} m) must be finite and beyond the last "
                             f"arclength ({s[-1]:g} m): the last point connects back to the first")
    else:
        length = float(s[-1] + np.median(ds))
    gaps = np.append(ds, length - s[-1])
    if gaps.max() > MAX_SPACING:
        i = int(np.argmax(gaps))
        raise TrackError(f"{path}: points {i + 1} and {(i + 1) % n + 1} are {gaps.max():.0f} m apart; resample "
                         f"the centre line to at most {MAX_SPACING:.0f} m spacing")
    for f in ("nl", "nr"):
        if np.any(a[f] <= 0):
            i = int(np.argmin(a[f]))
            raise TrackError(f"{path}: field data/{f}: value {i + 1} is {a[f][i]:g} m; widths must be > 0 m")
    for f in ("pitch", "roll"):
        if np.abs(a[f]).max() > MAX_ANGLE:
            i = int(np.argmax(np.abs(a[f])))
            raise TrackError(f"{path}: field data/{f}: value {i + 1} is {a[f][i]:g} rad; at most {MAX_ANGLE} rad "
                             f"({math.degrees(MAX_ANGLE):.0f} deg) either way is allowed (values in radians)")
    bridges = 0
    decl = root.find("header/bridges")
    if decl is not None and decl.text:
        try:
            bridges = int(decl.text)
        except ValueError:
            raise TrackError(f"{path}: header/bridges must be a whole number (got {decl.text.strip()!r})") from None
    x, y = a["centerline/x"], -a["centerline/y"]  # the file's y points south, z down
    check_crossings(path, np.column_stack([x, y]), bridges)
    return {"s": s, "length": length, "x": x, "y": y, "elevation": -a["centerline/z"], "heading": -a["yaw"],
            "slope": a["pitch"], "banking": a["roll"], "width_left": a["nl"], "width_right": a["nr"]}


class RibbonXMLSource(TrackSource):
    summary = "3-D circuits (elevation, slope, banking) from ribbon XML files on the track search path"

    def available(self, search_path: Sequence[Path]) -> list[TrackInfo]:
        return [TrackInfo(name=f.stem, source="ribbon_xml", location=str(f)) for f in track_files(search_path, ".xml")]

    def open(self, ref: str, search_path: Sequence[Path], *, smoothing: float) -> Track | None:
        path = track_file(ref, search_path, ".xml")
        if path is None:
            return None
        d = read_ribbon(path)
        return RibbonTrack(name=path.stem, smoothing=smoothing, origin=str(path.resolve()), **d)

    def searched(self, ref: str, search_path: Sequence[Path]) -> list[str]:
        return searched_for(ref, search_path, ".xml")


@hookimpl
def aerokit_register_tracks(registry):
    """Register the ``ribbon_xml`` source."""
    registry.add_track_source("ribbon_xml", RibbonXMLSource())
