"""A rear-drive combustion engine: full-load torque over engine speed from a table, one overall
gear ratio (a design parameter, fixed or optimised: the final drive that suits the track), an
open differential (equal torque to both rear wheels) and brakes on all four wheels split by a
brake balance (a design parameter too).

Controls: the engine torque ``Te`` (>= 0) and the total brake torque ``Tb`` (<= 0). Limits: the
engine torque stays below the full-load curve at the engine's speed, the engine below its rev
limit, and driving and braking are exclusive (relaxed, as Eq. 39). Outputs: engine speed (rad/s)
and power (W).

The full-load curve is the table's piecewise-linear interpolation with its corners rounded over
``smoothing`` rpm (IPOPT needs second derivatives), flat before the first and after the last
point. It is written with arithmetic only, so the same function serves the CasADi model and
the numpy initial guess.

Written from aerokit's README.md, docs/plugins.md and its public API only.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import attrs
import numpy as np

from aerokit import Constraint, Output, ParamSpec, Powertrain, VarSpec
from aerokit.config import Param, field, ge, gt

RPM = 60.0 / (2.0 * math.pi)  # rpm per rad/s


def _curve(_inst, attribute, value):
    if len(value) < 2 or any(len(p) != 2 for p in value):
        raise ValueError(f"must be at least two [rpm, N m] points (got {[list(p) for p in value]})")
    speeds = [p[0] for p in value]
    if any(b <= a for a, b in zip(speeds, speeds[1:])) or speeds[0] < 0:
        raise ValueError(f"engine speeds must be >= 0 and increasing (got {speeds})")
    if any(p[1] <= 0 for p in value):
        raise ValueError(f"torques must be > 0 N m (got {[p[1] for p in value]})")


def torque_curve(points: Sequence[Sequence[float]], rpm: Any, smoothing: float) -> Any:
    """Full-load torque (N m) at engine speed ``rpm``: the interpolation of ``points`` with its
    corners rounded over ``smoothing`` rpm; works on CasADi expressions and on numpy arrays."""
    x = [float(p[0]) for p in points]
    y = [float(p[1]) for p in points]
    slopes = [0.0] + [(y[i + 1] - y[i]) / (x[i + 1] - x[i]) for i in range(len(x) - 1)] + [0.0]
    out = y[0] + 0.0 * rpm
    for i, xi in enumerate(x):
        z = rpm - xi
        ramp = 0.5 * (z + (z * z + smoothing * smoothing) ** 0.5)  # a smooth max(z, 0)
        out = out + (slopes[i + 1] - slopes[i]) * ramp
    return out


@attrs.frozen(kw_only=True)
class RearCombustionConfig:
    torque_curve: tuple[tuple[float, ...], ...] = field(
        unit="rpm, N m", validator=_curve,
        default=((1000.0, 320.0), (3000.0, 430.0), (5500.0, 500.0), (7500.0, 460.0), (8500.0, 380.0)),
        doc="full-load engine torque: [[rpm, N m], ...] with increasing engine speeds")
    smoothing: float = field(unit="rpm", default=250.0, validator=gt(0.0),
                             doc="width over which the curve's corners are rounded")
    max_rpm: float = field(unit="rpm", default=8500.0, validator=gt(0.0), doc="rev limit")
    final_drive: Param = field(unit="-", range=(1.5, 8.0), default=Param(value=3.8),
                               doc="overall ratio, engine to wheel speed: a number or {optimise = true, min, max}")
    brake_balance: Param = field(unit="-", range=(0.0, 1.0), default=Param(value=0.65),
                                 doc="front share of the brake torque: a number or {optimise = true, min, max}")
    max_brake_torque: float = field(unit="N m", default=12000.0, validator=gt(0.0),
                                    doc="largest total brake torque, all four wheels")
    drive_rate_limit: float = field(unit="N m/s", default=5000.0, validator=gt(0.0),
                                    doc="largest rate of change of the engine torque")
    brake_rate_limit: float = field(unit="N m/s", default=2e4, validator=gt(0.0),
                                    doc="largest rate of change of the brake torque")
    complementarity: float = field(unit="-", default=1e-3, validator=ge(0.0),
                                   doc="relaxation of Te Tb = 0: -Te Tb <= this * Te,max * Tb,max")

    @property
    def peak_torque(self) -> float:
        return max(p[1] for p in self.torque_curve)


class RearCombustion(Powertrain):
    """Engine torque through one overall ratio to the rear wheels; brakes split by a balance."""

    Config = RearCombustionConfig
    summary = "rear-drive combustion engine: torque curve, rev limit, final drive and brake balance"

    def controls(self) -> Sequence[VarSpec]:
        c = self.config
        return (VarSpec(name="Te", unit="N m", lower=0.0, upper=c.peak_torque, scale=c.peak_torque / 2,
                        rate_limit=c.drive_rate_limit, description="engine torque"),
                VarSpec(name="Tb", unit="N m", lower=-c.max_brake_torque, upper=0.0, scale=c.max_brake_torque / 3,
                        rate_limit=c.brake_rate_limit, description="total brake torque (negative)"))

    def parameters(self) -> Sequence[ParamSpec]:
        c = self.config
        return (c.final_drive.spec("final_drive", "-", (1.5, 8.0), description="overall gear ratio"),
                c.brake_balance.spec("brake_balance", "-", (0.0, 1.0), description="front share of the brake torque"))

    def engine_rpm(self, values: Mapping[str, Any], wheel_speeds: Sequence[Any]) -> Any:
        """Engine speed (rpm) behind the open differential: the mean rear wheel speed times the ratio."""
        return values["final_drive"] * 0.5 * (wheel_speeds[2] + wheel_speeds[3]) * RPM

    def wheel_torques(self, values: Mapping[str, Any]) -> tuple[Any, Any, Any, Any]:
        te, tb, ratio, front = values["Te"], values["Tb"], values["final_drive"], values["brake_balance"]
        front_brake = 0.5 * front * tb
        rear = 0.5 * (te * ratio + (1.0 - front) * tb)
        return front_brake, front_brake, rear, rear

    def constraints(self, values: Mapping[str, Any], wheel_speeds: Sequence[Any]) -> Sequence[Constraint]:
        c = self.config
        rpm = self.engine_rpm(values, wheel_speeds)
        te, tb = values["Te"], values["Tb"]
        full_load = torque_curve(c.torque_curve, rpm, c.smoothing)
        return (Constraint(name="full_load", expr=te - full_load, scale=c.peak_torque),
                Constraint(name="rev_limit", expr=rpm - c.max_rpm, scale=c.max_rpm),
                Constraint(name="drive_or_brake", expr=-te * tb / (c.peak_torque * c.max_brake_torque),
                           upper=c.complementarity, scale=max(c.complementarity, 1e-6)))

    def outputs(self, values: Mapping[str, Any], wheel_speeds: Sequence[Any]) -> Sequence[Output]:
        speed = self.engine_rpm(values, wheel_speeds) / RPM  # results are SI: rad/s
        return (Output(name="engine_speed", expr=speed, unit="rad/s", description="engine speed"),
                Output(name="engine_power", expr=values["Te"] * speed, unit="W", description="engine power"))

    def max_drive_torque(self, wheel_speed: np.ndarray, params: Mapping[str, float]) -> np.ndarray:
        c = self.config
        ratio = params["final_drive"]
        rpm = ratio * np.asarray(wheel_speed, float) * RPM
        return np.where(rpm < c.max_rpm, ratio * torque_curve(c.torque_curve, rpm, c.smoothing), 0.0)

    def guess_controls(self, total_torque: np.ndarray, params: Mapping[str, float]) -> dict[str, np.ndarray]:
        t = np.asarray(total_torque, float)
        c = self.config
        return {"Te": np.clip(t, 0.0, None) / params["final_drive"], "Tb": np.clip(t, -c.max_brake_torque, 0.0)}
