"""An active rear wing driven by an actuator that heats as it moves and loses speed when hot.

The wing's angle of attack is a state (deg) and the actuator's speed a control, omega (deg/s),
so the rate of motion is an input of the heat balance (a control's derivative is not):

    d(angle)/dt = omega
    d(T)/dt     = heating * omega^2 - T / cooling_time       (T: temperature above ambient, K)

Heat goes in with the square of the speed (resistive losses of a motor whose torque, and so
current, follows the speed against the wing's damping); Newton cooling takes it out. With
``derate = true`` the actuator's top speed falls with its temperature,

    omega^2 <= max_rate^2 * (1 - T / max_temperature),

so that at ``max_temperature`` it cannot move at all (a thermal cut-out, smoothed); without
derating the actuator keeps its top speed and its temperature is not bounded. Both states
are periodic: the lap ends as it starts, hot or cold, as on a flying lap. The aero increments
are the map element's (Eq. 25) at the angle, as for the built-in tilt_rear_wing.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import attrs

from aerokit import AeroCoefficients, Constraint, Device, Output, StateSpec, Summary, VarSpec
from aerokit.config import field, gt, height_field, weights3

RAD = 180.0 / math.pi


@attrs.frozen(kw_only=True)
class HotRearWingConfig:
    max_rate: float = field(unit="deg/s", default=60.0, validator=gt(0.0),
                            doc="the actuator's top speed when cold (Table 5's rate limit: 60 deg/s)")
    heating: float = field(unit="K s/deg^2", default=0.02, validator=gt(0.0),
                           doc="temperature rise per second per (deg/s)^2 of actuator speed")
    cooling_time: float = field(unit="s", default=20.0, validator=gt(0.0),
                                doc="time constant of the actuator's cooling to ambient")
    max_temperature: float = field(unit="K", default=20.0, validator=gt(0.0),
                                   doc="temperature above ambient at which the actuator stops")
    derate: bool = field(default=True, doc="the top speed falls with temperature (false: always max_rate)")
    initial_angle: float = field(unit="deg", default=8.0, doc="initial guess of the angle of attack")
    rate_regularisation: tuple[float, ...] = field(default=(1e-3, 0.0, 0.0), validator=weights3,
                                                   doc="r0, r1, r2 of Eq. (43) on the actuator speed, in rad/s")
    element: str = field(default="RW", doc="aero-map element of the angle of attack")
    map: str | None = field(default=None, doc="aero-map file (default: the run's [aero] map)")
    height: float | None = height_field()


class HotRearWing(Device):
    Config = HotRearWingConfig
    summary = "active rear wing whose actuator heats as it moves and slows down when hot"

    def __init__(self, *, name, config, context):
        super().__init__(name=name, config=config, context=context)
        self._element = context.aero_map_for(config.map).element(config.element, where=f"devices.{name}")

    def controls(self) -> Sequence[VarSpec]:
        c = self.config
        return (VarSpec(name="omega", unit="deg/s", lower=-c.max_rate, upper=c.max_rate, scale=c.max_rate / 2,
                        regularisation=c.rate_regularisation, reg_unit=RAD,
                        description="actuator speed: the rate of the angle of attack"),)

    def states(self) -> Sequence[StateSpec]:
        c = self.config
        lo, hi = self._element.range
        return (StateSpec(name="angle", unit="deg", lower=lo, upper=hi, scale=10.0,
                          start=min(max(c.initial_angle, lo), hi), description="rear wing angle of attack"),
                StateSpec(name="temperature", unit="K", lower=0.0, upper=c.max_temperature if c.derate else math.inf,
                          scale=c.max_temperature / 2, description="actuator temperature above ambient"))

    def state_rates(self, values: Mapping[str, Any], point) -> Mapping[str, Any]:
        c = self.config
        w = values["omega"]
        return {"angle": w, "temperature": c.heating * w ** 2 - values["temperature"] / c.cooling_time}

    def aero(self, values: Mapping[str, Any]) -> AeroCoefficients:
        return self._element.delta(values["angle"])

    def constraints(self, values: Mapping[str, Any], point) -> Sequence[Constraint]:
        c = self.config
        if not c.derate:
            return ()
        limit = c.max_rate ** 2 * (1 - values["temperature"] / c.max_temperature)
        return (Constraint(name="thermal_speed_limit", expr=values["omega"] ** 2 - limit, upper=0.0,
                           scale=c.max_rate ** 2),)

    def outputs(self, values: Mapping[str, Any], point) -> Sequence[Output]:
        return (Output(name="heat_input", expr=self.config.heating * values["omega"] ** 2, unit="K/s", integrate=True,
                       description="the actuator's heating rate (its temperature rise per second before cooling)"),)

    def summaries(self) -> Sequence[Summary]:
        return (Summary(name="peak_temperature", channel="temperature", take="max", unit="K",
                        label="actuator's peak temperature", description="the highest temperature over the lap"),
                Summary(name="heat_in", channel="heat_input", take="net", unit="K",
                        label="heat put in over the lap", description="the temperature rise the motion causes over "
                        "the lap, before cooling (what cooling must take out on a periodic lap)"))

    def elements(self) -> Sequence[str]:
        return (self.config.element,)
