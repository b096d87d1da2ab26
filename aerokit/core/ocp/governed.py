"""A device whose controls follow a control law (aerokit.core.contract.laws).

:func:`govern` wraps a device built from its plugin: the wrapper is a Device like any other, so
the assembler composes it without knowing there is a law. It adds the law's weights as design
parameters (``law.<control>.<weight>``, shown as ``<device>.law.<control>.<weight>``) and, for each
commanded control u, the constraint u = sum_i c_i b_i(signals) once per interval, at its first
collocation point: the control is sampled as a controller samples it, and between those points
it keeps its interpolation, bounds and rate limits. Everything else is the device's own.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..config.laws import LawConfig
from ..contract.errors import ConfigError
from ..contract.interfaces import Device, PointState
from ..contract.laws import ControlLaw, law_value
from ..contract.variables import Constraint, ParamSpec

PREFIX = "law"


class Governed(Device):
    """``device`` with ``laws`` (control name -> ControlLaw) commanding some of its controls."""

    def __init__(self, device: Device, laws: Mapping[str, ControlLaw], law_config: LawConfig):
        self.device = device
        self.laws = dict(laws)
        self.law_config = law_config
        self.Config = type(device).Config
        super().__init__(name=device.name, config=device.config, context=device.context)
        self._own = {p.name for p in device.parameters()} | {c.name for c in device.controls()} | \
            {x.name for x in device.states()}

    # the law's part -----------------------------------------------------------------------------
    def weight_names(self, control: str) -> list[str]:
        return [f"{PREFIX}.{control}.{c.name}" for c in self.laws[control].coefficients()]

    def parameters(self):
        out = list(self.device.parameters())
        cfg = self.law_config
        for control, law in self.laws.items():
            given = cfg.coefficients.get(control)
            for i, c in enumerate(law.coefficients()):
                value = given[i] if given else c.initial
                lo, hi = (value, value) if cfg.fixed else (c.lower, c.upper)
                out.append(ParamSpec(name=f"{PREFIX}.{control}.{c.name}", unit=law.control.unit, value=value,
                                     optimise=not cfg.fixed, lower=lo, upper=hi, scale=law.control.scale,
                                     description=f"weight {c.name} of the {cfg.form} law of {control}"))
        return out

    def constraints(self, values: Mapping[str, Any], point: PointState):
        out = list(self.device.constraints(self._theirs(values), point))
        signals = {"vx": point.vx, "ax": point.ax, "ay": point.ay, "yaw_rate": point.yaw_rate, "steer": point.steer}
        for control, law in self.laws.items():
            weights = [values[n] for n in self.weight_names(control)]
            u = law_value(law, signals, weights)
            out.append(Constraint(name=f"{PREFIX}_{control}", expr=values[control] - u, lower=0.0, upper=0.0,
                                  scale=law.control.scale, points="first"))
        return out

    # the device's own ---------------------------------------------------------------------------
    def _theirs(self, values: Mapping[str, Any]) -> dict:
        return {k: v for k, v in values.items() if k in self._own}

    def controls(self):
        return self.device.controls()

    def states(self):
        return self.device.states()

    def summaries(self):
        return self.device.summaries()

    def aero(self, values):
        return self.device.aero(self._theirs(values))

    def elements(self):
        return self.device.elements()

    def force_height(self):
        return self.device.force_height()

    def outputs(self, values, point):
        return self.device.outputs(self._theirs(values), point)

    def state_rates(self, values, point):
        return self.device.state_rates(self._theirs(values), point)


def govern(device: Device, law_config: LawConfig | None, where: str, source: str) -> Device:
    """``device`` itself without a law; else the :class:`Governed` device, or ConfigError naming
    ``where`` (the device's key path) when the law names a control the device lacks."""
    if law_config is None:
        return device
    names = [c.name for c in device.controls()]
    if not names:
        raise ConfigError(f"{source}: {where}.law: the device has no controls to command (its settings are "
                          "static parameters); make it active, or remove the law", source=source)
    chosen = list(law_config.controls) or names
    bad = [c for c in chosen if c not in names]
    if bad:
        raise ConfigError(f"{source}: {where}.law.controls: {', '.join(bad)} is not a control of the device; "
                          f"its controls: {', '.join(names)}", source=source)
    specs = {c.name: c for c in device.controls()}
    laws = {c: law_config.cls(config=law_config.config, control=specs[c]) for c in chosen}
    for c, given in law_config.coefficients.items():
        if c not in laws:
            raise ConfigError(f"{source}: {where}.law.coefficients.{c}: not a control the law commands "
                              f"({', '.join(chosen)})", source=source)
        n = len(laws[c].coefficients())
        if len(given) != n:
            raise ConfigError(f"{source}: {where}.law.coefficients.{c}: the {law_config.form} law has {n} weights "
                              f"({', '.join(x.name for x in laws[c].coefficients())}); got {len(given)}",
                              source=source)
    if law_config.fixed:
        missing = [c for c in chosen if c not in law_config.coefficients]
        if missing:
            raise ConfigError(f"{source}: {where}.law: fixed = true needs the weights of every control it commands "
                              f"in coefficients (missing: {', '.join(missing)})", source=source)
    return Governed(device, laws, law_config)
