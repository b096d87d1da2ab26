"""Where the car coasts (numpy only): stretches with (almost) no wheel torque, and whether braking
follows them (lift and coast before a braking zone); see docs/analysis.md."""

from __future__ import annotations

import attrs
import numpy as np

from aerokit.core.results.record import Result

from .traces import wheel_torque


@attrs.frozen
class Coast:
    """A stretch with (almost) no wheel torque: from ``start`` to ``end`` (m); ``before_braking``
    when braking (friction or regenerative) follows it: lift and coast."""

    start: float
    end: float
    before_braking: bool

    @property
    def length(self) -> float:
        return self.end - self.start


def coasting(result: Result, torque_tol: float = 20.0, min_length: float = 5.0) -> list[Coast]:
    """Stretches of at least ``min_length`` m where the total wheel torque stays within +-``torque_tol``
    N m (neither driving nor braking)."""
    s, tq = result.s, wheel_torque(result)
    free = np.abs(tq) < torque_tol
    out, n, i = [], s.size, 0
    while i < n:
        if not free[i]:
            i += 1
            continue
        j = i
        while j < n and free[j]:
            j += 1
        end = s[j] if j < n else result.track.length
        if end - s[i] >= min_length:
            out.append(Coast(start=float(s[i]), end=float(end), before_braking=bool(tq[j % n] < -torque_tol)))
        i = j
    return out
