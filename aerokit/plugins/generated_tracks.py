"""Circuits of aerokit's own making, built from straights and arcs (no download needed).

Names it opens:

- ``quickstart``: a 1.2 km club circuit (hairpin, fast sweeper, chicane), 12 m wide.
- ``quickstart-3d``: the same circuit as a 3-D road (:func:`hillside`): 12 m of climb to a
  crest and back with a second, smaller rise, slopes up to about 3 deg, every corner banked
  into the turn (up to about 4 deg once the banking is blurred through the transitions).
- ``circle-R``: a circle of radius R metres, e.g. ``circle-60`` (12 m wide), for steady cornering.
- ``oval-L-R``: two straights of L metres joined by half circles of radius R, e.g. ``oval-1500-60``.
- ``figure8-R``: a figure of eight over a bridge, two loops of radius R metres joined by straights
  that cross at 60 deg, e.g. ``figure8-50`` (the crossing is a declared bridge, the rule of
  ``csv_track.check_crossings``).
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from aerokit import CentrelineTrack, RibbonTrack, Track, TrackInfo, TrackSource, hookimpl

from .csv_track import check_crossings

# (kind, length or radius, turn in degrees (left +)); "auto_x"/"auto_y" straights close the loop
QUICKSTART = [
    ("auto_x", 0.0, 0.0),        # main straight, east
    ("arc", 30.0, 90.0),         # turn 1, left
    ("straight", 150.0, 0.0),
    ("arc", 70.0, 90.0),         # fast left sweeper
    ("straight", 140.0, 0.0),
    ("arc", 20.0, -45.0),        # chicane, right
    ("arc", 20.0, 45.0),         # chicane, left
    ("straight", 110.0, 0.0),
    ("arc", 40.0, 90.0),
    ("auto_y", 0.0, 0.0),        # back straight, south
    ("arc", 45.0, 90.0),         # last corner onto the main straight
]


def _walk(segments, spacing: float = 2.0):
    """Points along the segments, starting at the origin heading east."""
    pts = [np.zeros(2)]
    heading = 0.0
    pos = np.zeros(2)
    for kind, size, turn in segments:
        if kind == "straight":
            n = max(int(math.ceil(size / spacing)), 1)
            for i in range(1, n + 1):
                pts.append(pos + size * i / n * np.array([math.cos(heading), math.sin(heading)]))
            pos = pts[-1]
        else:
            ang = math.radians(turn)
            n = max(int(math.ceil(abs(ang) * size / spacing)), 2)
            sign = 1.0 if ang > 0 else -1.0
            centre = pos + size * np.array([-math.sin(heading), math.cos(heading)]) * sign
            start = heading - sign * math.pi / 2
            for i in range(1, n + 1):
                a = start + ang * i / n
                pts.append(centre + size * np.array([math.cos(a), math.sin(a)]))
            heading += ang
            pos = pts[-1]
    return np.array(pts), heading


def build(segments, width: float) -> np.ndarray:
    """Close the loop by sizing the two 'auto' straights, then return the points (last != first)."""
    fixed = [s for s in segments if not s[0].startswith("auto")]
    _, total_turn = _walk(fixed)
    if not math.isclose(total_turn, 2 * math.pi, abs_tol=1e-9):
        raise ValueError("generated track segments must turn by 360 degrees in total")
    # displacement of everything except the auto straights, walked in order with zero-length autos
    heading = 0.0
    disp = np.zeros(2)
    dirs = {}
    for kind, size, turn in segments:
        if kind.startswith("auto"):
            dirs[kind] = np.array([math.cos(heading), math.sin(heading)])
        elif kind == "straight":
            disp += size * np.array([math.cos(heading), math.sin(heading)])
        else:
            ang = math.radians(turn)
            chord_dir = heading + ang / 2
            chord = 2 * size * abs(math.sin(ang / 2))
            disp += chord * np.array([math.cos(chord_dir), math.sin(chord_dir)])
            heading += ang
    M = np.column_stack([dirs["auto_x"], dirs["auto_y"]])
    lengths = np.linalg.solve(M, -disp)
    if np.any(lengths <= 10.0):
        raise ValueError("generated track does not close with positive straights")
    segs = []
    for kind, size, turn in segments:
        if kind == "auto_x":
            segs.append(("straight", float(lengths[0]), 0.0))
        elif kind == "auto_y":
            segs.append(("straight", float(lengths[1]), 0.0))
        else:
            segs.append((kind, size, turn))
    pts, _ = _walk(segs)
    return pts[:-1]


def figure_eight(radius: float, crossing: float = 60.0) -> np.ndarray:
    """Points of a figure of eight: from the crossing, a straight, a right-hand loop of ``radius``,
    a straight back through the crossing (``crossing`` deg to the first), a left-hand loop, and the
    straight back to the start. The loops' centres lie on the bisector, tangent to both straights."""
    half = math.radians(90.0 - crossing / 2)  # each straight's angle to the line of the two centres
    a = radius / math.tan(half)  # crossing to tangent point
    turn = 180.0 + 2 * math.degrees(half)
    pts, _ = _walk([("straight", a, 0.0), ("arc", radius, -turn), ("straight", 2 * a, 0.0),
                    ("arc", radius, turn), ("straight", a, 0.0)])
    c, s = math.cos(half), math.sin(half)
    pts = pts[:-1] @ np.array([[c, s], [-s, c]])  # start heading at +half, not east
    return np.roll(pts, -len(pts) // 8, axis=0)  # the lap starts on the right-hand loop, not at the crossing


def hillside(base: Track, name: str, *, climb: float = 12.0, rise: float = 2.0, banking_deg: float = 5.0,
             full_bank_radius: float = 30.0, transition: float = 15.0, smoothing: float = 5.0) -> RibbonTrack:
    """``base`` as a 3-D road: elevation ``climb``/2 (1 - cos 2 pi s/L) + ``rise`` sin 4 pi s/L
    (a crest half-way round and a smaller rise and dip), slope its gradient (uphill +), and every
    corner banked into the turn (its outer edge higher), by ``banking_deg`` at radii of
    ``full_bank_radius`` or less and in proportion to the curvature above, blurred over
    ``transition`` m (a Gaussian width) so that it turns over smoothly. The plan distance of
    ``base`` is taken as the road's distance: at these slopes they differ by under 0.15 %."""
    n = max(int(base.length / 2.0), 64)
    s = np.arange(n) * base.length / n
    x, y = base.position(s)
    w = 2 * np.pi / base.length
    z = climb / 2 * (1 - np.cos(w * s)) + rise * np.sin(2 * w * s)
    slope = np.arctan(climb / 2 * w * np.sin(w * s) + 2 * w * rise * np.cos(2 * w * s))
    # a left turn (curvature > 0) banked into it has its right edge higher: banking < 0 (ribbon_xml's sign)
    banking = -math.radians(banking_deg) * np.clip(base.curvature(s) * full_bank_radius, -1.0, 1.0)
    banking = _periodic_blur(banking, s[1] - s[0], transition)  # the banking turns over through the transitions
    return RibbonTrack(name=name, s=s, length=base.length, x=x, y=y, elevation=z, heading=base.heading(s),
                       slope=slope, banking=banking, width_left=base.width_left(s), width_right=base.width_right(s),
                       smoothing=smoothing, origin=f"generated:{name}")


def _periodic_blur(values: np.ndarray, spacing: float, width: float) -> np.ndarray:
    """``values`` on a closed loop of evenly spaced points, blurred by a Gaussian of ``width`` m."""
    f = np.fft.rfftfreq(values.size, d=spacing)
    return np.fft.irfft(np.fft.rfft(values) * np.exp(-2 * (np.pi * f * width) ** 2), n=values.size)


def oval(straight: float, radius: float) -> list:
    return [("straight", straight, 0.0), ("arc", radius, 180.0), ("straight", straight, 0.0), ("arc", radius, 180.0)]


class GeneratedTracks(TrackSource):
    summary = "circuits generated from straights and arcs: quickstart, quickstart-3d, circle-R, oval-L-R, figure8-R"
    WIDTH = 12.0

    def available(self, search_path: Sequence[Path]) -> list[TrackInfo]:
        return [TrackInfo(name="quickstart", source="generated", location="built in (1.2 km club circuit)"),
                TrackInfo(name="quickstart-3d", source="generated",
                          location="built in (the quick start as a 3-D road: a 12 m climb, banked corners)"),
                TrackInfo(name="circle-R", source="generated", location="built in (circle of radius R m)"),
                TrackInfo(name="oval-L-R", source="generated", location="built in (straights L m, half circles R m)"),
                TrackInfo(name="figure8-R", source="generated",
                          location="built in (figure of eight over a bridge, loops of R m)")]

    def open(self, ref: str, search_path: Sequence[Path], *, smoothing: float) -> Track | None:
        name = ref.strip().lower()
        half = self.WIDTH / 2
        if name == "quickstart-3d":
            return hillside(self.open("quickstart", search_path, smoothing=smoothing), name, smoothing=smoothing)
        if name == "quickstart":
            pts = build(QUICKSTART, self.WIDTH)
            sectors = ()
        elif m := re.fullmatch(r"circle-(\d+(?:\.\d+)?)", name):
            r = float(m.group(1))
            if r < 5:
                return None
            n = max(int(2 * math.pi * r / 2.0), 64)
            a = np.linspace(0, 2 * math.pi, n, endpoint=False)
            pts = np.column_stack([r * np.sin(a), r * (1 - np.cos(a))])
            sectors = ()
        elif m := re.fullmatch(r"oval-(\d+(?:\.\d+)?)-(\d+(?:\.\d+)?)", name):
            length, r = float(m.group(1)), float(m.group(2))
            if r < 5 or length <= 0:
                return None
            pts, _ = _walk(oval(length, r))
            pts = pts[:-1]
            sectors = ()
        elif m := re.fullmatch(r"figure8-(\d+(?:\.\d+)?)", name):
            r = float(m.group(1))
            if r < 15:
                return None
            pts = figure_eight(r)
            check_crossings(f"generated:{name}", pts, bridges=1)
            sectors = ()
        else:
            return None
        n = len(pts)
        return CentrelineTrack(name=name, xy=pts, width_right=np.full(n, half), width_left=np.full(n, half),
                               smoothing=smoothing, sectors=sectors, origin=f"generated:{name}")

    def searched(self, ref: str, search_path: Sequence[Path]) -> list[str]:
        return ["generated tracks: quickstart, quickstart-3d, circle-R (e.g. circle-60), oval-L-R (e.g. oval-1500-60), "
                "figure8-R (e.g. figure8-50)"]


@hookimpl
def aerokit_register_tracks(registry):
    """Register the ``generated`` track source."""
    registry.add_track_source("generated", GeneratedTracks())
