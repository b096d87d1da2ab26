"""GG diagram: operating points, the envelope, its area and limits (numpy only).

Points are (ay, ax): lateral (left +) and longitudinal (forward +) acceleration of the car, the
outputs ``ay`` and ``ax`` of the result, in m/s^2 or in g (divided by the run's gravity).

**Envelope** (:func:`envelope`): polar binning about the origin. The plane is cut into
``bins`` equal sectors of direction (default 72, 5 deg each), the envelope radius of a sector is
the largest distance from the origin of the points in it. A sector without points has no radius
(NaN): it is not measured, so it is neither drawn like a measured one nor counted in the area.
The envelope is the polygon through the sector centres at those radii; its **area** is
sum(r_i^2 * dtheta / 2) over the measured sectors, and ``coverage`` says how many sectors that is.
Unlike a convex hull this follows the dent of the diagram between pure braking and pure
cornering, which is where active aerodynamics gains (Section 6.2); :func:`hull_area` gives the
convex-hull area for comparison.

**Limits** (:func:`gg_summary`): the envelope radius at pure lateral acceleration (mean of the
measured sectors within ``pure_width`` of +-90 deg, left and right averaged, or the one side
measured), at pure braking and pure acceleration (within ``pure_width`` of -90/+90 deg of
longitudinal), and the **combined limits** of each quadrant: the mean radius over the directions
20-70 deg away from the axes, i.e. trail braking (lower quadrants, ax < 0) and acceleration out of
corners (upper, ax > 0). A limit whose directions hold no measured sector is NaN.
"""

from __future__ import annotations

import attrs
import numpy as np

from aerokit.core.results.record import Result

from .lap import gravity
from aerokit.core.results.sign import percent_difference


@attrs.frozen(kw_only=True, eq=False)
class GGPoints:
    """Lateral ``ay`` and longitudinal ``ax`` acceleration at the collocation points, in ``unit``."""

    ay: np.ndarray
    ax: np.ndarray
    unit: str


def gg_points(result: Result, unit: str = "g") -> GGPoints:
    """The GG operating points of a result, in ``"g"`` or ``"m/s^2"``."""
    if unit not in ("g", "m/s^2"):
        raise ValueError(f"unit must be 'g' or 'm/s^2' (got {unit!r})")
    f = 1.0 / gravity(result) if unit == "g" else 1.0
    return GGPoints(ay=np.asarray(result["ay"], float) * f, ax=np.asarray(result["ax"], float) * f, unit=unit)


@attrs.frozen(kw_only=True, eq=False)
class Envelope:
    """Outer envelope by polar binning: radius ``r`` at the sector-centre directions ``theta``
    (rad, measured from +ay, counter-clockwise towards +ax); NaN in a sector without points."""

    theta: np.ndarray
    r: np.ndarray
    unit: str

    @property
    def measured(self) -> np.ndarray:
        """Boolean mask of the sectors that hold points."""
        return ~np.isnan(self.r)

    @property
    def coverage(self) -> tuple[int, int]:
        """(measured sectors, all sectors)."""
        return int(self.measured.sum()), int(self.r.size)

    @property
    def area(self) -> float:
        """Σ r² Δθ / 2 over the measured sectors only."""
        return float(0.5 * np.sum(self.r[self.measured] ** 2) * (2 * np.pi / self.theta.size))

    def interpolated(self) -> np.ndarray:
        """The radius with the unmeasured sectors interpolated in angle from their measured
        neighbours: only for drawing the gaps as such (dotted), never for a figure."""
        have = self.measured
        if not np.any(have):
            return np.zeros_like(self.r)
        return np.interp(self.theta, self.theta[have], self.r[have], period=2 * np.pi)

    @property
    def ay(self) -> np.ndarray:
        return self.r * np.cos(self.theta)

    @property
    def ax(self) -> np.ndarray:
        return self.r * np.sin(self.theta)

    def closed(self) -> tuple[np.ndarray, np.ndarray]:
        """(ay, ax) of the polygon, first point repeated at the end (for plotting); NaN where a
        sector is not measured, so a plotted line has a gap there."""
        return np.append(self.ay, self.ay[0]), np.append(self.ax, self.ax[0])

    def gaps(self) -> tuple[np.ndarray, np.ndarray]:
        """(ay, ax) of the stretches of :meth:`closed` that are not measured, through the
        interpolated radius and NaN elsewhere (to draw them dotted)."""
        r = self.interpolated()
        gap = ~self.measured
        near = gap | np.roll(gap, 1) | np.roll(gap, -1)  # each gap joined to its measured ends
        r = np.where(near, r, np.nan)
        ay, ax = r * np.cos(self.theta), r * np.sin(self.theta)
        return np.append(ay, ay[0]), np.append(ax, ax[0])

    def mean_radius(self, centre_deg: float, half_width_deg: float) -> float:
        """Mean radius of the measured sectors within ``half_width_deg`` of ``centre_deg`` (NaN if none)."""
        d = (np.degrees(self.theta) - centre_deg + 180.0) % 360.0 - 180.0
        sel = (np.abs(d) <= half_width_deg + 1e-9) & self.measured
        if not np.any(sel):
            # narrower than a sector: the sector that holds the direction
            sel = np.zeros_like(sel)
            sel[int(np.radians(centre_deg) % (2 * np.pi) / (2 * np.pi) * self.r.size) % self.r.size] = True
            sel &= self.measured
        return float(np.mean(self.r[sel])) if np.any(sel) else float("nan")


def envelope(points: GGPoints, bins: int = 72) -> Envelope:
    """The polar-binned outer envelope of GG points (see the module docstring)."""
    theta_pts = np.mod(np.arctan2(points.ax, points.ay), 2 * np.pi)
    r_pts = np.hypot(points.ax, points.ay)
    idx = np.minimum((theta_pts / (2 * np.pi) * bins).astype(int), bins - 1)
    r = np.full(bins, np.nan)
    np.fmax.at(r, idx, r_pts)
    theta = (np.arange(bins) + 0.5) * 2 * np.pi / bins
    return Envelope(theta=theta, r=r, unit=points.unit)


def hull_area(points: GGPoints) -> float:
    """Area of the convex hull of the GG points (monotone chain), in unit^2."""
    pts = sorted(set(zip(points.ay.tolist(), points.ax.tolist())))
    if len(pts) < 3:
        return 0.0

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list = []
    upper: list = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    hull = np.array(lower[:-1] + upper[:-1])
    x, y = hull[:, 0], hull[:, 1]
    return float(0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def gg_summary(result: Result, unit: str = "g", bins: int = 72, pure_width: float = 10.0) -> dict:
    """Area and limits of the GG envelope, as plain data (see the module docstring)."""
    pts = gg_points(result, unit)
    env = envelope(pts, bins)
    sides = [env.mean_radius(0.0, pure_width), env.mean_radius(180.0, pure_width)]
    sides = [x for x in sides if x == x]
    lat = float(np.mean(sides)) if sides else float("nan")
    combined = {name: env.mean_radius(c, 25.0) for name, c in
                (("accel_left", 45.0), ("accel_right", 135.0), ("brake_right", 225.0), ("brake_left", 315.0))}
    return {
        "unit": unit,
        "area": env.area,
        "sectors_measured": env.coverage[0],
        "sectors": env.coverage[1],
        "hull_area": hull_area(pts),
        "pure_lateral": lat,
        "pure_braking": env.mean_radius(270.0, pure_width),
        "pure_acceleration": env.mean_radius(90.0, pure_width),
        "combined": combined,
        "combined_braking": 0.5 * (combined["brake_left"] + combined["brake_right"]),
        "combined_acceleration": 0.5 * (combined["accel_left"] + combined["accel_right"]),
        "max_lateral": float(np.max(np.abs(pts.ay))),
        "max_braking": float(max(-np.min(pts.ax), 0.0)),
        "max_acceleration": float(max(np.max(pts.ax), 0.0)),
    }


GG_KEYS = ("area", "hull_area", "pure_lateral", "pure_braking", "pure_acceleration", "combined_braking",
           "combined_acceleration", "max_lateral", "max_braking", "max_acceleration")


def gg_change(result: Result, baseline: Result, unit: str = "g") -> dict:
    """Relative change (%) of each GG figure of ``result`` against ``baseline``."""
    a, b = gg_summary(result, unit), gg_summary(baseline, unit)
    return {k: percent_difference(a[k], b[k]) for k in GG_KEYS}
