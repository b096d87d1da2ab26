"""Smooth periodic centre lines from sampled points (numpy only).

A closed centre line is described over its arc length s by its heading psi(s). One lap turns
the heading by 2*pi*turns; the rest, theta(s) = psi(s) - psi0 - 2*pi*turns*s/L, is periodic and
is kept as a Gaussian-filtered Fourier series. Curvature is its derivative,
kappa(s) = 2*pi*turns/L + theta'(s): it integrates to exactly one turn per lap and can be
evaluated at any distance, collocation points included. Smoothing the heading (not the
positions) keeps corner radii: a Gaussian filter on positions shrinks a corner of radius R by
exp(-sigma^2 / 2R^2).
"""

from __future__ import annotations

import math

import attrs
import numpy as np


@attrs.frozen(kw_only=True, eq=False)
class FourierSeries:
    """A real periodic function of period ``period`` held as one-sided Fourier coefficients."""

    period: float
    coeffs: np.ndarray  # complex rFFT coefficients divided by the sample count

    @classmethod
    def fit(cls, samples: np.ndarray, period: float, smoothing: float = 0.0) -> "FourierSeries":
        """Fit to ``samples`` taken at ``period * i / n``; ``smoothing`` is a Gaussian width in metres."""
        n = samples.size
        c = np.fft.rfft(samples) / n
        k = np.arange(c.size)
        if smoothing > 0:
            c = c * np.exp(-0.5 * (2 * np.pi * k * smoothing / period) ** 2)
        weights = np.full(c.size, 2.0)
        weights[0] = 1.0
        if n % 2 == 0:
            weights[-1] = 1.0  # the Nyquist term of an even-length transform appears once
        return cls(period=period, coeffs=c * weights)

    def __call__(self, s: np.ndarray, derivative: int = 0) -> np.ndarray:
        """The series' ``derivative``-th derivative at distances ``s`` (any shape, any real values).

        In O(K log K + m) for K coefficients and m distances, not O(K m): from a grid of M >= 4K
        points the values of the derivatives ``derivative`` .. ``derivative + T - 1`` come from
        inverse FFTs, exact up to rounding, and each distance takes the Taylor series of its
        nearest grid point, whose remainder, below ``rho^T / T!`` of the sum of the terms'
        magnitudes (rho = pi/4 at most), is beneath double precision (:data:`TAYLOR_REMAINDER`).
        A few distances are summed directly (the same values to about 1e-13).
        """
        s = np.asarray(s, dtype=float)
        flat = s.reshape(-1)
        size = self.coeffs.size
        w = 2 * np.pi * np.arange(size) / self.period
        c = self.coeffs * (1j * w) ** derivative
        if flat.size * size <= DIRECT_TERMS:
            out = np.real(np.exp(1j * np.multiply.outer(flat, w)) @ c) if flat.size else np.empty(0)
            return out.reshape(s.shape)
        m = _grid_size(size)
        h = self.period / m
        rho = np.pi * (size - 1) / m  # the largest w * h / 2
        terms = 1
        while rho ** terms / math.factorial(terms) > TAYLOR_REMAINDER:
            terms += 1
        pos = flat / h
        node = np.rint(pos)
        t = pos - node  # in [-1/2, 1/2]: the distance to the nearest grid point, in steps
        j = np.mod(node, m).astype(np.int64)
        step = 1j * w * h
        out = np.zeros(flat.size)
        power = np.ones(flat.size)
        spectrum = np.zeros(m // 2 + 1, complex)
        for p in range(terms):
            # Re sum_k c_k e^{2 pi i k j / m} for every j: irfft halves all but the first term
            spectrum[:size] = c
            spectrum[1:size] *= 0.5
            values = np.fft.irfft(spectrum, m) * m
            out += values[j] * power
            power = power * t / (p + 1)
            c = c * step
        return out.reshape(s.shape)


#: below this many products of distances and coefficients a series is summed directly
DIRECT_TERMS = 1 << 16
#: the Taylor remainder bound of :meth:`FourierSeries.__call__`, relative to the sum of the terms' magnitudes
TAYLOR_REMAINDER = 1e-18


def _grid_size(size: int) -> int:
    """The grid of a series of ``size`` coefficients: an even power of two, at least 4 (size - 1) and
    2 size (so that irfft's Nyquist term, halved and of no coefficient, stays zero)."""
    return 1 << max(int(math.ceil(math.log2(max(4 * (size - 1), 2 * size + 2, 16)))), 4)


def _closed_arclength(xy: np.ndarray) -> tuple[np.ndarray, float]:
    seg = np.linalg.norm(np.diff(np.vstack([xy, xy[:1]]), axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    return s, float(s[-1])


@attrs.frozen(kw_only=True, eq=False)
class SmoothCentreline:
    """Closed centre line: position, heading, curvature and edge widths as smooth functions of s."""

    length: float
    turns: int
    psi0: float
    theta: FourierSeries
    x: FourierSeries
    y: FourierSeries
    width_left: FourierSeries
    width_right: FourierSeries

    @classmethod
    def fit(cls, xy: np.ndarray, width_right: np.ndarray, width_left: np.ndarray, *,
            smoothing: float = 5.0, spacing: float = 1.0) -> "SmoothCentreline":
        """Fit through closed points ``xy`` (n x 2; the last point connects to the first).

        :param smoothing: Gaussian width (m) applied to heading and widths.
        :param spacing: resampling step (m) for the Fourier fits.
        """
        s_nodes, length = _closed_arclength(xy)
        closed = np.vstack([xy, xy[:1]])
        n = max(int(round(length / spacing)), 64)
        s = np.linspace(0.0, length, n, endpoint=False)
        # heading of each polyline segment, placed at the segment middle
        d = np.diff(closed, axis=0)
        psi_seg = np.unwrap(np.arctan2(d[:, 1], d[:, 0]))
        turning = psi_seg[-1] - psi_seg[0] + np.angle(np.exp(1j * (psi_seg[0] - psi_seg[-1])))
        turns = int(round(turning / (2 * np.pi)))
        slope = 2 * np.pi * turns / length
        mid = 0.5 * (s_nodes[:-1] + s_nodes[1:])
        # periodic part, extended one sample each side so interpolation wraps around
        theta_seg = psi_seg - slope * mid
        mid_ext = np.concatenate([[mid[-1] - length], mid, [mid[0] + length]])
        theta_ext = np.concatenate([[theta_seg[-1]], theta_seg, [theta_seg[0]]])
        theta_samples = np.interp(s, mid_ext, theta_ext)
        psi0 = float(theta_samples[0])
        theta = FourierSeries.fit(theta_samples - psi0, length, smoothing)
        cols = [np.interp(s, s_nodes, np.concatenate([v, v[:1]])) for v in (xy[:, 0], xy[:, 1], width_left, width_right)]
        # positions get only a light filter (1 m) so that corners keep their place
        return cls(length=length, turns=turns, psi0=psi0, theta=theta,
                   x=FourierSeries.fit(cols[0], length, min(smoothing, 1.0)),
                   y=FourierSeries.fit(cols[1], length, min(smoothing, 1.0)),
                   width_left=FourierSeries.fit(cols[2], length, smoothing),
                   width_right=FourierSeries.fit(cols[3], length, smoothing))

    def heading(self, s: np.ndarray) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        return self.psi0 + 2 * np.pi * self.turns * s / self.length + self.theta(s)

    def curvature(self, s: np.ndarray) -> np.ndarray:
        return 2 * np.pi * self.turns / self.length + self.theta(s, 1)
