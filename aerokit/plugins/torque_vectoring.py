"""Left/right torque vectoring on each driven axle (docs/active-systems.md), registered like any
third party's device. A control per axle, the torque difference dT = T_right - T_left at the
wheels, sets the chassis input ``wheel_torque_offsets`` (-dT/2 left, +dT/2 right): each axle's
total torque, so the powertrain's own limits, are unchanged, and a positive dT turns the car to
the left (a yaw moment dT * t / (2 r_w), Eq. 8).

By default it is an active differential: torque moves across the axle within ``max_difference``.
With ``motor_torque`` and ``motor_power`` it is a car with one motor per wheel: each wheel's
torque (the powertrain's share and the offset) stays below the motor's torque at the wheel and
its power T * omega below the motor's power.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import attrs

from aerokit import WHEELS, AeroCoefficients, Constraint, Device, Output, VarSpec, hookimpl
from aerokit.config import field, gt, one_of, optional, weights3

AXLES = {"front": (0, 1), "rear": (2, 3)}


@attrs.frozen(kw_only=True)
class TorqueVectoringConfig:
    axles: str = field(default="both", validator=one_of("both", "front", "rear"),
                       doc="the axles whose torque is vectored: 'both', 'front' or 'rear'")
    max_difference: float = field(unit="N m", default=1500.0, validator=gt(0.0),
                                  doc="largest torque difference between an axle's wheels, at the wheels")
    rate_limit: float | None = field(unit="N m/s", default=2e4, validator=optional(gt(0.0)),
                                     doc="largest rate of change of the difference (Table 5's drive rate)")
    regularisation: tuple[float, ...] = field(default=(0.0, 0.0, 0.01), validator=weights3,
                                              doc="r0, r1, r2 on the difference, per max_difference (Eq. 43)")
    motor_torque: float | None = field(unit="N m", default=None, validator=optional(gt(0.0)),
                                       doc="one motor per wheel: its largest torque at the wheel (default: none, "
                                           "an active differential)")
    motor_power: float | None = field(unit="W", default=None, validator=optional(gt(0.0)),
                                      doc="one motor per wheel: its largest power")


class TorqueVectoring(Device):
    """A torque difference across each vectored axle (controls ``front``, ``rear``; N m)."""

    Config = TorqueVectoringConfig
    summary = "left/right torque vectoring on each driven axle (active differential or a motor per wheel)"

    def _axles(self) -> list[str]:
        return list(AXLES) if self.config.axles == "both" else [self.config.axles]

    def controls(self) -> Sequence[VarSpec]:
        c = self.config
        return tuple(VarSpec(name=a, unit="N m", lower=-c.max_difference, upper=c.max_difference,
                             scale=c.max_difference / 3, initial=0.0, rate_limit=c.rate_limit,
                             regularisation=c.regularisation, reg_unit=c.max_difference,
                             description=f"{a} axle torque difference, right minus left (turns left > 0)")
                     for a in self._axles())

    def chassis_inputs(self, values):
        offsets = [0.0] * 4
        for a in self._axles():
            left, right = AXLES[a]
            offsets[left], offsets[right] = -0.5 * values[a], 0.5 * values[a]
        return {"wheel_torque_offsets": tuple(offsets)}

    def aero(self, values) -> AeroCoefficients:
        return AeroCoefficients()

    def force_height(self) -> float:
        return 0.0

    def constraints(self, values, point) -> Sequence[Constraint]:
        c, out = self.config, []
        if point.wheel_torques is None:
            return out
        wheels = [i for a in self._axles() for i in AXLES[a]]
        for i in wheels:
            t, w = point.wheel_torques[i], point.wheel_speeds[i]
            if c.motor_torque is not None:
                out.append(Constraint(name=f"motor_torque_{WHEELS[i]}", expr=t, upper=c.motor_torque,
                                      lower=-math.inf, scale=c.motor_torque))
            if c.motor_power is not None:
                out.append(Constraint(name=f"motor_power_{WHEELS[i]}", expr=t * w, upper=c.motor_power,
                                      lower=-math.inf, scale=c.motor_power))
        return out

    def outputs(self, values, point) -> Sequence[Output]:
        if point.wheel_torques is None:
            return ()
        half_t = 0.5 * self.context.vehicle.track_width / self.context.vehicle.wheel_radius
        yaw = sum(values[a] for a in self._axles()) * half_t
        return (Output(name="yaw_moment", expr=yaw, unit="N m",
                       description="yaw moment of the torque differences through the tyres' longitudinal forces "
                                   "(anticlockwise +), dT t / (2 r_w) at steady wheel speed"),)


@hookimpl
def aerokit_register_devices(registry):
    """Register ``torque_vectoring``."""
    registry.add_device("torque_vectoring", TorqueVectoring)
