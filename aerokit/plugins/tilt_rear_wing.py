"""A rear wing with an adjustable angle of attack (0-30 deg) and tilt (+-12 deg) (Section 2).

Each degree of freedom is ``"active"`` (a control over the lap), ``"static"`` (one design
parameter, fixed or optimised) or ``"off"`` (held at zero). A positive tilt raises the right
side: the downforce on the right rises, on the left falls, and the side force points right
(toward the raised side, Section 6.1). The side force acts at the rear axle (C_S,rear) and its
drag and side force at the rear-wing height (Eqs. 20-21).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import attrs

from aerokit import AeroCoefficients, Device, ParamSpec, VarSpec, hookimpl
from aerokit.config import Param, field, gt, height_field, one_of, optional, weights3

RAD = 180.0 / math.pi


@attrs.frozen(kw_only=True)
class TiltRearWingConfig:
    aoa: str = field(default="active", validator=one_of("active", "static", "off"),
                     doc="angle of attack: 'active', 'static' or 'off' (0 deg)")
    tilt: str = field(default="off", validator=one_of("active", "static", "off"),
                      doc="tilt: 'active', 'static' or 'off' (0 deg)")
    static_aoa: Param | None = field(unit="deg", default=None, doc="angle of attack when static")
    static_tilt: Param | None = field(unit="deg", default=None, doc="tilt when static")
    aoa_initial: float = field(unit="deg", default=8.0, doc="initial guess of an active angle of attack")
    aoa_rate_limit: float | None = field(unit="deg/s", default=60.0, validator=optional(gt(0.0)),
                                         doc="rate limit of the angle of attack (Table 5: 60 deg/s)")
    aoa_regularisation: tuple[float, ...] = field(default=(0.0, 0.0, 0.9), validator=weights3,
                                                  doc="r0, r1, r2 on the angle of attack, in rad (Table 5)")
    tilt_rate_limit: float | None = field(unit="deg/s", default=24.0, validator=optional(gt(0.0)),
                                          doc="rate limit of the tilt (Table 5: 24 deg/s)")
    tilt_regularisation: tuple[float, ...] = field(default=(0.005, 0.0, 0.4), validator=weights3,
                                                   doc="r0, r1, r2 on the tilt, in rad (Table 5)")
    aoa_element: str = field(default="RW", doc="aero-map element of the angle of attack")
    tilt_element: str = field(default="TW", doc="aero-map element of the tilt")
    map: str | None = field(default=None, doc="aero-map file (default: the run's [aero] map)")
    height: float | None = height_field()

    def __attrs_post_init__(self):
        if self.aoa == "static" and self.static_aoa is None:
            raise ValueError("aoa = 'static' needs static_aoa (a number, or {optimise = true, min, max})")
        if self.tilt == "static" and self.static_tilt is None:
            raise ValueError("tilt = 'static' needs static_tilt (a number, or {optimise = true, min, max})")


class TiltRearWing(Device):
    Config = TiltRearWingConfig
    summary = "rear wing with angle of attack and tilt, each static, active or off"

    def __init__(self, *, name, config, context):
        super().__init__(name=name, config=config, context=context)
        amap = context.aero_map_for(config.map)
        self._aoa = amap.element(config.aoa_element, where=f"devices.{name}")
        self._tilt = amap.element(config.tilt_element, where=f"devices.{name}")

    def controls(self) -> Sequence[VarSpec]:
        c = self.config
        out = []
        if c.aoa == "active":
            lo, hi = self._aoa.range
            out.append(VarSpec(name="aoa", unit="deg", lower=lo, upper=hi, scale=10.0,
                               initial=min(max(c.aoa_initial, lo), hi), rate_limit=c.aoa_rate_limit,
                               regularisation=c.aoa_regularisation, reg_unit=RAD,
                               description="rear wing angle of attack"))
        if c.tilt == "active":
            lo, hi = self._tilt.range
            out.append(VarSpec(name="tilt", unit="deg", lower=lo, upper=hi, scale=5.0, initial=0.0,
                               rate_limit=c.tilt_rate_limit, regularisation=c.tilt_regularisation, reg_unit=RAD,
                               description="rear wing tilt (positive raises the right side)"))
        return tuple(out)

    def parameters(self) -> Sequence[ParamSpec]:
        out = []
        for dof, elem, param in (("aoa", self._aoa, self.config.static_aoa), ("tilt", self._tilt, self.config.static_tilt)):
            if getattr(self.config, dof) != "static":
                continue
            lo, hi = param.bounds(elem.range)
            if lo < elem.range[0] - 1e-9 or hi > elem.range[1] + 1e-9:
                raise ValueError(f"static_{dof} bounds [{lo:g}, {hi:g}] deg lie outside the aero map's range "
                                 f"[{elem.range[0]:g}, {elem.range[1]:g}] deg")
            out.append(param.spec(dof, "deg", elem.range, scale=10.0, description=f"static rear wing {dof}"))
        return tuple(out)

    def aero(self, values: Mapping[str, Any]) -> AeroCoefficients:
        parts = []
        if self.config.aoa != "off":
            parts.append(self._aoa.delta(values["aoa"]))
        if self.config.tilt != "off":
            parts.append(self._tilt.delta(values["tilt"]))
        return AeroCoefficients.total(parts)

    def elements(self) -> Sequence[str]:
        """The elements of the degrees of freedom that are not "off" (those add nothing)."""
        c = self.config
        return tuple(e for dof, e in ((c.aoa, c.aoa_element), (c.tilt, c.tilt_element)) if dof != "off")


@hookimpl
def aerokit_register_devices(registry):
    """Register the ``tilt_rear_wing`` device."""
    registry.add_device("tilt_rear_wing", TiltRearWing)
