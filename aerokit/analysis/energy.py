"""Energy along a lap (numpy only): the battery's energy and power over distance, and where the
car coasts (lift and coast before a braking zone). Needs a powertrain that reports
``battery_power`` (W), as the built-in ``electric_4wd`` does; see docs/analysis.md."""

from __future__ import annotations

import attrs
import numpy as np

from aerokit.core.results.record import Result

from .traces import wheel_torque

KWH = 3.6e6


def has_energy(result: Result) -> bool:
    return "battery_power" in result.trajectory


def battery_energy_used(result: Result) -> np.ndarray:
    """Net energy taken from the battery since the lap's start (kWh) at the result's points: the
    battery state when the run had one, else the time integral of ``battery_power``."""
    if "battery_energy_used" in result.trajectory:
        return result["battery_energy_used"] / KWH
    p, t = result["battery_power"], result.t
    return np.concatenate([[0.0], np.cumsum(0.5 * (p[1:] + p[:-1]) * np.diff(t))]) / KWH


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
