"""Active chassis settings (docs/active-systems.md): a design parameter of Table 7 made a control
over the lap, registered like any third party's device.

- ``active_brake_balance``: the front share of the brake torque, gamma_b (Eq. 30-31), by wire;
- ``active_torque_split``: the rear share of the drive torque, gamma_T (Eq. 30-31);
- ``active_roll_split``: the rear share of the roll stiffness, gamma_kphi (Eqs. 22-24), by active
  anti-roll bars.

Each sets its parameter in the car's place (``Device.chassis_inputs``), so the parameter is no
longer optimised; bounds and the actuator's rate limit are the device's. Held at one value
(``min = max``), each is the static car.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import ClassVar

import attrs

from aerokit import AeroCoefficients, Device, VarSpec, hookimpl
from aerokit.config import field, gt, optional, weights3


def _setting_config(what: str, low: float, high: float, start: float, rate: float):
    """The attrs Config of an active setting: its range, initial guess, rate limit and regulariser."""

    @attrs.frozen(kw_only=True)
    class Config:
        min: float = field(unit="-", default=low, doc=f"lowest {what}")
        max: float = field(unit="-", default=high, doc=f"highest {what}")
        initial: float = field(unit="-", default=start, doc=f"initial guess of the {what}")
        rate_limit: float | None = field(unit="1/s", default=rate, validator=optional(gt(0.0)),
                                         doc="the actuator's largest rate of change (its bandwidth)")
        regularisation: tuple[float, ...] = field(default=(0.0, 0.0, 0.01), validator=weights3,
                                                  doc="r0, r1, r2 on the setting (Eq. 43)")

        def __attrs_post_init__(self):
            if not 0.0 <= self.min <= self.max <= 1.0:
                raise ValueError(f"min and max: a share, 0 <= min <= max <= 1 (got {self.min}, {self.max})")

    return Config


class ActiveSetting(Device):
    """A share the car sets as a control: ``target`` names the chassis input it replaces."""

    target: ClassVar[str]
    control: ClassVar[str]
    what: ClassVar[str]

    def controls(self) -> Sequence[VarSpec]:
        c = self.config
        return (VarSpec(name=self.control, unit="-", lower=c.min, upper=c.max, scale=0.2,
                        initial=min(max(c.initial, c.min), c.max), rate_limit=c.rate_limit,
                        regularisation=c.regularisation, reg_unit=1.0, description=self.what),)

    def chassis_inputs(self, values):
        return {self.target: values[self.control]}

    def aero(self, values) -> AeroCoefficients:
        return AeroCoefficients()

    def force_height(self) -> float:
        return 0.0


class ActiveBrakeBalance(ActiveSetting):
    Config = _setting_config("front share of the brake torque", 0.4, 0.9, 0.65, 2.0)
    summary = "brake-by-wire: the front share of the brake torque (gamma_b) as a control"
    target, control, what = "powertrain.brake_balance", "brake_balance", "front share of the brake torque"


class ActiveTorqueSplit(ActiveSetting):
    Config = _setting_config("rear share of the drive torque", 0.3, 0.9, 0.7, 2.0)
    summary = "active torque distribution: the rear share of the drive torque (gamma_T) as a control"
    target, control, what = "powertrain.torque_split", "torque_split", "rear share of the drive torque"


class ActiveRollSplit(ActiveSetting):
    Config = _setting_config("rear share of the roll stiffness", 0.3, 0.7, 0.5, 1.0)
    summary = "active anti-roll bars: the rear share of the roll stiffness (gamma_kphi) as a control"
    target, control, what = "roll_stiffness_split", "roll_stiffness_split", "rear share of the roll stiffness"


@hookimpl
def aerokit_register_devices(registry):
    """Register ``active_brake_balance``, ``active_torque_split`` and ``active_roll_split``."""
    registry.add_device("active_brake_balance", ActiveBrakeBalance)
    registry.add_device("active_torque_split", ActiveTorqueSplit)
    registry.add_device("active_roll_split", ActiveRollSplit)
