"""A concrete Track over a smooth closed centre line (what track plugins return)."""

from __future__ import annotations

import numpy as np

from .centreline import FourierSeries, SmoothCentreline
from .interfaces import Track


class CentrelineTrack(Track):
    """A closed circuit from sampled centre-line points and edge widths."""

    def __init__(self, *, name: str, xy: np.ndarray, width_right: np.ndarray, width_left: np.ndarray,
                 smoothing: float = 5.0, sectors: tuple[float, ...] = (), origin: str = ""):
        self.name = name
        self.origin = origin
        self.line = SmoothCentreline.fit(np.asarray(xy, float), np.asarray(width_right, float),
                                         np.asarray(width_left, float), smoothing=smoothing)
        self.length = self.line.length
        self.sectors = tuple(sorted(float(s) for s in sectors))
        self.raw_xy = np.asarray(xy, float)

    def curvature(self, s):
        return self.line.curvature(s)

    def width_left(self, s):
        return self.line.width_left(s)

    def width_right(self, s):
        return self.line.width_right(s)

    def position(self, s):
        return self.line.x(s), self.line.y(s)

    def heading(self, s):
        return self.line.heading(s)


def _periodic_fit(s: np.ndarray, values: np.ndarray, length: float, smoothing: float) -> FourierSeries:
    """A Fourier series through ``values`` at distances ``s`` of a closed lap of ``length``.

    Equally spaced samples starting at 0 are fitted as they are (spectral interpolation); others
    are first resampled linearly at their median spacing.
    """
    n = s.size
    if not np.allclose(s, np.arange(n) * length / n, rtol=0.0, atol=1e-6 * length):
        m = max(int(round(length / float(np.median(np.diff(s))))), 16)
        grid = np.arange(m) * length / m
        values = np.interp(grid, s, values, period=length)
    return FourierSeries.fit(values, length, smoothing)


class RibbonTrack(Track):
    """A closed circuit as a 3-D ribbon: centre line, heading, slope, banking and edge widths
    sampled along the 3-D distance ``s`` (docs/modelling-choices.md, "Three-dimensional roads").

    Each is a periodic Fourier series (the heading after removing its whole turns); slope and
    banking rates are the series' derivatives, so values and rates agree. ``smoothing`` is a
    Gaussian width (m) on heading, slope, banking and widths, as for :class:`CentrelineTrack`.
    """

    def __init__(self, *, name: str, s: np.ndarray, length: float, x: np.ndarray, y: np.ndarray,
                 elevation: np.ndarray, heading: np.ndarray, slope: np.ndarray, banking: np.ndarray,
                 width_left: np.ndarray, width_right: np.ndarray, smoothing: float = 5.0,
                 sectors: tuple[float, ...] = (), origin: str = ""):
        s = np.asarray(s, float)
        self.name = name
        self.origin = origin
        self.length = float(length)
        self.sectors = tuple(sorted(float(v) for v in sectors))
        psi = np.unwrap(np.asarray(heading, float))
        closing = np.angle(np.exp(1j * (psi[0] - psi[-1])))  # from the last point back to the first
        self.turns = int(round((psi[-1] - psi[0] + closing) / (2 * np.pi)))
        self.psi0 = float(psi[0])
        trend = 2 * np.pi * self.turns * s / self.length
        fit = lambda v, sm: _periodic_fit(s, np.asarray(v, float), self.length, sm)  # noqa: E731
        self._psi = fit(psi - self.psi0 - trend, smoothing)
        self._slope, self._banking = fit(slope, smoothing), fit(banking, smoothing)
        self._wl, self._wr = fit(width_left, smoothing), fit(width_right, smoothing)
        light = min(smoothing, 1.0)  # positions keep their place (as for CentrelineTrack)
        self._x, self._y, self._z = fit(x, light), fit(y, light), fit(elevation, light)
        self.raw_xy = np.column_stack([np.asarray(x, float), np.asarray(y, float)])

    def is_flat(self) -> bool:
        return not (np.any(self._slope.coeffs) or np.any(self._banking.coeffs))

    def heading(self, s):
        s = np.asarray(s, float)
        return self.psi0 + 2 * np.pi * self.turns * s / self.length + self._psi(s)

    def heading_rate(self, s):
        return 2 * np.pi * self.turns / self.length + self._psi(s, 1)

    def curvature(self, s):
        # Eq. (3D-1), third row: the rate about the road normal, the curvature in the road plane
        th, ph = self.slope(s), self.banking(s)
        return self.heading_rate(s) * np.cos(th) * np.cos(ph) + self.slope_rate(s) * np.sin(ph)

    def width_left(self, s):
        return self._wl(s)

    def width_right(self, s):
        return self._wr(s)

    def position(self, s):
        return self._x(s), self._y(s)

    def elevation(self, s):
        return self._z(s)

    def slope(self, s):
        return self._slope(s)

    def banking(self, s):
        return self._banking(s)

    def slope_rate(self, s):
        return self._slope(s, 1)

    def banking_rate(self, s):
        return self._banking(s, 1)
