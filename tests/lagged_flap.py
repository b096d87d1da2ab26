"""A device with a state of its own, for the tests: a flap whose angle follows its command
through a first-order lag (an actuator of time constant tau), d(angle)/dt = (command - angle) / tau.

The angle is a periodic component state (the lap ends where it starts); the flap adds rear
downforce and drag in proportion to it (its own aero law, no aero-map element) and records its
drag power, declared integrated, so that both a device state and a device's integrated output
pass through every stage that shows them. Registered in-process (``PLUGIN``), never installed.
"""

from __future__ import annotations

from collections.abc import Sequence

import attrs

from aerokit import AeroCoefficients, Device, Output, StateSpec, VarSpec, hookimpl
from aerokit.config import field


@attrs.frozen(kw_only=True)
class LaggedFlapConfig:
    tau: float = field(default=0.25, unit="s", doc="the actuator's time constant")
    max_angle: float = field(default=10.0, unit="deg", doc="largest command and angle")
    cl_per_deg: float = field(default=-0.004, unit="1/deg", doc="rear lift coefficient per degree (downforce < 0)")
    cd_per_deg: float = field(default=0.0015, unit="1/deg", doc="drag coefficient per degree")


class LaggedFlap(Device):
    """A rear flap behind a first-order actuator: command (control) -> angle (periodic state)."""

    Config = LaggedFlapConfig
    summary = "test flap: its angle lags its command by a first-order actuator"

    def controls(self) -> Sequence[VarSpec]:
        c = self.config
        return (VarSpec(name="command", unit="deg", lower=0.0, upper=c.max_angle, scale=c.max_angle,
                        initial=c.max_angle / 2, rate_limit=200.0, regularisation=(0.0, 1e-4, 0.0), reg_unit=1.0,
                        description="the angle the actuator is asked for"),)

    def states(self) -> Sequence[StateSpec]:
        return (StateSpec(name="angle", unit="deg", lower=0.0, upper=self.config.max_angle,
                          scale=self.config.max_angle, closure="periodic", description="the flap's angle"),)

    def state_rates(self, values, point):
        return {"angle": (values["command"] - values["angle"]) / self.config.tau}

    def aero(self, values) -> AeroCoefficients:
        a = values["angle"]
        return AeroCoefficients(CL_rear=self.config.cl_per_deg * a, CD=self.config.cd_per_deg * a)

    def outputs(self, values, point) -> Sequence[Output]:
        rho_a = self.context.vehicle.air_density * self.context.vehicle.frontal_area
        drag = 0.5 * rho_a * self.config.cd_per_deg * values["angle"] * point.vx ** 2
        return (Output(name="drag_power", expr=drag * point.vx, unit="W", integrate=True,
                       description="the power the flap's drag takes"),)


class _Plugin:
    @hookimpl
    def aerokit_register_devices(self, registry):
        registry.add_device("lagged_flap", LaggedFlap)


#: (name, plugin object) for ``make_plugin_manager(extra=[PLUGIN])``
PLUGIN = ("lagged_flap_plugin", _Plugin())
