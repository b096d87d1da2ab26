"""The checks the plugin contract is made of: what a component's method returned, described in a
message and checked against what was expected (a scalar expression, a sequence of records, a
number, a pair), its controls and parameters, its states and their rates, and finite values and
first derivatives at sample points of its inputs.

Each check appends its problems to a list, each starting with the method it is about
("aero(values): returned a dict; expected ..."), and returns what it checked, or None when it
found a problem. :mod:`.component_checks` puts them together for each kind of component.
"""

from __future__ import annotations

import math
import numbers
import re
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import casadi as ca
import numpy as np

from ..contract.variables import MAX_HOMOTOPY, Constraint, Output, ParamSpec, StateSpec, VarSpec
from .plugin_errors import raised_at

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
FAILED = object()  # what a call that raised returns


# --- values ---------------------------------------------------------------------------------------

def described(x: Any) -> str:
    """How a returned value is described in a message."""
    if isinstance(x, (ca.SX, ca.MX, ca.DM)):
        return f"a {x.shape[0]}x{x.shape[1]} CasADi {type(x).__name__}"
    if isinstance(x, np.ndarray):
        return f"a numpy array of shape {x.shape}"
    if x is None:
        return "None"
    return f"a {type(x).__name__}"


def not_scalar(x: Any) -> str | None:
    """None if ``x`` is a scalar the model can use (a finite number or a 1x1 SX/DM expression),
    else what it is instead."""
    if isinstance(x, bool):
        return "a bool"
    if isinstance(x, numbers.Real):  # numpy's scalars included
        return None if math.isfinite(x) else f"the number {x}"
    if isinstance(x, (ca.SX, ca.DM)):
        return None if x.shape == (1, 1) else described(x)
    if isinstance(x, ca.MX):
        return f"{described(x)} (the model is built of SX expressions: use casadi functions of the inputs)"
    return described(x)


def attempt(problems: list[str], what: str, fn, *args, near: object | None = None):
    """``fn(*args)``, or FAILED with a problem naming ``what``, the exception and where it was raised."""
    try:
        return fn(*args)
    except Exception as exc:
        problems.append(f"{what}: raised {type(exc).__name__}: {exc} (at {raised_at(exc, near)})")
        return FAILED


def sequence_of(problems: list[str], what: str, value: Any, item: type, expected: str) -> list | None:
    """``value`` as a list of ``item``s, or None with a problem."""
    if value is FAILED:
        return None
    if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, Iterable):
        problems.append(f"{what}: returned {described(value)}; expected {expected}")
        return None
    out = list(value)
    bad = [x for x in out if not isinstance(x, item)]
    if bad:
        problems.append(f"{what}: returned {described(bad[0])} among its items; expected {expected}")
        return None
    return out


def is_number(x: Any) -> bool:
    """A real number (numpy's scalars included), not a bool."""
    return isinstance(x, numbers.Real) and not isinstance(x, bool)


def number_pair(value: Any) -> tuple[float, float] | None:
    """Two numbers (a tuple, list or array of them), or None."""
    try:
        items = tuple(value)
    except TypeError:
        return None
    if len(items) != 2 or not all(is_number(x) for x in items):
        return None
    return float(items[0]), float(items[1])


def checked_number(problems: list[str], what: str, value: Any, expected: str, ok) -> float | None:
    """``value`` as a float if it is a number for which ``ok`` holds, or None with a problem."""
    if value is FAILED:
        return None
    if not is_number(value) or not ok(float(value)):
        problems.append(f"{what}: returned {value!r} ({described(value)}); expected {expected}")
        return None
    return float(value)


# --- specs and records ------------------------------------------------------------------------------

def _has_unit(problems: list[str], what: str, spec, examples: str) -> bool:
    """Whether ``spec`` (a VarSpec, ParamSpec or StateSpec of ``what``) has a unit; if not, say so."""
    if isinstance(spec.unit, str) and spec.unit.strip():
        return True
    problems.append(f"{what}: {spec.name!r} has no unit; expected its unit, e.g. {examples} (the result file "
                    "records it)")
    return False


def _specs(problems: list[str], obj, method: str, kind: type) -> list | None:
    label = "VarSpec" if kind is VarSpec else "ParamSpec"
    what = f"{method}()"
    one = "control" if kind is VarSpec else "design parameter"
    specs = sequence_of(problems, what, attempt(problems, what, getattr(obj, method), near=type(obj)), kind,
                        f"a sequence of aerokit.{label} (one per {one})")
    if specs is None:
        return None
    good = True
    for s in specs:
        good &= _has_unit(problems, what, s, '"deg", "N m", or "-" for a dimensionless value')
        optimised = kind is VarSpec or s.optimise
        if optimised and not (math.isfinite(s.lower) and math.isfinite(s.upper)):
            role = "a control" if kind is VarSpec else "optimised"
            problems.append(f"{what}: {s.name!r} is {role} within [{s.lower:g}, {s.upper:g}] {s.unit}; expected "
                            "finite bounds (lower, upper)"
                            + ("" if kind is VarSpec else ": give its Config field a range, "
                               "field(range=(low, high)), or its ParamSpec lower and upper; a configuration "
                               "can also set min and max"))
            good = False
        if kind is ParamSpec:
            if not math.isfinite(s.value):
                problems.append(f"{what}: {s.name!r} has the value {s.value}; expected a finite number")
                good = False
            elif optimised and good and not s.lower <= s.value <= s.upper:
                problems.append(f"{what}: {s.name!r} starts at {s.value:g}, outside its bounds "
                                f"[{s.lower:g}, {s.upper:g}] {s.unit}")
                good = False
        elif not math.isfinite(s.initial):
            problems.append(f"{what}: {s.name!r} has the initial value {s.initial}; expected a finite number")
            good = False
        if "." in s.name:
            problems.append(f"{what}: {s.name!r}: a local name may not contain '.' (aerokit prefixes device "
                            "names with the device's)")
            good = False
    return specs if good else None


def unique_names(problems: list[str], what: str, names: list[str]) -> bool:
    """True if no name is used twice, else False with a problem naming those that are."""
    seen, twice = set(), []
    for n in names:
        if n in seen:
            twice.append(n)
        seen.add(n)
    if twice:
        problems.append(f"{what}: the name{'s' if len(set(twice)) > 1 else ''} "
                        f"{', '.join(map(repr, dict.fromkeys(twice)))} {'are' if len(set(twice)) > 1 else 'is'} "
                        "used twice; expected unique names")
    return not twice


def checked_records(problems: list[str], what: str, value: Any, kind: type) -> list | None:
    """``value`` as a list of ``kind`` records (Constraint or Output) with identifier names,
    scalar expressions, units (outputs), ordered bounds and a positive scale (constraints), each
    name once; or None with the problems."""
    expected = f"a sequence of aerokit.{kind.__name__}"
    items = sequence_of(problems, what, value, kind, expected)
    if items is None:
        return None
    good = True
    for r in items:
        if not isinstance(r.name, str) or not _NAME.match(r.name):
            problems.append(f"{what}: {kind.__name__} name {r.name!r}; expected an identifier (letters, digits, "
                            "underscore)")
            good = False
        bad = not_scalar(r.expr)
        if bad:
            problems.append(f"{what}: {r.name!r} has the expression {bad}; expected a scalar: a number or a 1x1 "
                            "CasADi SX expression")
            good = False
        if kind is Output and (not isinstance(r.unit, str) or not r.unit.strip()):
            problems.append(f"{what}: output {r.name!r} has no unit; expected its unit (\"-\" if dimensionless)")
            good = False
        if kind is Constraint:
            if not (is_number(r.lower) and is_number(r.upper)):
                problems.append(f"{what}: {r.name!r} has bounds {r.lower!r} and {r.upper!r}; expected numbers "
                                "(math.inf for none)")
                good = False
            elif not r.lower <= r.upper:
                problems.append(f"{what}: {r.name!r} has lower bound {r.lower:g} above upper bound {r.upper:g}")
                good = False
            if not (is_number(r.scale) and math.isfinite(r.scale) and r.scale > 0):
                problems.append(f"{what}: {r.name!r} has scale {r.scale!r}; expected a finite number > 0")
                good = False
            if not homotopy_ok(problems, what, r):
                good = False
    good &= unique_names(problems, what, [r.name for r in items])
    return items if good else None


def homotopy_ok(problems: list[str], what: str, r) -> bool:
    """Whether Constraint ``r``'s relaxed stages are at most MAX_HOMOTOPY (lower, upper) pairs of
    numbers, each as wide as the real bounds or wider; a problem for each that is not."""
    stages = r.homotopy
    expected = (f"expected a tuple of at most {MAX_HOMOTOPY} (lower, upper) pairs of numbers, each at least as wide "
                f"as the constraint's own bounds [{r.lower:g}, {r.upper:g}]" if is_number(r.lower) and
                is_number(r.upper) else "expected (lower, upper) pairs of numbers")
    if not isinstance(stages, (tuple, list)) or len(stages) > MAX_HOMOTOPY:
        problems.append(f"{what}: {r.name!r} has homotopy {stages!r}; {expected}")
        return False
    for pair in stages:
        if (not isinstance(pair, (tuple, list)) or len(pair) != 2 or not all(is_number(b) for b in pair)
                or not pair[0] <= pair[1]
                or (is_number(r.lower) and is_number(r.upper) and not (pair[0] <= r.lower and pair[1] >= r.upper))):
            problems.append(f"{what}: {r.name!r} has the relaxed stage {pair!r} in its homotopy; {expected}")
            return False
    return True


# --- finite values and derivatives ------------------------------------------------------------------

def _function(problems: list[str], what: str, outputs: list, inputs: list):
    """A CasADi Function of ``outputs`` and their Jacobian, or None with a problem."""
    x = ca.vertcat(*inputs) if inputs else ca.SX(0, 1)
    try:
        y = ca.vertcat(*[ca.SX(o) for o in outputs])
        return ca.Function("contract", [x], [y, ca.jacobian(y, x)])
    except Exception as exc:
        text = str(exc)
        free = re.search(r"variables \[([^\]]*)\] are free", text)
        if free:
            problems.append(f"{what}: uses symbols that are not its inputs ({free.group(1)}); expected expressions "
                            "of the values it is given and numbers only")
        else:
            problems.append(f"{what}: not differentiable CasADi expressions of its inputs: {text.splitlines()[0]}")
        return None


def finite_values(problems: list[str], what: str, outputs: list, names: list[str], inputs: list,
                  samples: list[dict[str, float]]) -> np.ndarray | None:
    """Evaluate ``outputs`` (and their derivatives) at each sample; None with a problem at the first
    sample that gives NaN or an infinity. Returns the values, one row per sample."""
    f = _function(problems, what, outputs, inputs)
    if f is None:
        return None
    rows = []
    for sample in samples:
        point = [sample[n] for n in names]
        try:
            val, jac = (np.array(v, dtype=float) for v in f(point))
        except Exception as exc:
            problems.append(f"{what}: cannot be evaluated at {_shown(sample)}: {str(exc).splitlines()[0]}")
            return None
        if not (np.all(np.isfinite(val)) and np.all(np.isfinite(jac))):
            bad = "value" if not np.all(np.isfinite(val)) else "derivative"
            problems.append(f"{what}: NaN or infinite {bad} at {_shown(sample)}; expected finite values and "
                            "derivatives everywhere within the bounds")
            return None
        rows.append(val.ravel())
    return np.array(rows)


def _shown(sample: Mapping[str, float]) -> str:
    return "{" + ", ".join(f"{k} = {v:.6g}" for k, v in sample.items()) + "}"


def samples(specs: Sequence, n_random: int = 0, seed: int = 0) -> list[dict[str, float]]:
    """Points of the inputs: all at their lower bounds, their upper bounds, the middle, and
    ``n_random`` random points inside; a fixed parameter always at its value."""
    def ends(s):
        if isinstance(s, ParamSpec) and not s.optimise:
            return s.value, s.value
        return s.lower, s.upper
    lo = np.array([ends(s)[0] for s in specs], dtype=float)
    hi = np.array([ends(s)[1] for s in specs], dtype=float)
    rng = np.random.default_rng(seed)
    pts = [lo, hi, 0.5 * (lo + hi)] + [lo + (hi - lo) * rng.random(len(specs)) for _ in range(n_random)]
    return [dict(zip([s.name for s in specs], map(float, p))) for p in pts]


# --- a component's inputs and states ---------------------------------------------------------------

def symbolic_inputs(obj) -> tuple[list[str], list[str], list | None, dict[str, Any] | None]:
    """The problems with a component's controls, parameters and states; their specs (a state's as
    the variable it becomes, :func:`sampled_state`) and a symbol for each. The symbols are what
    the model hands the component's methods: every control, parameter and state by local name."""
    problems: list[str] = []
    controls = _specs(problems, obj, "controls", VarSpec)
    params = _specs(problems, obj, "parameters", ParamSpec)
    states = state_specs(problems, obj)
    if controls is None or params is None or states is None:
        return problems, [], None, None
    specs = controls + params + [sampled_state(x) for x in states]
    owners: dict[str, list[str]] = {}
    for kind, group in (("control", controls), ("parameter", params), ("state", states)):
        for x in group:
            owners.setdefault(x.name, []).append(kind)
    twice = {n: kinds for n, kinds in owners.items() if len(kinds) > 1}
    if twice:
        problems += [f"controls(), parameters() and states(): {n!r} is both a {' and a '.join(k)}; expected one "
                     "name per value (the model hands them to the methods together, by name)" for n, k in twice.items()]
        return problems, [], None, None
    return problems, [s.name for s in specs], specs, {s.name: ca.SX.sym(s.name) for s in specs}


def state_specs(problems: list[str], obj) -> list[StateSpec] | None:
    """What ``states()`` returns, checked: StateSpec records, each with a unit."""
    states = sequence_of(problems, "states()", attempt(problems, "states()", obj.states, near=type(obj)), StateSpec,
                         "a sequence of aerokit.StateSpec")
    if states is None:
        return None
    bad = False
    for x in states:
        bad |= not _has_unit(problems, "states()", x, '"J", "K"')
        if "." in x.name:
            problems.append(f"states(): {x.name!r} has a dot in its name; expected a local name without dots "
                            "(aerokit names a device's states <device>.<state> itself)")
            bad = True
    return None if bad else list(states)


def sampled_state(x: StateSpec) -> VarSpec:
    """A state as the checks sample it: within its bounds, or within one scale of its start where
    it has none."""
    lower = x.lower if math.isfinite(x.lower) else min(x.start, x.upper) - x.scale
    upper = x.upper if math.isfinite(x.upper) else max(x.start, x.lower) + x.scale
    return VarSpec(name=x.name, unit=x.unit, lower=lower, upper=upper, scale=x.scale, initial=x.start)


def state_problems(obj, values: dict, names: Sequence[str], extra: Sequence, inputs: tuple[list, list, list]
                   ) -> list[str]:
    """What ``state_rates(values, *extra)`` returns, checked: a mapping with a rate for exactly
    the states of ``names``, each a scalar expression of the method's inputs only, finite with
    finite derivatives at the sample points. ``inputs``: the names, symbols and sample points of
    every input (the values' and ``extra``'s), as :func:`finite_values` takes them."""
    problems: list[str] = []
    if not names:
        return problems
    what = "state_rates(values, " + ("point" if extra and not isinstance(extra[0], list) else "wheel_speeds") + ")"
    rates = attempt(problems, what, obj.state_rates, dict(values), *extra, near=type(obj))
    if rates is FAILED:
        return problems
    if not isinstance(rates, Mapping):
        problems.append(f"{what}: returned {described(rates)}; expected a dict of a rate (d/dt, per second) for "
                        f"each state ({', '.join(names)})")
        return problems
    unknown = [k for k in rates if k not in names]
    if unknown:
        problems.append(f"{what}: has rates for {', '.join(map(repr, unknown))}, which "
                        f"{'is not one' if len(unknown) == 1 else 'are not'} of its states ({', '.join(names)})")
    good = []
    for n in names:
        if n not in rates:
            problems.append(f"{what}: has no rate for state {n!r}")
        elif not_scalar(rates[n]):
            problems.append(f"{what}: the rate of {n!r} is {not_scalar(rates[n])}; expected a scalar expression "
                            "of the values (d/dt, per second)")
        else:
            good.append(rates[n])
    if good and len(good) == len(names):
        finite_values(problems, what, good, *inputs)
    return problems


# --- numeric arrays ------------------------------------------------------------------------------------

def is_numeric(x) -> bool:
    """``x`` converts to a numpy array of floats."""
    try:
        np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        return False
    return True


def broadcasts(x, shape) -> bool:
    """``x`` is finite numbers that broadcast to ``shape``."""
    if not is_numeric(x):
        return False
    arr = np.asarray(x, dtype=float)
    try:
        np.broadcast_to(arr, shape)
    except ValueError:
        return False
    return bool(np.all(np.isfinite(arr)))


def shown_array(x) -> str:
    """How a returned array is shown in a message: its values, else what it is."""
    return f"{np.asarray(x).tolist()!r}" if is_numeric(x) else described(x)


