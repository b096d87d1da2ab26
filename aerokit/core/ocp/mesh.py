"""The mesh of the transcription: the lap split into N intervals over distance s.

A mesh holds its points s_0 = 0 < s_1 < ... < s_N (the lap length) and the interval lengths
h_k = s_k+1 - s_k. Everything that integrates over an interval (the collocation equations, the
lap-time quadrature, the rate limits, the regulariser, the re-integration checks) takes h_k of
its interval from here. Only uniform meshes are built (:meth:`Mesh.uniform`, the paper's fixed
step); their points are computed as k * h, exactly as a fixed step always was.
"""

from __future__ import annotations

import attrs
import numpy as np


@attrs.frozen(kw_only=True, eq=False)
class Mesh:
    s: np.ndarray  # (N + 1,) mesh points, s[0] = 0 and s[N] = the lap length
    h: np.ndarray  # (N,) interval lengths
    uniform: bool = False  # every interval of one length (points k * h)

    @classmethod
    def uniform_step(cls, length: float, step: float, min_intervals: int = 4) -> "Mesh":
        """Intervals of one length, as close to ``step`` as divides ``length`` (at least ``min_intervals``)."""
        n = max(int(round(length / step)), min_intervals)
        h = length / n
        return cls(s=np.arange(n + 1) * h, h=np.full(n, h), uniform=True)

    @property
    def N(self) -> int:
        return int(self.h.size)

    @property
    def length(self) -> float:
        return float(self.s[-1])

    @property
    def step(self) -> float:
        """The interval length of a uniform mesh (the mean one otherwise), for reports."""
        return float(self.h[0]) if self.uniform else float(np.mean(self.h))

    def points(self, tau: np.ndarray) -> np.ndarray:
        """(len(tau), N): the distances at the fractions ``tau`` of every interval."""
        tau = np.asarray(tau, float)
        if self.uniform:
            return (np.arange(self.N)[None, :] + tau[:, None]) * self.h[0]
        return self.s[None, :-1] + tau[:, None] * self.h[None, :]
