"""Corners: found from the curvature of the centre line, classified by mean cornering speed (numpy only).

Detection (:func:`detect_corners`), on the centre line the problem used (``result.track``,
sampled every ~2 m), with thresholds chosen on physical grounds rather than for one circuit:

1. **Smoothing.** The curvature is averaged over ``smoothing`` (default 20 m, about four car
   lengths), so that the spikes and wiggles of a digitised centre line that no car would follow
   do not count as corners.
2. **Curvature threshold with hysteresis.** A corner is a stretch of one sign of curvature whose
   radius falls below ``radius_on`` (default 250 m: at the 30-60 m/s of most corners that asks for
   0.4-1.5 g, i.e. the car is grip-limited) and which extends, on both sides, as long as the radius
   stays below ``radius_off`` (default 500 m). The two thresholds keep one long, uneven bend (whose
   radius strays above 250 m in the middle) in one piece, and mark start and end where the car
   starts and stops turning appreciably.
3. **Direction.** A change of the sign of curvature always ends a corner: a left-right flick is
   two corners, as on a circuit map.
4. **Merging close apexes.** Two corners of the same direction separated by less than
   ``merge_gap`` (default 25 m, under a second at any cornering speed, too short to straighten the
   car) are one corner with two apexes.
5. **Minimum corner.** A stretch that turns the heading by less than ``min_turn`` (default 15 deg)
   or is shorter than ``min_length`` (default 10 m) is a kink, not a corner.

Corners are numbered from the start line in the direction of travel; a corner that runs over the
start line comes last. The classification of Section 6.2 of the study uses the 33rd and 66th
percentiles of the corners' mean speeds (:func:`classify`): at or below the 33rd ``low``, at or
below the 66th ``medium``, above it ``high``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import attrs
import numpy as np

from aerokit.core.results.record import Result

from .lap import delta, lap_length, speed, time_at
from aerokit.core.results.sign import difference

CLASSES = ("low", "medium", "high")


@attrs.frozen(kw_only=True)
class Corner:
    """One corner. Distances along the centre line (m); ``end`` may exceed the lap length when the
    corner runs over the start line. ``direction`` is ``"left"`` or ``"right"``."""

    number: int
    start: float
    end: float
    apex: float  # distance of the largest curvature
    direction: str
    min_radius: float  # m, of the smoothed centre line
    turn_deg: float  # heading change over the corner, deg (absolute)

    @property
    def length(self) -> float:
        return self.end - self.start

    def contains(self, s: np.ndarray, lap: float) -> np.ndarray:
        """Boolean mask of the distances ``s`` that lie in this corner."""
        return np.mod(np.asarray(s, float) - self.start, lap) <= self.length


@attrs.frozen(kw_only=True)
class DetectionSettings:
    """Thresholds of :func:`detect_corners` (see the module docstring)."""

    smoothing: float = 20.0  # m
    radius_on: float = 250.0  # m
    radius_off: float = 500.0  # m
    merge_gap: float = 25.0  # m
    min_turn: float = 15.0  # deg
    min_length: float = 10.0  # m


def _moving_average_periodic(x: np.ndarray, width: int) -> np.ndarray:
    if width <= 1:
        return x.copy()
    k = np.ones(width) / width
    pad = width // 2
    ext = np.concatenate([x[-pad:], x, x[:width - pad - 1]]) if pad else np.concatenate([x, x[:width - 1]])
    return np.convolve(ext, k, mode="valid")[: x.size]


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) index of each run of True in a non-periodic boolean array."""
    d = np.diff(np.concatenate([[0], mask.astype(int), [0]]))
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1))


def curvature(track_s: np.ndarray, kappa: np.ndarray, lap: float, smoothing: float) -> tuple[np.ndarray, np.ndarray]:
    """The centre-line curvature resampled to a uniform grid and smoothed over ``smoothing`` metres."""
    n = max(int(round(lap / max(np.median(np.diff(track_s)), 0.5))), 8)
    s = np.arange(n) * lap / n
    k = np.interp(s, track_s, kappa, period=lap)
    return s, _moving_average_periodic(k, max(int(round(smoothing / (lap / n))), 1))


def detect_corners(result: Result, settings: DetectionSettings | None = None) -> list[Corner]:
    """The corners of the result's track (see the module docstring for the method and defaults)."""
    return detect_corners_on(result.track.s, result.track.kappa, lap_length(result), settings)


def detect_corners_on(track_s: np.ndarray, kappa: np.ndarray, lap: float,
                      settings: DetectionSettings | None = None) -> list[Corner]:
    """:func:`detect_corners` on a bare curvature profile ``kappa(track_s)`` of a closed lap ``lap`` m long."""
    cfg = settings or DetectionSettings()
    s, k = curvature(np.asarray(track_s, float), np.asarray(kappa, float), lap, cfg.smoothing)
    ds = lap / s.size
    k_on, k_off = 1.0 / cfg.radius_on, 1.0 / cfg.radius_off
    if np.all(np.abs(k) > k_off) and np.all(np.sign(k) == np.sign(k[0])):  # the whole lap is one bend
        return [_corner(0, s, k, np.arange(s.size), ds, start=0.0, end=lap)] if np.max(np.abs(k)) > k_on else []
    # rotate so index 0 lies on a straight: no corner is cut by the array's ends
    shift = int(np.argmin(np.abs(k)))
    kr = np.roll(k, -shift)
    segs: list[tuple[int, int, float]] = []  # first, last index (rotated) and sign
    for sign in (1.0, -1.0):
        for a, b in _runs(sign * kr > k_off):
            if np.max(sign * kr[a:b + 1]) > k_on:
                segs.append((a, b, sign))
    segs.sort()
    merged: list[list] = []
    for a, b, sign in segs:
        if merged and merged[-1][2] == sign and (a - merged[-1][1] - 1) * ds < cfg.merge_gap:
            merged[-1][1] = b
        else:
            merged.append([a, b, sign])
    if (len(merged) > 1 and merged[0][2] == merged[-1][2]
            and (merged[0][0] + s.size - merged[-1][1] - 1) * ds < cfg.merge_gap):  # across the rotation seam
        first, last = merged.pop(0), merged.pop()
        merged.append([last[0], first[1] + s.size, first[2]])
    corners = []
    for a, b, _sign in merged:
        idx = (np.arange(a, b + 1) + shift) % s.size
        start = ((a + shift) % s.size) * ds
        c = _corner(0, s, k, idx, ds, start=start - 0.5 * ds, end=start + (b - a + 0.5) * ds)
        if c.turn_deg >= cfg.min_turn and c.length >= cfg.min_length:
            corners.append(c)
    corners = [attrs.evolve(c, start=c.start % lap, end=c.start % lap + c.length) for c in corners]
    corners.sort(key=lambda c: c.start)
    return [attrs.evolve(c, number=i + 1) for i, c in enumerate(corners)]


def _corner(number: int, s: np.ndarray, k: np.ndarray, idx: np.ndarray, ds: float, *, start: float,
            end: float) -> Corner:
    i_apex = idx[int(np.argmax(np.abs(k[idx])))]
    kmax = float(np.abs(k[i_apex]))
    return Corner(number=number, start=float(start), end=float(end), apex=float(s[i_apex]),
                  direction="left" if k[i_apex] > 0 else "right", min_radius=1.0 / kmax if kmax > 0 else math.inf,
                  turn_deg=float(abs(np.sum(k[idx]) * ds) * 180.0 / math.pi))


def corner_time(result: Result, corner: Corner) -> float:
    """Time (s) the result spends between the corner's start and end."""
    return span_time(result, corner.start, corner.end)


def span_time(result: Result, a: float, b: float) -> float:
    """Time (s) from centre-line distance ``a`` to ``b`` > ``a``; the span may cross the start line
    (``a`` < 0 or ``b`` > lap length)."""
    L = lap_length(result)
    if a < 0.0:
        a, b = a + L, b + L
    if b <= L:
        return float(time_at(result, b) - time_at(result, a))
    return float(result.laptime - time_at(result, a) + time_at(result, b - L))


def mean_speed(result: Result, corner: Corner, samples: int = 50) -> float:
    """Distance-averaged speed over ground (m/s) through the corner, (1/len) * integral of v ds."""
    s = corner.start + np.linspace(0.0, corner.length, samples)
    return float(np.mean(np.interp(s, result.s, speed(result), period=lap_length(result))))


def classify(mean_speeds: Sequence[float]) -> list[str]:
    """Section 6.2: ``low`` at or below the 33rd percentile, ``medium`` up to the 66th, else ``high``."""
    v = np.asarray(mean_speeds, float)
    if v.size == 0:
        return []
    p33, p66 = np.percentile(v, [33.0, 66.0])
    return ["low" if x <= p33 else "medium" if x <= p66 else "high" for x in v]


def segments(corners: Sequence[Corner], lap: float) -> list[tuple[float, float]]:
    """For each corner the stretch from half-way along the straight before it to half-way along the
    one after: braking, corner and exit. The stretches partition the lap (``end`` may exceed it)."""
    n = len(corners)
    if n == 0:
        return []
    if n == 1:
        c = corners[0]
        gap = lap - c.length
        return [(c.start - gap / 2, c.end + gap / 2)]
    out = []
    for i, c in enumerate(corners):
        prev_end = corners[i - 1].end - (lap if i == 0 else 0.0)
        nxt_start = corners[(i + 1) % n].start + (lap if i == n - 1 else 0.0)
        out.append((0.5 * (prev_end + c.start), 0.5 * (c.end + nxt_start)))
    return out


def corner_table(result: Result, baseline: Result | None = None, corners: Sequence[Corner] | None = None,
                 settings: DetectionSettings | None = None) -> list[dict]:
    """One row per corner (plain data): position, class, speeds and time, and with a baseline the
    time gained (``dt_corner_s``: within the corner, ``dt_segment_s``: braking, corner and exit;
    negative means the result is faster) and the mean-speed difference.

    Corners are found on the baseline's track when there is one (both runs share the track), and
    classified by the result's own mean speeds (by the baseline's when there is a baseline, so
    that every configuration is judged on the same corner classes).
    """
    ref = baseline if baseline is not None else result
    if baseline is not None:
        delta(result, baseline)  # checks that both are on the same track
    corners = list(corners) if corners is not None else detect_corners(ref, settings)
    L = lap_length(ref)
    vmean = [mean_speed(result, c) for c in corners]
    vref = [mean_speed(ref, c) for c in corners]
    classes = classify(vref)
    segs = segments(corners, L)
    rows = []
    for c, cls, v, vr, (a, b) in zip(corners, classes, vmean, vref, segs):
        sv = np.interp(c.start + np.linspace(0, c.length, 50), result.s, speed(result), period=lap_length(result))
        row = {"corner": c.number, "direction": c.direction, "start_m": c.start % L, "end_m": c.end % L,
               "apex_m": c.apex, "length_m": c.length, "min_radius_m": c.min_radius, "turn_deg": c.turn_deg,
               "class": cls, "mean_speed_ms": v, "min_speed_ms": float(np.min(sv)),
               "time_s": corner_time(result, c), "segment_start_m": a % L, "segment_end_m": b % L}
        if baseline is not None:
            row["baseline_mean_speed_ms"] = vr
            row["dv_mean_ms"] = difference(v, vr)
            row["dt_corner_s"] = difference(corner_time(result, c), corner_time(baseline, c))
            row["dt_segment_s"] = difference(span_time(result, a, b), span_time(baseline, a, b))
        rows.append(row)
    return rows


def by_class(rows: Sequence[dict], key: str = "dt_segment_s") -> dict[str, dict]:
    """Sum and count of ``key`` over the corners of each class (e.g. time gained per class)."""
    out = {}
    for cls in CLASSES:
        sel = [r for r in rows if r["class"] == cls]
        out[cls] = {"corners": [r["corner"] for r in sel], "count": len(sel),
                    "mean_speed_ms": float(np.mean([r.get("baseline_mean_speed_ms", r["mean_speed_ms"])
                                                    for r in sel])) if sel else float("nan"),
                    "total": float(sum(r[key] for r in sel)) if all(key in r for r in sel) else float("nan")}
    return out
