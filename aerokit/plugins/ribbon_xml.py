"""3-D circuits (elevation, slope, banking) from the XML ribbon format of the fastest-lap
project's track database: ``<circuit format="discrete" type="closed" dimensions="3">``.

Found by name on the track search path (``<name>.xml``, case-insensitive) or opened by path.
The file's frame has z down and y to the south; aerokit's has z up (docs/modelling-choices.md,
"Three-dimensional roads"): x stays, y and z change sign, the heading is minus the file's yaw,
and slope (the file's pitch, positive uphill) and banking (its roll, positive with the right edge
lower) keep their sign.

Parsed by ``defusedxml``, whose parser refuses a DOCTYPE, an ENTITY declaration and an external
reference as it meets them, in any encoding (a check of the raw bytes misses a UTF-16 file): a
hostile file can neither inflate itself nor read other files. Read as :mod:`.track_files` says
(a regular file within its caps). Before a ribbon is built, its heading, slope and distance are
checked against its x, y, z points (:func:`check_geometry`), and its crossings as a CSV line's.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path

import defusedxml.ElementTree as SafeET
import numpy as np
from defusedxml import DefusedXmlException

from aerokit import RibbonTrack, Track, TrackError, TrackInfo, TrackSource, hookimpl

from .crossings import bridge_warning, check_crossings
from .csv_track import MAX_SPACING
from .track_files import MAX_BYTES, check_size, described, read_bytes, searched_for, track_file, track_files

__all__ = ["MAX_BYTES", "MAX_ANGLE", "RibbonXMLSource", "check_geometry", "read_ribbon"]

MAX_ANGLE = 0.5  # rad (29 deg): steeper slope or banking is not a road
#: the file's heading may differ from the direction of its x-y points by this much (deg), both averaged
#: over HEADING_WINDOW: 0.12 deg on the four real files, 0.84 on the generated quickstart-3d
HEADING_TOLERANCE = 3.0
HEADING_WINDOW = 40.0  # m
#: its slope from that of its z points (deg, over the neighbouring points): 0.20 deg on the real files
SLOPE_TOLERANCE = 1.0
#: its distance from the 3-D distance along its points, as a share of the lap: 0.13 % on the real files
DISTANCE_TOLERANCE = 0.01
FORMAT = ('a 3-D track file is XML: <circuit format="discrete" type="closed" dimensions="3"> with '
          '<data number_of_points="N"> holding comma-separated arrays of N values: arclength, '
          'centerline/x, centerline/y, centerline/z, nl, nr, yaw, pitch, roll')


def _root(path: Path) -> ET.Element:
    raw = read_bytes(path)
    try:
        return SafeET.fromstring(raw, forbid_dtd=True)
    except DefusedXmlException:
        raise TrackError(f"{path}: DOCTYPE and ENTITY declarations and external references are not allowed in a "
                         "track file (they can expand or fetch content); remove them") from None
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
        raise TrackError(f"{path}: field data/{field}: value {el.text.split(',').index(bad) + 1} "
                         f"({described(bad)}) is not a number") from None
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


def read_ribbon(path: Path, *, bridges: int | None = None,
                warnings: list[str] | None = None) -> dict[str, np.ndarray | float | int]:
    """Read and check a 3-D track file; the arrays in aerokit's frame (z up), and its length.

    ``bridges``: the bridges the run config declares, instead of the file's ``header/bridges``;
    with neither, crossings that are bridges are accepted and a warning is appended to ``warnings``.
    """
    root = _root(path)
    if root.tag != "circuit" or root.get("dimensions") != "3" or root.get("type", "closed") != "closed":
        found = " ".join([described(root.tag)] + [f"{described(k)}={described(v)}" for k, v in root.attrib.items()])
        raise TrackError(f"{path}: the root element is {found}; expected <circuit type=\"closed\" "
                         f"dimensions=\"3\">; {FORMAT}")
    data = root.find("data")
    if data is None:
        raise TrackError(f"{path}: no <data> element; {FORMAT}")
    try:
        n = int(data.get("number_of_points", ""))
    except ValueError:
        raise TrackError(f"{path}: data/number_of_points must be a whole number (got "
                         f"{described(data.get('number_of_points', ''))})") from None
    if n < 10:
        raise TrackError(f"{path}: data/number_of_points is {n}; a closed track needs at least 10 points")
    check_size(path, points=n)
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
            raise TrackError(f"{path}: header/track_length: {described(header.text)} is not a number") from None
        if not (math.isfinite(length) and length > s[-1]):
            raise TrackError(f"{path}: header/track_length ({length:g} m) must be finite and beyond the last "
                             f"arclength ({s[-1]:g} m): the last point connects back to the first")
    else:
        length = float(s[-1] + np.median(ds))
    check_size(path, length=length)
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
    declared = "the run config (track.bridges)" if bridges is not None else "the file"
    decl = root.find("header/bridges")
    if bridges is None and decl is not None and decl.text and decl.text.strip():
        try:
            bridges = int(decl.text)
        except ValueError:
            bridges = -1
        if bridges < 0:
            raise TrackError(f"{path}: header/bridges must be a whole number >= 0 (got {described(decl.text)})")
    x, y, z = a["centerline/x"], -a["centerline/y"], -a["centerline/z"]  # the file's y points south, z down
    heading = -a["yaw"]
    check_geometry(path, s, length, x, y, z, heading, a["pitch"])
    xy = np.column_stack([x, y])
    found = check_crossings(path, xy, bridges, declared=declared)
    if found and bridges is None and warnings is not None:
        warnings.append(bridge_warning(path, xy, found, f"<bridges>{len(found)}</bridges> in the file's header, or "
                                                        f"bridges = {len(found)} in [track] of the run config"))
    return {"s": s, "length": length, "x": x, "y": y, "elevation": z, "heading": heading,
            "slope": a["pitch"], "banking": a["roll"], "width_left": a["nl"], "width_right": a["nr"]}


def check_geometry(path, s: np.ndarray, length: float, x: np.ndarray, y: np.ndarray, z: np.ndarray,
                   heading: np.ndarray, slope: np.ndarray) -> dict[str, float]:
    """Refuse a ribbon whose distance, heading or slope disagree with its points; return the largest
    deviations (``distance`` as a share of the lap, ``heading`` and ``slope`` in deg).

    Arrays in aerokit's frame (z up, heading from x towards y), the points of a closed lap at
    distances ``s``. The distance is compared with the 3-D distance along the points (at every
    point and round the lap; the first point beyond the tolerance is named); the heading's unit
    vector, averaged over HEADING_WINDOW, with the chord over that window; the slope with that of
    the chord from the point before to the one after. Tolerances: DISTANCE_TOLERANCE,
    HEADING_TOLERANCE, SLOPE_TOLERANCE.
    """
    n = s.size
    p = np.column_stack([x, y, z])
    step = np.linalg.norm(np.diff(np.vstack([p, p[:1]]), axis=0), axis=1)
    along = np.concatenate([[0.0], np.cumsum(step)])
    off = np.abs(np.append(s, length) - along) / length
    i = int(np.argmax(off > DISTANCE_TOLERANCE))  # the first point beyond it (they add up along the lap)
    if off[i] > DISTANCE_TOLERANCE:
        where = (f"field data/arclength: at point {i + 1} it is {s[i]:.1f} m" if i < n
                 else f"header/track_length: the lap is {length:.1f} m")
        raise TrackError(f"{path}: {where}, but the 3-D distance along the centre line's x, y, z points is "
                         f"{along[i]:.1f} m, {100 * off[i]:.1f} % of the lap apart (at most "
                         f"{100 * DISTANCE_TOLERANCE:g} % is allowed)")
    k = min(max(int(round(HEADING_WINDOW / 2 / (length / n))), 1), n // 4)
    chord = np.roll(p[:, :2], -k, axis=0) - np.roll(p[:, :2], k, axis=0)
    u = np.exp(1j * heading)
    ext = np.concatenate([u[n - k:], u, u[:k]])
    total = np.concatenate([[0.0], np.cumsum(ext)])
    mean = total[2 * k + 1:2 * k + 1 + n] - total[:n] - 0.5 * (ext[:n] + ext[2 * k:2 * k + n])  # trapezoid
    turn = np.degrees(np.abs(np.angle((chord[:, 0] + 1j * chord[:, 1]) * np.conj(mean))))
    i = int(np.argmax(turn))
    if turn[i] > HEADING_TOLERANCE:
        raise TrackError(f"{path}: field data/yaw: at point {i + 1} (s = {s[i]:.0f} m) the heading is {turn[i]:.1f} "
                         f"deg off the direction of the centre line's x-y points (both over {2 * k * length / n:.0f} "
                         f"m); at most {HEADING_TOLERANCE:g} deg is allowed (yaw is the heading, in radians)")
    rise = np.roll(p, -1, axis=0) - np.roll(p, 1, axis=0)
    grade = np.degrees(np.arctan2(rise[:, 2], np.hypot(rise[:, 0], rise[:, 1])))
    apart = np.abs(grade - np.degrees(slope))
    i = int(np.argmax(apart))
    if apart[i] > SLOPE_TOLERANCE:
        raise TrackError(f"{path}: field data/pitch: at point {i + 1} (s = {s[i]:.0f} m) the slope is "
                         f"{math.degrees(slope[i]):.1f} deg, but the centre line's z points climb {grade[i]:.1f} deg "
                         f"there ({apart[i]:.1f} deg apart); at most {SLOPE_TOLERANCE:g} deg is allowed (pitch is "
                         "positive uphill, in radians; z points down)")
    return {"distance": float(off.max()), "heading": float(turn.max()), "slope": float(apart.max())}


class RibbonXMLSource(TrackSource):
    summary = "3-D circuits (elevation, slope, banking) from ribbon XML files on the track search path"

    def available(self, search_path: Sequence[Path]) -> list[TrackInfo]:
        return [TrackInfo(name=f.stem, source="ribbon_xml", location=str(f)) for f in track_files(search_path, ".xml")]

    def open(self, ref: str, search_path: Sequence[Path], *, smoothing: float,
             bridges: int | None = None) -> Track | None:
        path = track_file(ref, search_path, ".xml")
        if path is None:
            return None
        warnings: list[str] = []
        d = read_ribbon(path, bridges=bridges, warnings=warnings)
        track = RibbonTrack(name=path.stem, smoothing=smoothing, origin=str(path.resolve()), **d)
        track.warnings = tuple(w.replace(str(path), path.name, 1) for w in warnings)
        return track

    def searched(self, ref: str, search_path: Sequence[Path]) -> list[str]:
        return searched_for(ref, search_path, ".xml")


@hookimpl
def aerokit_register_tracks(registry):
    """Register the ``ribbon_xml`` source."""
    registry.add_track_source("ribbon_xml", RibbonXMLSource())
