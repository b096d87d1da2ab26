"""A wing at one constant angle over the lap, fixed or optimised as a design parameter."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import attrs

from aerokit import AeroCoefficients, Device, ParamSpec, hookimpl
from aerokit.config import Param, field, height_field


@attrs.frozen(kw_only=True)
class StaticWingConfig:
    elements: tuple[str, ...] = field(doc="aero-map elements this wing drives at its one angle "
                                          "(e.g. [\"FW_L\", \"FW_R\"] for a symmetric front wing)")
    angle: Param = field(unit="deg", doc="wing angle: a number (fixed) or {optimise = true, min, max, value}")
    map: str | None = field(default=None, doc="aero-map file (default: the run's [aero] map)")
    height: float | None = height_field()

    def __attrs_post_init__(self):
        if not self.elements:
            raise ValueError("elements must name at least one aero-map element")


class StaticWing(Device):
    """Constant-angle wing: the sum of Eq. (25) over its elements at one angle."""

    Config = StaticWingConfig
    summary = "wing with a constant angle over the lap (fixed, or optimised as a design parameter)"

    def __init__(self, *, name, config, context):
        super().__init__(name=name, config=config, context=context)
        amap = context.aero_map_for(config.map)
        self._elements = [amap.element(e, where=f"devices.{name}.elements") for e in config.elements]
        self._range = (max(e.range[0] for e in self._elements), min(e.range[1] for e in self._elements))

    def parameters(self) -> Sequence[ParamSpec]:
        a = self.config.angle
        lo, hi = a.bounds(self._range)
        if lo < self._range[0] - 1e-9 or hi > self._range[1] + 1e-9 or not lo <= a.value <= hi and a.optimise:
            raise ValueError(f"angle bounds [{lo:g}, {hi:g}] deg lie outside the range the aero map was fitted "
                             f"over, [{self._range[0]:g}, {self._range[1]:g}] deg")
        if not a.optimise and not self._range[0] <= a.value <= self._range[1]:
            raise ValueError(f"angle {a.value:g} deg lies outside the aero map's range "
                             f"[{self._range[0]:g}, {self._range[1]:g}] deg")
        return (a.spec("angle", "deg", self._range, scale=10.0, description="wing angle"),)

    def aero(self, values: Mapping[str, Any]) -> AeroCoefficients:
        return AeroCoefficients.total(e.delta(values["angle"]) for e in self._elements)

    def elements(self) -> Sequence[str]:
        return self.config.elements


@hookimpl
def aerokit_register_devices(registry):
    """Register the ``static_wing`` device."""
    registry.add_device("static_wing", StaticWing)
