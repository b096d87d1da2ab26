"""Rear-wheel steering (docs/active-systems.md): both rear road wheels steer by one angle, a
control over the lap with the actuator's range and rate limit, registered like any third
party's device. It sets the chassis input ``rear_steer``: the rear wheels' slip angles
(Eqs. 15-16) and their forces' directions in the force and moment sums (Eqs. 6-8) turn with it.
Positive is to the left, as the front steering angle: the same sign as delta is in phase.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import attrs

from aerokit import AeroCoefficients, Device, VarSpec, hookimpl
from aerokit.config import field, gt, optional, weights3

RAD = 180.0 / math.pi


@attrs.frozen(kw_only=True)
class RearSteerConfig:
    max_angle: float = field(unit="deg", default=3.0, validator=gt(0.0),
                             doc="largest rear road-wheel angle either way (road cars: 2-5 deg)")
    rate_limit: float | None = field(unit="deg/s", default=20.0, validator=optional(gt(0.0)),
                                     doc="the actuator's largest rate of change")
    regularisation: tuple[float, ...] = field(default=(0.0, 0.0, 0.1), validator=weights3,
                                              doc="r0, r1, r2 on the angle, in rad (Eq. 43)")


class RearSteer(Device):
    """Both rear wheels steered by the control ``angle`` (deg, positive to the left)."""

    Config = RearSteerConfig
    summary = "rear-wheel steering: both rear wheels steered by one angle, a control"

    def controls(self) -> Sequence[VarSpec]:
        c = self.config
        return (VarSpec(name="angle", unit="deg", lower=-c.max_angle, upper=c.max_angle, scale=1.0, initial=0.0,
                        rate_limit=c.rate_limit, regularisation=c.regularisation, reg_unit=RAD,
                        description="rear road-wheel steering angle (positive to the left)"),)

    def chassis_inputs(self, values):
        return {"rear_steer": values["angle"] / RAD}

    def aero(self, values) -> AeroCoefficients:
        return AeroCoefficients()

    def force_height(self) -> float:
        return 0.0


@hookimpl
def aerokit_register_devices(registry):
    """Register ``rear_steer``."""
    registry.add_device("rear_steer", RearSteer)
