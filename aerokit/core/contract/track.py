"""A concrete Track over a smooth closed centre line (what track plugins return)."""

from __future__ import annotations

import numpy as np

from .centreline import SmoothCentreline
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
