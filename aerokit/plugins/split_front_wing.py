"""A front wing split into left and right elements, each static, active or linked (Section 2).

Each element's angle of attack (0-10 deg in the study) is either

- ``"active"``: a control of its own over the lap (rate limit and regularisation of Table 5),
- ``"static"``: one design parameter for the lap (fixed, or optimised within bounds),
- ``"linked"``: it follows the other element (so ``left = "active", right = "linked"`` is one
  symmetric active wing, configuration C3; both ``"active"`` is the asymmetric wing of C4).

The aero map elements (default ``FW_L``, ``FW_R``) give each element's increments (Eq. 25).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import attrs

from aerokit import AeroCoefficients, Device, ParamSpec, VarSpec, hookimpl
from aerokit.config import Param, field, gt, height_field, one_of, optional, weights3

RAD = 180.0 / math.pi  # deg per rad: regularisation weights act on radians


@attrs.frozen(kw_only=True)
class SplitFrontWingConfig:
    left: str = field(default="active", validator=one_of("active", "static", "linked"),
                      doc="left element: 'active', 'static' or 'linked' (follows the right)")
    right: str = field(default="linked", validator=one_of("active", "static", "linked"),
                       doc="right element: 'active', 'static' or 'linked' (follows the left)")
    static_angle: Param | None = field(unit="deg", default=None,
                                       doc="angle of a static element: a number or {optimise, min, max, value}")
    min_angle: float | None = field(unit="deg", default=None, doc="lower bound of an active element (default: map range)")
    max_angle: float | None = field(unit="deg", default=None, doc="upper bound of an active element (default: map range)")
    initial: float = field(unit="deg", default=5.0, doc="initial guess of an active element")
    rate_limit: float | None = field(unit="deg/s", default=20.0, validator=optional(gt(0.0)),
                                     doc="rate limit of an active element (Table 5: 20 deg/s)")
    regularisation: tuple[float, ...] = field(default=(0.0, 0.0, 0.3), validator=weights3,
                                              doc="r0, r1, r2 of Eq. (43) on an active element, in rad (Table 5)")
    left_element: str = field(default="FW_L", doc="aero-map element of the left side")
    right_element: str = field(default="FW_R", doc="aero-map element of the right side")
    map: str | None = field(default=None, doc="aero-map file (default: the run's [aero] map)")
    height: float | None = height_field()

    def __attrs_post_init__(self):
        if self.left == "linked" and self.right == "linked":
            raise ValueError("left and right cannot both be 'linked'; make one 'active' or 'static'")
        if "static" in (self.left, self.right) and self.static_angle is None:
            raise ValueError("a 'static' element needs static_angle (a number, or {optimise = true, min, max})")


class SplitFrontWing(Device):
    """Left and right front-wing elements driven by controls or parameters."""

    Config = SplitFrontWingConfig
    summary = "split front wing: left and right elements, each static, active or linked"

    def __init__(self, *, name, config, context):
        super().__init__(name=name, config=config, context=context)
        amap = context.aero_map_for(config.map)
        where = f"devices.{name}"
        self._elem = {"left": amap.element(config.left_element, where=where),
                      "right": amap.element(config.right_element, where=where)}
        lo = max(e.range[0] for e in self._elem.values())
        hi = min(e.range[1] for e in self._elem.values())
        self._range = (lo, hi)
        self._bounds = (lo if config.min_angle is None else config.min_angle,
                        hi if config.max_angle is None else config.max_angle)
        if not (lo - 1e-9 <= self._bounds[0] < self._bounds[1] <= hi + 1e-9):
            raise ValueError(f"active angle bounds [{self._bounds[0]:g}, {self._bounds[1]:g}] deg must be increasing "
                             f"and inside the aero map's range [{lo:g}, {hi:g}] deg")

    def _source(self, side: str) -> tuple[str, str]:
        """(kind, variable name) driving ``side``: ('control'|'param', local name)."""
        mode = getattr(self.config, side)
        other = "right" if side == "left" else "left"
        if mode == "linked":
            return self._source(other)
        if mode == "static":
            return "param", "angle"
        both_active = self.config.left == "active" and self.config.right == "active"
        return "control", (f"angle_{side}" if both_active else "angle")

    def controls(self) -> Sequence[VarSpec]:
        names = sorted({n for kind, n in (self._source("left"), self._source("right")) if kind == "control"})
        c = self.config
        return tuple(VarSpec(name=n, unit="deg", lower=self._bounds[0], upper=self._bounds[1], scale=5.0,
                             initial=min(max(c.initial, self._bounds[0]), self._bounds[1]), rate_limit=c.rate_limit,
                             regularisation=c.regularisation, reg_unit=RAD,
                             description=("front wing angle of attack (both elements)" if n == "angle" else
                                          f"front wing {n.removeprefix('angle_')} element angle of attack"))
                     for n in names)

    def parameters(self) -> Sequence[ParamSpec]:
        if "static" not in (self.config.left, self.config.right):
            return ()
        a = self.config.static_angle
        lo, hi = a.bounds(self._range)
        if lo < self._range[0] - 1e-9 or hi > self._range[1] + 1e-9:
            raise ValueError(f"static_angle bounds [{lo:g}, {hi:g}] deg lie outside the aero map's range "
                             f"[{self._range[0]:g}, {self._range[1]:g}] deg")
        return (a.spec("angle", "deg", self._range, scale=10.0, description="static front wing element angle"),)

    def aero(self, values: Mapping[str, Any]) -> AeroCoefficients:
        return AeroCoefficients.total(self._elem[side].delta(values[self._source(side)[1]])
                                      for side in ("left", "right"))

    def elements(self) -> Sequence[str]:
        return (self.config.left_element, self.config.right_element)


@hookimpl
def aerokit_register_devices(registry):
    """Register the ``split_front_wing`` device."""
    registry.add_device("split_front_wing", SplitFrontWing)
