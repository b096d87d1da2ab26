"""A device whose controls follow a control law (aerokit.core.contract.laws).

:func:`govern` wraps a device built from its plugin: the wrapper is a Device like any other, so
the assembler composes it without knowing there is a law. It adds the law's weights as design
parameters (``law.<control>.<weight>``, shown as ``<device>.law.<control>.<weight>``) and, for each
commanded control u, the constraint u = sum_i c_i b_i(signals) once per interval, at its first
collocation point: the control is sampled as a controller samples it, and between those points
it keeps its interpolation, bounds and rate limits. Everything else is the device's own.
"""

from __future__ import annotations

from collections.abc import Collection, Mapping
from typing import Any

import casadi as ca

from ..config.laws import LawConfig
from ..contract.errors import ConfigError
from ..contract.interfaces import Device, PointState, Powertrain
from ..contract.laws import SIGNALS, STATE_PREFIX, ControlLaw, law_value
from ..contract.variables import Constraint, Output, ParamSpec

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
        for control, u in self._commands(values, point).items():
            out.append(Constraint(name=f"{PREFIX}_{control}", expr=values[control] - u, lower=0.0, upper=0.0,
                                  scale=self.laws[control].control.scale, points="first"))
        return out

    def _signals(self, values: Mapping[str, Any], point: PointState) -> dict[str, Any]:
        out = {"vx": point.vx, "ax": point.ax, "ay": point.ay, "yaw_rate": point.yaw_rate, "steer": point.steer,
               "drive": point.drive, "brake": point.brake}
        out.update({STATE_PREFIX + x.name: values[x.name] for x in self.device.states()})
        return out

    def _commands(self, values: Mapping[str, Any], point: PointState) -> dict[str, Any]:
        """What each law commands at ``point``."""
        signals = self._signals(values, point)
        return {control: law_value(law, signals, [values[n] for n in self.weight_names(control)])
                for control, law in self.laws.items()}

    def inputs(self) -> list[str]:
        """The signals the laws read, each once."""
        return list(dict.fromkeys(k for law in self.laws.values() for k in law.inputs()))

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

    def chassis_inputs(self, values):
        return self.device.chassis_inputs(self._theirs(values))

    def elements(self):
        return self.device.elements()

    def force_height(self):
        return self.device.force_height()

    def outputs(self, values, point):
        """The device's outputs, and the law's: each signal it reads (``law.<signal>``) and what it
        commands (``law.<control>``), so that a result shows the law with its operating points."""
        out = list(self.device.outputs(self._theirs(values), point))
        signals = self._signals(values, point)
        for k in self.inputs():
            unit = SIGNALS[k][0] if k in SIGNALS else next(x.unit for x in self.device.states()
                                                            if STATE_PREFIX + x.name == k)
            out.append(Output(name=f"{PREFIX}.{k}", expr=signals[k], unit=unit,
                              description=f"signal {k} as the law reads it"))
        for control, u in self._commands(values, point).items():
            out.append(Output(name=f"{PREFIX}.{control}", expr=u, unit=self.laws[control].control.unit,
                              description=f"{control} as the {self.law_config.form} law commands it"))
        return out

    def state_rates(self, values, point):
        return self.device.state_rates(self._theirs(values), point)


def demand_signals(powertrain: Powertrain) -> set[str]:
    """The demand signals (``drive``, ``brake``) ``powertrain`` gives (:meth:`Powertrain.demands`)."""
    specs = [*powertrain.controls(), *powertrain.parameters(), *powertrain.states()]
    return set(powertrain.demands({x.name: ca.SX.sym(x.name) for x in specs}))


def govern(device: Device, law_config: LawConfig | None, where: str, source: str,
           demands: Collection[str] = ("drive", "brake")) -> Device:
    """``device`` itself without a law; else the :class:`Governed` device, or ConfigError naming
    ``where`` (the device's key path) when the law names a control the device lacks or a signal
    the car does not give (``demands``: the demand signals of its powertrain)."""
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
    sizes = {STATE_PREFIX + x.name: x.scale for x in device.states()}
    laws = {c: law_config.cls(config=law_config.config, control=specs[c], sizes=sizes) for c in chosen}
    for law in laws.values():
        for k in law.inputs():
            if k.startswith(STATE_PREFIX) and k not in sizes:
                raise ConfigError(f"{source}: {where}.law.inputs: {k} is not a state of the device; its states: "
                                  f"{', '.join(sizes) or '(none)'}", source=source)
            if k in ("drive", "brake") and k not in demands:
                raise ConfigError(f"{source}: {where}.law.inputs: the powertrain gives no {k} demand (its "
                                  f"demands(): {', '.join(sorted(demands)) or 'none'}); read another signal",
                                  source=source)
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
