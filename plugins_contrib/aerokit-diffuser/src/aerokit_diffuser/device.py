"""The underbody diffuser: a flap at the diffuser's exit whose angle (deg) changes the underbody's
downforce and drag.

``mode = "active"``: the angle is a control over the lap (rate-limited, regularised), e.g. flat
on the straights for less drag and raised in the corners; ``mode = "static"``: one angle for the
lap, a design parameter fixed or optimised (``static_angle = { optimise = true }``). Its
coefficient changes are polynomials of the angle without a constant term (Eq. 25), shared by
the axles as ``front_share`` says and equally by the sides (a symmetric device). Its drag acts
near the ground: at the vehicle's ride height unless ``height`` is set. Outputs: the downforce
and the drag it adds.

Written from aerokit's README.md, docs/plugins.md and its public API only.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import attrs

from aerokit import AeroCoefficients, Device, Output, ParamSpec, PointState, VarSpec, polynomial
from aerokit.config import Param, between, field, gt, height_field, one_of, weights3

RAD = 180.0 / math.pi  # deg per rad: the regularisation weights act on radians, as the built-in wings'


def _coefficients(_inst, attribute, value):
    if not value or not all(math.isfinite(p) for p in value):
        raise ValueError(f"must be the polynomial coefficients P(1), P(2), ... (at least one, finite; got {list(value)})")


@attrs.frozen(kw_only=True)
class DiffuserConfig:
    mode: str = field(default="active", validator=one_of("active", "static"),
                      doc="'active': the flap angle is a control over the lap; 'static': one angle, static_angle")
    max_angle: float = field(unit="deg", default=15.0, validator=between(1.0, 30.0),
                             doc="largest flap angle (the polynomials' range starts at 0 deg)")
    static_angle: Param = field(unit="deg", range=(0.0, 30.0), default=Param(value=8.0),
                                doc="the flap angle when static: a number (fixed) or {optimise = true, min, max, value}; "
                                    "at most max_angle")
    lift: tuple[float, ...] = field(unit="-", default=(-4.0e-3, 1.0e-4), validator=_coefficients,
                                    doc="P(1), P(2), ... of the change of C_L over the angle in deg (< 0: downforce)")
    drag: tuple[float, ...] = field(unit="-", default=(6.0e-4, 2.0e-5), validator=_coefficients,
                                    doc="P(1), P(2), ... of the change of C_D over the angle in deg")
    front_share: float = field(unit="-", default=0.4, validator=between(0.0, 1.0),
                               doc="share of its downforce on the front axle")
    rate_limit: float = field(unit="deg/s", default=30.0, validator=gt(0.0), doc="largest flap rate when active")
    regularisation: tuple[float, ...] = field(unit="-", default=(0.0, 0.0, 0.5), validator=weights3,
                                              doc="r0, r1, r2 of Eq. (43) on an active flap angle, in rad")
    height: float | None = height_field("height at which its drag acts (default: the vehicle's ride height)")

    def __attrs_post_init__(self):
        hi = self.static_angle.upper if self.static_angle.upper is not None else self.static_angle.value
        if self.mode == "static" and max(hi, self.static_angle.value) > self.max_angle:
            raise ValueError(f"static_angle must stay within 0 to max_angle = {self.max_angle:g} deg")


class Diffuser(Device):
    """An underbody diffuser flap: active or static."""

    Config = DiffuserConfig
    summary = "active underbody diffuser flap (or one static angle): downforce for drag, near the ground"

    def controls(self) -> Sequence[VarSpec]:
        c = self.config
        if c.mode != "active":
            return ()
        return (VarSpec(name="angle", unit="deg", lower=0.0, upper=c.max_angle, scale=5.0,
                        initial=0.5 * c.max_angle, rate_limit=c.rate_limit, regularisation=c.regularisation,
                        reg_unit=RAD, description="diffuser flap angle"),)

    def parameters(self) -> Sequence[ParamSpec]:
        c = self.config
        if c.mode != "static":
            return ()
        return (c.static_angle.spec("angle", "deg", (0.0, c.max_angle), scale=5.0,
                                    description="static diffuser flap angle"),)

    def _deltas(self, angle: Any) -> tuple[Any, Any]:
        """Eq. (25): the changes of C_L and C_D at ``angle`` (deg)."""
        return polynomial(self.config.lift, angle), polynomial(self.config.drag, angle)

    def aero(self, values: Mapping[str, Any]) -> AeroCoefficients:
        lift, drag = self._deltas(values["angle"])
        share = self.config.front_share
        return AeroCoefficients(CL_front=share * lift, CL_rear=(1.0 - share) * lift,
                                CL_left=0.5 * lift, CL_right=0.5 * lift, CD=drag)

    def force_height(self) -> float:
        h = self.config.height
        return self.context.vehicle.ride_height if h is None else h

    def outputs(self, values: Mapping[str, Any], point: PointState) -> Sequence[Output]:
        v = self.context.vehicle
        q = 0.5 * v.air_density * v.frontal_area * point.vx ** 2  # dynamic pressure times A_ref
        lift, drag = self._deltas(values["angle"])
        return (Output(name="downforce", expr=-q * lift, unit="N", description="downforce the diffuser adds"),
                Output(name="drag", expr=q * drag, unit="N", description="drag the diffuser adds"))
