"""Electric four-wheel drive: one motor, single-speed gear, central differential (Section 4.4)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import attrs
import numpy as np

from aerokit import Constraint, Output, ParamSpec, Powertrain, VarSpec, hookimpl
from aerokit.config import Param, field, ge, gt, one_of, optional, weights3


@attrs.frozen(kw_only=True)
class Electric4WDConfig:
    max_power: float = field(unit="W", doc="maximum motor power P_e,max", validator=gt(0.0))
    max_torque: float = field(unit="N m", doc="maximum motor torque T_e,max", validator=gt(0.0))
    max_speed_rpm: float = field(unit="rpm", doc="maximum motor speed Omega_e,max", validator=gt(0.0))
    gear_ratio: float = field(unit="-", doc="final gear ratio gamma_g", validator=gt(0.0))
    max_brake_torque: float = field(unit="N m", doc="largest total brake torque (all four wheels)",
                                    validator=gt(0.0))
    torque_split: Param = field(unit="-", range=(0.0, 1.0), doc="fraction of drive torque to the rear axle, gamma_T")
    brake_balance: Param = field(unit="-", range=(0.0, 1.0), doc="fraction of brake torque to the front axle, gamma_b")
    drive_rate_limit: float | None = field(unit="N m/s", default=2e4, validator=optional(gt(0.0)),
                                           doc="rate limit of the motor torque (Table 5); none for unlimited")
    brake_rate_limit: float | None = field(unit="N m/s", default=2e4, validator=optional(gt(0.0)),
                                           doc="rate limit of the brake torque (Table 5); none for unlimited")
    drive_regularisation: tuple[float, ...] = field(unit="-", default=(0.0, 0.0, 0.0), validator=weights3,
                                                    doc="weights r0, r1, r2 on the motor torque")
    brake_regularisation: tuple[float, ...] = field(unit="-", default=(0.0, 0.0, 0.0), validator=weights3,
                                                    doc="weights r0, r1, r2 on the brake torque")
    complementarity: float = field(unit="-", default=1e-3, validator=ge(0.0),
                                   doc="relaxation of Te*Tb = 0 (Eq. 39): -Te*Tb <= this * Te,max * Tb,max")
    exclusive_at: str = field(unit="-", default="all", validator=one_of("mesh", "all"),
                              doc="where Eq. (39) holds: on the mesh values of the torques (between them they "
                                  "blend linearly) or at every collocation point")


class Electric4WD(Powertrain):
    """Motor torque Te >= 0 and total brake torque Tb <= 0, split by gamma_T and gamma_b (Eqs. 30-31)."""

    Config = Electric4WDConfig
    summary = "electric motor, single-speed gear, central differential, fixed torque split and brake balance"

    @property
    def max_speed(self) -> float:
        return self.config.max_speed_rpm * 2 * math.pi / 60

    def controls(self) -> Sequence[VarSpec]:
        c = self.config
        return (VarSpec(name="Te", unit="N m", lower=0.0, upper=c.max_torque, scale=c.max_torque / 2,
                        rate_limit=c.drive_rate_limit, regularisation=c.drive_regularisation,
                        description="motor torque"),
                VarSpec(name="Tb", unit="N m", lower=-c.max_brake_torque, upper=0.0, scale=c.max_brake_torque / 3,
                        rate_limit=c.brake_rate_limit, regularisation=c.brake_regularisation,
                        description="total brake torque (negative)"))

    def parameters(self) -> Sequence[ParamSpec]:
        out = []
        for name, p, doc in (("torque_split", self.config.torque_split, "drive torque fraction to the rear axle"),
                             ("brake_balance", self.config.brake_balance, "brake torque fraction to the front axle")):
            out.append(p.spec(name, "-", (0.0, 1.0), description=doc))
        return tuple(out)

    def wheel_torques(self, values: Mapping[str, Any]) -> tuple[Any, Any, Any, Any]:
        te, tb = values["Te"], values["Tb"]
        g_t, g_b, g_g = values["torque_split"], values["brake_balance"], self.config.gear_ratio
        front = 0.5 * ((1 - g_t) * te * g_g + tb * g_b)  # Eq. (30)
        rear = 0.5 * (g_t * te * g_g + tb * (1 - g_b))  # Eq. (31)
        return front, front, rear, rear

    def motor_speed(self, values: Mapping[str, Any], wheel_speeds: Sequence[Any]) -> Any:
        """Motor speed behind a central differential of torque split gamma_T (power-consistent)."""
        g_t = values["torque_split"]
        front = 0.5 * (wheel_speeds[0] + wheel_speeds[1])
        rear = 0.5 * (wheel_speeds[2] + wheel_speeds[3])
        return self.config.gear_ratio * ((1 - g_t) * front + g_t * rear)

    def constraints(self, values: Mapping[str, Any], wheel_speeds: Sequence[Any]) -> Sequence[Constraint]:
        c = self.config
        w_e = self.motor_speed(values, wheel_speeds)
        te, tb = values["Te"], values["Tb"]
        return (Constraint(name="motor_power", expr=w_e * te - c.max_power, scale=c.max_power),  # Eq. (37)
                Constraint(name="motor_speed", expr=w_e - self.max_speed, scale=self.max_speed),  # Eq. (38)
                # Eq. (39) relaxed: Te >= 0 and Tb <= 0 make -Te*Tb >= 0; allow a sliver above zero
                Constraint(name="drive_brake_exclusive", expr=-te * tb / (c.max_torque * c.max_brake_torque),
                           upper=c.complementarity, scale=max(c.complementarity, 1e-6), points=c.exclusive_at))

    def outputs(self, values: Mapping[str, Any], wheel_speeds: Sequence[Any]) -> Sequence[Output]:
        w_e = self.motor_speed(values, wheel_speeds)
        return (Output(name="motor_speed", expr=w_e, unit="rad/s", description="motor speed"),
                Output(name="motor_power", expr=w_e * values["Te"], unit="W", description="motor power"))

    def max_drive_torque(self, wheel_speed: np.ndarray, params: Mapping[str, float]) -> np.ndarray:
        c = self.config
        w_e = np.maximum(np.asarray(wheel_speed, float) * c.gear_ratio, 1e-6)
        te = np.minimum(c.max_torque, c.max_power / w_e)
        return np.where(w_e < self.max_speed, te * c.gear_ratio, 0.0)

    def guess_controls(self, total_torque: np.ndarray, params: Mapping[str, float]) -> dict[str, np.ndarray]:
        t = np.asarray(total_torque, float)
        c = self.config
        return {"Te": np.clip(t, 0.0, None) / c.gear_ratio, "Tb": np.clip(t, -c.max_brake_torque, 0.0)}


@hookimpl
def aerokit_register_powertrains(registry):
    """Register the ``electric_4wd`` powertrain."""
    registry.add_powertrain("electric_4wd", Electric4WD)
