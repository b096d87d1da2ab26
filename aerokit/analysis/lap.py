"""Quantities over distance: interpolation on the centre-line distance s, sector times, deltas
against a baseline and load transfer (numpy only).

Every result is sampled at its own collocation points; two runs are compared on a common grid of
centre-line distances ``s`` (by default the baseline's points), so a Δ at distance s compares the
two cars where both are level with the same point of the centre line.
"""

from __future__ import annotations

import attrs
import numpy as np

from aerokit.core.results.columns import STANDARD_GRAVITY
from aerokit.core.results.columns import gravity as _gravity
from aerokit.core.results.record import Result

from aerokit.core.results.sign import difference



def lap_length(result: Result) -> float:
    return float(result.track.length)


def interp_periodic(result: Result, name: str, s: np.ndarray) -> np.ndarray:
    """The trajectory quantity ``name`` at distances ``s`` (periodic over the lap)."""
    return np.interp(np.asarray(s, float), result.s, result[name], period=lap_length(result))


def time_at(result: Result, s: np.ndarray) -> np.ndarray:
    """Elapsed lap time (s) when the car is level with centre-line distance ``s`` (0 <= s <= L).

    Uses the collocation times with t(0) = 0 and t(L) = lap time, so the time of the whole lap and
    of every sector add up exactly.
    """
    L = lap_length(result)
    s_aug = np.concatenate([[0.0], result.s, [L]])
    t_aug = np.concatenate([[0.0], result.t, [result.laptime]])
    return np.interp(np.clip(np.asarray(s, float), 0.0, L), s_aug, t_aug)


def speed(result: Result) -> np.ndarray:
    """Speed over ground (m/s) at the collocation points: sqrt(vx^2 + vy^2)."""
    return np.hypot(result["vx"], result["vy"])


def sector_times(result: Result, boundaries: tuple[float, ...] | None = None) -> np.ndarray:
    """Time of each sector (s), from the time at the sector boundaries (default: the track's)."""
    b = np.asarray(result.track.sectors if boundaries is None else boundaries, float)
    edges = np.concatenate([[0.0], np.sort(b), [lap_length(result)]])
    return np.diff(time_at(result, edges))


def gravity(result: Result) -> float:
    """The run's gravitational acceleration (m/s^2), read from its resolved config."""
    return _gravity(result)


def vehicle_weight(result: Result) -> float:
    """m * g (N) from the run's config; NaN when the config has no vehicle mass."""
    import tomllib

    try:
        mass = tomllib.loads(result.config_text).get("vehicle", {}).get("mass")
    except tomllib.TOMLDecodeError:
        mass = None
    return float(mass) * gravity(result) if mass else float("nan")


@attrs.frozen(kw_only=True, eq=False)
class Delta:
    """A result against a baseline on a common distance grid ``s`` (m).

    ``speed`` (result, m/s), ``baseline_speed``, ``dspeed`` = result - baseline (m/s, positive:
    faster) and ``dtime`` = t_result(s) - t_baseline(s) (s, negative: the result is ahead); the
    sign convention of :mod:`aerokit.core.results.sign`.
    """

    s: np.ndarray
    speed: np.ndarray
    baseline_speed: np.ndarray
    dspeed: np.ndarray
    dtime: np.ndarray


def delta(result: Result, baseline: Result, s: np.ndarray | None = None) -> Delta:
    """Δspeed and Δtime of ``result`` against ``baseline`` over the distance ``s`` (default: baseline's points).

    Both runs must be on the same track (the same centre-line length within 0.1 %).
    """
    La, Lb = lap_length(result), lap_length(baseline)
    if abs(La - Lb) > 1e-3 * max(La, Lb):
        raise ValueError(f"results are on different tracks: {result.track.name} ({La:.0f} m) and "
                         f"{baseline.track.name} ({Lb:.0f} m)")
    s = baseline.s if s is None else np.asarray(s, float)
    v = np.interp(s, result.s, speed(result), period=La)
    vb = np.interp(s, baseline.s, speed(baseline), period=Lb)
    return Delta(s=s, speed=v, baseline_speed=vb, dspeed=difference(v, vb),
                 dtime=difference(time_at(result, s), time_at(baseline, s)))


@attrs.frozen(kw_only=True, eq=False)
class LoadTransfer:
    """Longitudinal (to the rear axle, Eq. 20) and lateral (to the right wheels, Eq. 21) load transfer.

    ``gamma_x``, ``gamma_y`` in N at the collocation points ``s``; ``weight`` = m g (N) to normalise.
    """

    s: np.ndarray
    gamma_x: np.ndarray
    gamma_y: np.ndarray
    weight: float

    @property
    def fraction_x(self) -> np.ndarray:
        return self.gamma_x / self.weight

    @property
    def fraction_y(self) -> np.ndarray:
        return self.gamma_y / self.weight


def load_transfer(result: Result) -> LoadTransfer:
    """Γx and Γy over distance, from the result's algebraic states."""
    return LoadTransfer(s=result.s, gamma_x=result["Gamma_x"], gamma_y=result["Gamma_y"],
                        weight=vehicle_weight(result))
