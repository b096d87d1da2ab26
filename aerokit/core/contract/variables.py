"""Declarations of optimisation variables, design parameters and constraints.

Components (devices, tyres, powertrains and the chassis) describe what they add to the optimal
control problem with these records; the assembler turns them into NLP variables, bounds,
scaling, rate-limit constraints and regularisation terms. They hold numbers only, no CasADi.
"""

from __future__ import annotations

import math
from typing import Any

import attrs
from attrs import validators as v


def _finite_or_inf(instance, attribute, value):
    if value is None or math.isnan(value):
        raise ValueError(f"{attribute.name} must be a number (got {value!r})")


def _positive(instance, attribute, value):
    if not value > 0:
        raise ValueError(f"{attribute.name} of {instance.name!r} must be > 0, its typical magnitude (got {value!r})")


def _one_of(options: tuple[str, ...]):
    def check(instance, attribute, value):
        if value not in options:
            raise ValueError(f"{attribute.name} of {instance.name!r} must be one of {', '.join(map(repr, options))} "
                             f"(got {value!r})")
    return check


@attrs.frozen(kw_only=True)
class VarSpec:
    """One scalar variable of the optimal control problem (a state, control or algebraic).

    ``lower``/``upper`` are hard bounds in ``unit``; ``scale`` is its typical magnitude (the NLP
    works with value/scale); ``rate_limit`` (``unit`` per second, None = unlimited) bounds how
    fast a control may change; ``regularisation`` = (r0, r1, r2) are the weights of Eq. (43)
    applied to value/``reg_unit`` and its first and second derivatives over distance.
    """

    name: str = attrs.field(validator=v.matches_re(r"^[A-Za-z_][A-Za-z0-9_.]*$"))
    unit: str
    lower: float = attrs.field(default=-math.inf, converter=float, validator=_finite_or_inf)
    upper: float = attrs.field(default=math.inf, converter=float, validator=_finite_or_inf)
    scale: float = attrs.field(default=1.0, converter=float, validator=v.gt(0.0))
    initial: float = attrs.field(default=0.0, converter=float)
    rate_limit: float | None = attrs.field(default=None)
    regularisation: tuple[float, float, float] = attrs.field(default=(0.0, 0.0, 0.0), converter=tuple)
    reg_unit: float = attrs.field(default=1.0, converter=float, validator=v.gt(0.0))
    description: str = ""

    @rate_limit.validator
    def _check_rate(self, attribute, value):
        if value is not None and not value > 0:
            raise ValueError(f"rate limit of {self.name} must be > 0 (got {value})")

    def __attrs_post_init__(self):
        if not self.lower <= self.upper:
            raise ValueError(f"bounds of {self.name} are inverted: lower {self.lower} > upper {self.upper}")
        if len(self.regularisation) != 3 or any(w < 0 for w in self.regularisation):
            raise ValueError(f"regularisation of {self.name} must be three weights >= 0 (r0, r1, r2)")

    def prefixed(self, prefix: str) -> "VarSpec":
        return attrs.evolve(self, name=f"{prefix}.{self.name}")


#: how a design parameter a device sets in its place (Device.chassis_inputs) says so, at the end
#: of its description: "... (set by <device>)"; it is then no longer optimised
SET_BY = "(set by "

@attrs.frozen(kw_only=True)
class ParamSpec:
    """A design parameter: constant over the lap, either fixed at ``value`` or optimised in bounds.

    When ``optimise`` is true, ``value`` is the initial guess and ``lower``/``upper`` the bounds.
    """

    name: str = attrs.field(validator=v.matches_re(r"^[A-Za-z_][A-Za-z0-9_.]*$"))
    unit: str
    value: float = attrs.field(converter=float)
    optimise: bool = False
    lower: float = attrs.field(default=-math.inf, converter=float)
    upper: float = attrs.field(default=math.inf, converter=float)
    scale: float = attrs.field(default=1.0, converter=float, validator=v.gt(0.0))
    description: str = ""

    def __attrs_post_init__(self):
        if not self.lower <= self.upper:
            raise ValueError(f"bounds of {self.name} are inverted: lower {self.lower} > upper {self.upper}")

    def prefixed(self, prefix: str) -> "ParamSpec":
        return attrs.evolve(self, name=f"{prefix}.{self.name}")


@attrs.frozen(kw_only=True)
class Constraint:
    """A path constraint lower <= expr <= upper, enforced at every collocation point.

    ``expr`` is a CasADi expression; ``scale`` divides it (and its bounds) in the NLP.
    ``points = "interval"`` declares a guard: a bound that keeps the solver inside the region
    where a model is valid (e.g. slips below the tyre's force peaks) and is not expected to be
    active at the optimum; it is enforced once per interval, at its middle collocation point,
    which saves two thirds of its NLP rows (but can cost iterations: docs/plugins.md).
    ``points = "first"``: once per interval, at its first collocation point, for a constraint that
    samples the lap as a controller does (a control law): one row per control value, and with
    linear controls, unlike the middle point, no alternating pattern of the mesh values
    satisfies it as well (the midpoint average of U_k and U_k+1 allows one on an even mesh).
    ``points = "mesh"``: a constraint on controls and parameters alone, enforced on the mesh values
    U_k of the controls (between them the controls are interpolated): e.g. Te * Tb = 0, which on
    the interpolated controls would force an interval of coasting at every drive/brake switch.
    ``homotopy``: relaxed ``(lower, upper)`` bounds, each at least as wide as the real ones, that a
    cold start solves with first, in order, each stage warm-starting the next (the real bounds
    last); for a constraint that makes the problem hard to enter but easy to finish (e.g. the
    relaxed complementarity of Eq. 39 with regeneration, docs/solve-speed.md). At most
    ``MAX_HOMOTOPY`` stages.
    """

    name: str
    expr: Any
    lower: float = -math.inf
    upper: float = 0.0
    scale: float = 1.0
    points: str = attrs.field(default="all", validator=v.in_(("all", "interval", "first", "mesh")))
    homotopy: tuple = ()


#: most relaxed stages a constraint may ask a cold start to solve first
MAX_HOMOTOPY = 4


@attrs.frozen(kw_only=True)
class Output:
    """A named quantity a component reports at every collocation point (written to results).

    ``integrate``: the result also records its integral over the lap's time (the collocation
    quadrature of ``expr * S_f`` over distance), and of its positive and negative parts, in
    ``unit`` times seconds (e.g. a power in W gives energies in J).
    """

    name: str
    expr: Any
    unit: str
    description: str = ""
    integrate: bool = False


#: how a component state closes over the lap
CLOSURES = ("periodic", "free")


@attrs.frozen(kw_only=True)
class StateSpec:
    """A state a component adds to the vehicle's (e.g. a battery's energy, a temperature).

    ``name`` is local (no dot; a device's is shown as ``<device>.<name>``), ``unit`` required,
    ``scale`` required: its typical magnitude (the NLP works with value/scale, as for a control).

    Its dynamics are given in time, d(state)/dt, by the component (``Powertrain.state_rates``,
    ``Device.state_rates``); the core multiplies them by S_f = dt/ds, as for the chassis states.
    ``lower``/``upper`` bound it at every point of the lap (e.g. the energy a battery holds at
    the start: a mid-lap floor). ``closure = "periodic"``: the lap ends where it starts, like the
    vehicle states. ``closure = "free"``: it starts at ``start`` and ends anywhere in
    [``end_lower``, ``end_upper``] (e.g. an energy budget per lap). ``least_rise_per_metre``: a
    bound that any lap satisfies, end - start >= it times the lap length (0: none known); a free
    state whose end bound no lap can meet is refused before the solve, naming ``bound_key``
    (the configuration key that sets the end bound). ``display_scale``/``display_unit``: how
    reports show it (e.g. J as kWh: 1/3.6e6, "kWh").
    """

    name: str = attrs.field(validator=v.matches_re(r"^[A-Za-z_][A-Za-z0-9_.]*$"))
    unit: str
    lower: float = attrs.field(default=-math.inf, converter=float, validator=_finite_or_inf)
    upper: float = attrs.field(default=math.inf, converter=float, validator=_finite_or_inf)
    scale: float = attrs.field(converter=float, validator=_positive)  # required: the state's typical size
    closure: str = attrs.field(default="periodic", validator=_one_of(CLOSURES))
    start: float = attrs.field(default=0.0, converter=float)
    end_lower: float = attrs.field(default=-math.inf, converter=float, validator=_finite_or_inf)
    end_upper: float = attrs.field(default=math.inf, converter=float, validator=_finite_or_inf)
    least_rise_per_metre: float = attrs.field(default=0.0, converter=float)
    bound_key: str = ""
    display_scale: float = attrs.field(default=1.0, converter=float)
    display_unit: str = ""
    description: str = ""

    def __attrs_post_init__(self):
        if not self.lower <= self.upper:
            raise ValueError(f"bounds of {self.name} are inverted: lower {self.lower} > upper {self.upper}")
        if not self.end_lower <= self.end_upper:
            raise ValueError(f"end bounds of {self.name} are inverted: {self.end_lower} > {self.end_upper}")
        if self.closure == "free" and not self.lower <= self.start <= self.upper:
            raise ValueError(f"start value {self.start} of {self.name} lies outside its bounds "
                             f"[{self.lower}, {self.upper}]")

    @property
    def periodic(self) -> bool:
        return self.closure == "periodic"

    def var_spec(self) -> VarSpec:
        """The state as a variable of the problem (its guess: the start value)."""
        return VarSpec(name=self.name, unit=self.unit, lower=self.lower, upper=self.upper, scale=self.scale,
                       initial=self.start, description=self.description)

    def prefixed(self, prefix: str) -> "StateSpec":
        return attrs.evolve(self, name=f"{prefix}.{self.name}")


#: what a lap summary takes of its channel: the time integral over the lap of an output declared
#: ``integrate`` (``net``, or its ``positive`` or ``negative`` part), or a value along the lap of an
#: output or a state (at its ``start`` or ``end``, its ``min``, ``max`` or time ``mean``)
SUMMARY_TAKES = ("net", "positive", "negative", "start", "end", "min", "max", "mean")


@attrs.frozen(kw_only=True)
class Summary:
    """A figure of the lap a component declares for its users (``Component.summaries``): the run's
    summary, ``aerokit show`` (and ``--json``), the result file and the report show it.

    ``channel`` is one of the component's own outputs or states (its local name); ``take`` what
    of it (:data:`SUMMARY_TAKES`). The figure is shown as value * ``scale`` in ``unit`` (default:
    the channel's unit, or its integral's, scale 1; e.g. an energy in J as kWh: 1/3.6e6, "kWh").
    ``label``: the words shown (default: the name).
    """

    name: str = attrs.field(validator=v.matches_re(r"^[A-Za-z_][A-Za-z0-9_]*$"))
    channel: str
    take: str = attrs.field(validator=v.in_(SUMMARY_TAKES))
    unit: str = ""
    scale: float = attrs.field(default=1.0, converter=float)
    label: str = ""
    description: str = ""

