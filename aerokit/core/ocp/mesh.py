"""The mesh of the transcription: the lap split into N intervals over distance s.

A mesh holds its points s_0 = 0 < s_1 < ... < s_N (the lap length) and the interval lengths
h_k = s_k+1 - s_k. Everything that integrates over an interval (the collocation equations, the
lap-time quadrature, the rate limits, the regulariser, the re-integration checks) takes h_k of
its interval, and the distances between samples and the difference stencils over them, from
here; no user of a mesh asks whether it is uniform. A uniform mesh (:meth:`Mesh.uniform_step`,
the paper's fixed step) is only a constructor: inside the mesh it keeps its points at k * h and
its stencils over h^m, exactly as a fixed step always computed them; a non-uniform one
(``grid.mesh = "adaptive"``) is placed from a wanted local step (:meth:`Mesh.from_spacing`,
:func:`initial_spacing`) and then refined where a per-interval error estimate is large
(:func:`refine`; the rounds are driven by :mod:`aerokit.core.studies.run`).
"""

from __future__ import annotations

import math

import attrs
import numpy as np


@attrs.frozen(kw_only=True, eq=False)
class Mesh:
    s: np.ndarray  # (N + 1,) mesh points, s[0] = 0 and s[N] = the lap length
    h: np.ndarray  # (N,) interval lengths
    #: the one interval length of a mesh made by :meth:`uniform_step` (its arithmetic), else None
    _step: float | None = attrs.field(default=None, alias="_step")

    @classmethod
    def uniform_step(cls, length: float, step: float, min_intervals: int = 4) -> "Mesh":
        """Intervals of one length, as close to ``step`` as divides ``length`` (at least ``min_intervals``)."""
        n = max(int(round(length / step)), min_intervals)
        h = length / n
        return cls(s=np.arange(n + 1) * h, h=np.full(n, h), _step=h)

    @classmethod
    def from_points(cls, s: np.ndarray) -> "Mesh":
        """A mesh through the points ``s`` (increasing, s[0] = 0, s[-1] = the lap length)."""
        s = np.asarray(s, float)
        h = np.diff(s)
        if s.ndim != 1 or s.size < 5 or s[0] != 0.0 or not np.all(h > 0):
            raise ValueError("mesh points must start at 0 and increase, with at least four intervals")
        return cls(s=s, h=h)

    @classmethod
    def from_spacing(cls, length: float, s: np.ndarray, step: np.ndarray, min_step: float,
                     max_step: float) -> "Mesh":
        """Points placed so that each interval is about the local ``step`` (m) wanted at the
        distances ``s`` (increasing periodic samples over [0, length), s[0] = 0), clipped to
        [min_step, max_step]: the mesh equidistributes the density 1 / step (point k where the
        integral of 1 / step from 0 reaches k, scaled to a whole number of intervals)."""
        s = np.asarray(s, float)
        dens = 1.0 / np.clip(np.asarray(step, float), min_step, max_step)
        ss = np.concatenate([s, [length]])
        dd = np.concatenate([dens, dens[:1]])
        cum = np.concatenate([[0.0], np.cumsum(0.5 * (dd[1:] + dd[:-1]) * np.diff(ss))])
        n = max(int(np.ceil(cum[-1] - 1e-9)), 4)
        pts = np.interp(np.arange(n + 1) * (cum[-1] / n), cum, ss)
        pts[0], pts[-1] = 0.0, length
        return cls.from_points(pts)

    def interval_of(self, s: np.ndarray) -> np.ndarray:
        """Index of the interval holding each distance ``s`` (taken modulo the lap length)."""
        s = np.mod(np.asarray(s, float), self.length)
        return np.clip(np.searchsorted(self.s, s, side="right") - 1, 0, self.N - 1)

    @property
    def N(self) -> int:
        return int(self.h.size)

    @property
    def length(self) -> float:
        return float(self.s[-1])

    @property
    def step(self) -> float:
        """The mean interval length (the one length of a uniform mesh), for reports."""
        return float(self._step) if self._step is not None else float(np.mean(self.h))

    def points(self, tau: np.ndarray) -> np.ndarray:
        """(len(tau), N): the distances at the fractions ``tau`` of every interval."""
        tau = np.asarray(tau, float)
        if self._step is not None:
            return (np.arange(self.N)[None, :] + tau[:, None]) * self._step
        return self.s[None, :-1] + tau[:, None] * self.h[None, :]

    def sample_distances(self, at_points: bool) -> np.ndarray:
        """(N,) distance from sample k to sample k+1 (periodic): h_k for samples at the mesh points,
        (h_k + h_k+1) / 2 for samples that stand for their interval (its middle)."""
        if at_points:
            return self.h
        return 0.5 * (self.h + np.roll(self.h, -1))

    def difference_rows(self, at_points: bool, m: int, reference_step: float, weight: float = 1.0,
                        unit: float = 1.0) -> list[tuple[int, np.ndarray]]:
        """``weight`` / ``unit`` times the m-th derivative per metre (m = 0, 1, 2) of a periodic
        series sampled once per interval, as (shift, coefficients) pairs, each term weighted by
        sqrt(length it stands for / reference step) so that the sum of squares is the per-metre
        integral.

        On a uniform mesh these are the stencils (1), (1, -1), (1, -2, 1) over h^m, weighted
        sqrt(h / reference). Otherwise, with the distances between the samples (d_k from sample k
        to k+1): the first difference (y_k+1 - y_k) / d_k over d_k, the second
        2 / (d_k-1 + d_k) ((y_k+1 - y_k) / d_k - (y_k - y_k-1) / d_k-1) over (d_k-1 + d_k) / 2, the
        value over its cell."""
        if self._step is not None:  # the printed stencils, computed as they always were
            stencil = {0: [(0, 1.0)], 1: [(1, 1.0), (0, -1.0)], 2: [(1, 1.0), (0, -2.0), (-1, 1.0)]}[m]
            factor = np.array([(math.sqrt(h / reference_step) if reference_step > 0 else 1.0) * weight / h ** m
                               / unit for h in self.h.tolist()])
            return [(shift, factor * sc) for shift, sc in stencil]
        return [(shift, weight / unit * coef) for shift, coef in self._differences(at_points, m, reference_step)]

    def _differences(self, at_points: bool, m: int, reference_step: float) -> list[tuple[int, np.ndarray]]:
        """:meth:`difference_rows` of a non-uniform mesh, unweighted."""
        def weight(length):
            return np.sqrt(length / reference_step) if reference_step > 0 else np.ones_like(length)
        d = self.sample_distances(at_points)
        d_prev = np.roll(d, 1)
        cell = 0.5 * (d + d_prev) if at_points else self.h
        if m == 0:
            return [(0, weight(cell))]
        if m == 1:
            return [(1, weight(d) / d), (0, -weight(d) / d)]
        mid = 0.5 * (d + d_prev)
        wgt = weight(mid) / mid
        return [(1, wgt / d), (0, -wgt * (1 / d + 1 / d_prev)), (-1, wgt / d_prev)]


def initial_spacing(s: np.ndarray, kappa: np.ndarray, accel: np.ndarray, max_step: float, *,
                    heading_step: float = 0.2, accel_length: float = 100.0, grade: float = 0.3) -> np.ndarray:
    """The step (m) wanted at the distances ``s`` (a uniform periodic grid) from the track and a
    speed profile's longitudinal acceleration (m/s^2): short where the heading turns fast (at
    most ``heading_step`` rad per interval: h <= heading_step / |kappa|) or the speed changes fast
    (h <= accel_length / |a_x|: 8 m braking at 12.5 m/s^2, 20 m at 5 m/s^2 with the default
    100 m^2/s^2), ``max_step`` elsewhere; and graded, the step growing by at most ``grade`` metres
    per metre away from a short one, so that neighbouring intervals differ by a ratio of about
    1 + grade at most."""
    ds = float(s[1] - s[0])
    with np.errstate(divide="ignore", invalid="ignore"):
        h_turn = heading_step / np.abs(kappa)
        h_speed = accel_length / np.abs(accel)
    h = np.minimum(np.nan_to_num(np.minimum(h_turn, h_speed), nan=max_step, posinf=max_step), max_step)
    out = h.copy()
    for shift in range(1, int(np.ceil(max_step / (grade * ds))) + 1):
        out = np.minimum(out, np.minimum(np.roll(h, shift), np.roll(h, -shift)) + grade * shift * ds)
    return out


@attrs.frozen(kw_only=True)
class Refinement:
    """What one refinement pass did: the new mesh, how many intervals were split and merged."""

    mesh: Mesh
    split: int
    merged: int


def refine(mesh: Mesh, estimate: np.ndarray, *, fraction: float, min_step: float, max_step: float,
           merge_below: float = 1.0 / 16.0) -> Refinement:
    """Split in halves the intervals with the largest ``estimate`` that together carry
    ``fraction`` of the estimate summed over the lap (bulk marking; none below ``min_step``), and
    merge two neighbouring intervals whose estimates are both below ``merge_below`` times the
    mean when the merged one is at most ``max_step`` long and neither is next to a split one.
    An estimate that is not finite (an interval that could not be checked) is always split."""
    est = np.asarray(estimate, float)
    h = mesh.h
    can = h / 2 >= min_step * (1 - 1e-9)
    bad = ~np.isfinite(est)
    est = np.where(bad, 0.0, est)
    split = bad & can
    total = float(est[can].sum())
    if total > 0:
        order = np.argsort(-np.where(can, est, -1.0), kind="stable")
        cum = np.cumsum(est[order])
        count = int(np.searchsorted(cum, fraction * total * (1 - 1e-12))) + 1
        split[order[:count]] = True
        split &= can
    low = (est < merge_below * float(est.mean())) & ~bad
    near_split = split | np.roll(split, 1) | np.roll(split, -1)
    points = [0.0]
    merged = 0
    k = 0
    N = mesh.N
    while k < N:
        a, b = mesh.s[k], mesh.s[k + 1]
        if split[k]:
            points += [0.5 * (a + b), b]
            k += 1
        elif (k + 1 < N and low[k] and low[k + 1] and not near_split[k] and not near_split[k + 1]
              and h[k] + h[k + 1] <= max_step * (1 + 1e-9)):
            points.append(mesh.s[k + 2])
            merged += 1
            k += 2
        else:
            points.append(b)
            k += 1
    new = Mesh.from_points(np.array(points)) if (split.any() or merged) else mesh
    return Refinement(mesh=new, split=int(split.sum()), merged=merged)
