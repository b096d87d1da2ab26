"""The DRS flap device: one control (how far open, 0-1), its aero effect, and its activation zones.

Uses only aerokit's public API: ``aerokit.Device``, ``VarSpec``, ``Constraint``, ``Output``,
``AeroCoefficients`` and the config helpers of ``aerokit.config`` (``height_field``: the height
of its drag, which ``Device.force_height()`` reads).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import attrs
import casadi as ca

from aerokit import AeroCoefficients, Constraint, Device, Output, VarSpec
from aerokit.config import field, ge, gt, height_field, optional, weights3


def _zones(_inst, attr, value):
    for z in value:
        if len(z) != 2 or not z[0] < z[1]:
            raise ValueError(f"each zone must be [start, end] in metres with start < end (got {list(z)})")


@attrs.frozen(kw_only=True)
class DRSFlapConfig:
    zones: tuple[tuple[float, ...], ...] = field(unit="m", validator=_zones,
                                                 doc="activation zones [[start, end], ...] along the centre line")
    drag_delta: float = field(unit="-", default=-0.045, doc="change of C_D when fully open (< 0: less drag)")
    rear_lift_delta: float = field(unit="-", default=0.08,
                                   doc="change of C_L,rear when fully open (> 0: less rear downforce)")
    rate_limit: float = field(unit="1/s", default=4.0, validator=gt(0.0),
                              doc="opening or closing rate (fully open in 1/rate seconds)")
    regularisation: tuple[float, ...] = field(default=(0.0, 0.0, 0.1), validator=weights3,
                                              doc="r0, r1, r2 of Eq. (43) on the opening")
    max_lateral_acceleration: float | None = field(unit="m/s^2", default=None, validator=optional(ge(0.0)),
                                                   doc="optional: the flap may be open only while |a_y| stays below this")
    height: float | None = height_field("height of its drag change (default: vehicle h_rw)")


class DRSFlap(Device):
    """A rear-wing flap: open in 0-1, allowed only inside its zones."""

    Config = DRSFlapConfig
    summary = "DRS rear-wing flap: cuts drag and rear downforce, open only inside named zones"

    def controls(self) -> Sequence[VarSpec]:
        c = self.config
        return (VarSpec(name="open", unit="-", lower=0.0, upper=1.0, scale=1.0, initial=0.0, rate_limit=c.rate_limit,
                        regularisation=c.regularisation, description="DRS flap opening (0 closed, 1 open)"),)

    def aero(self, values: Mapping[str, Any]) -> AeroCoefficients:
        o = values["open"]
        c = self.config
        # the flap sits across the whole rear wing: the lift change is shared equally by both sides
        return AeroCoefficients(CD=c.drag_delta * o, CL_rear=c.rear_lift_delta * o,
                                CL_left=0.5 * c.rear_lift_delta * o, CL_right=0.5 * c.rear_lift_delta * o)

    def allowed(self, s: Any) -> Any:
        """1 inside an activation zone, 0 outside (s is track data, so this is a constant per point)."""
        inside = 0
        for start, end in self.config.zones:
            inside = inside + (s >= start) * (s <= end)
        return ca.fmin(inside, 1)

    def constraints(self, values, point) -> Sequence[Constraint]:
        out = [Constraint(name="zone", expr=values["open"] - self.allowed(point.s), upper=0.0, scale=1.0)]
        amax = self.config.max_lateral_acceleration
        if amax is not None:
            out.append(Constraint(name="lateral", expr=values["open"] * (point.ay ** 2 - amax ** 2), upper=0.0,
                                  scale=amax ** 2))
        return out

    def outputs(self, values, point) -> Sequence[Output]:
        return (Output(name="allowed", expr=self.allowed(point.s), unit="-", description="DRS allowed here"),)
