"""The plugin contract, checked on built components: one implementation with two callers, the
host (before a run is transcribed, so before IPOPT; ``aerokit check`` too) and
:mod:`aerokit.testing` (for plugin authors, who add their own claims on top).

Each interface method is called as the model calls it: symbolic methods with CasADi SX symbols
(one per control and parameter, by local name), numeric ones with numpy arrays. What comes back
must have the documented type and shape (e.g. ``aero()`` an ``AeroCoefficients`` of scalar
expressions of its inputs, ``wheel_torques()`` four of them), be finite with finite first
derivatives at the bounds and the middle of every control and parameter, and carry what the
result file needs: a unit on every control, parameter and output, finite bounds on every
control and optimised parameter, unique names. A component's ``Config`` must declare every
field with ``aerokit.config.field`` (a unit and a one-line description).

Functions here return lists of problems, each starting with the method it is about
("aero(values): returned a dict; expected ..."); :func:`check_components` turns them into one
PluginError naming the plugin, its distribution and version and the component.
"""

from __future__ import annotations

import importlib.util
import math
import numbers
import re
import sys
import traceback
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import attrs
import casadi as ca
import numpy as np

from ..contract.aero import COMPONENTS, AeroCoefficients
from ..contract.errors import PluginError
from ..contract.fields import Param
from ..contract.interfaces import WHEELS, Device, PointState, Powertrain, Track, TrackInfo, TrackSource, Tyre
from ..contract.variables import Constraint, Output, ParamSpec, StateSpec, VarSpec

#: values of the point state at which device constraints and outputs are evaluated
POINT_SAMPLE = {"s": 100.0, "kappa": 0.0, "vx": 40.0, "vy": 0.0, "yaw_rate": 0.0, "ax": 0.0, "ay": 5.0}
#: wheel speeds (rad/s) at which powertrain limits and outputs are evaluated
WHEEL_SPEED_SAMPLE = 150.0
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_AEROKIT = Path(__file__).resolve().parents[2]  # the aerokit package folder
_FAILED = object()  # what a call that raised returns


# --- where an exception was raised --------------------------------------------------------------

def raised_at(exc: BaseException, near: object | None = None) -> str:
    """``file:line`` of the frame that raised ``exc`` in the code of ``near`` (a class, a module or
    a module's file: its package folder), else the deepest frame outside aerokit and the
    libraries, else the deepest."""
    if isinstance(exc, SyntaxError) and exc.filename:
        return f"{exc.filename}:{exc.lineno}"
    frames = traceback.extract_tb(exc.__traceback__)
    if not frames:
        return "?"
    folder = _package_folder(near)
    pick = None
    if folder is not None:
        pick = next((f for f in reversed(frames) if _under(f.filename, folder)), None)
    if pick is None:
        pick = next((f for f in reversed(frames) if not _under(f.filename, _AEROKIT)
                     and not f.filename.startswith("<") and "site-packages" not in f.filename
                     and "/lib/python" not in f.filename), None)
    pick = pick or frames[-1]
    return f"{pick.filename}:{pick.lineno}"


def module_file(name: str) -> Path | None:
    """Where module ``name`` would be imported from, without importing it (None if unknown)."""
    try:
        spec = importlib.util.find_spec(name)
    except (ImportError, ValueError):
        return None
    return Path(spec.origin) if spec is not None and spec.origin and spec.has_location else None


def _package_folder(obj: object | None) -> Path | None:
    if obj is None:
        return None
    if isinstance(obj, (str, Path)):
        path = obj
    else:
        module = obj if hasattr(obj, "__file__") else sys.modules.get(getattr(obj, "__module__", ""), None)
        path = getattr(module, "__file__", None)
    if not path:
        return None
    path = Path(path).resolve()
    # a package's own folder; a single-module plugin's file
    return path.parent if path.name == "__init__.py" or path.parent.joinpath("__init__.py").is_file() else path


def _under(filename: str, folder: Path) -> bool:
    try:
        return Path(filename).resolve().is_relative_to(folder)
    except (OSError, ValueError):
        return False


def formatted_traceback(exc: BaseException) -> str:
    return "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))


# --- values ---------------------------------------------------------------------------------------

def _what(x: Any) -> str:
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
        return None if x.shape == (1, 1) else _what(x)
    if isinstance(x, ca.MX):
        return f"{_what(x)} (the model is built of SX expressions: use casadi functions of the inputs)"
    return _what(x)


def _call(problems: list[str], what: str, fn, *args, near: object | None = None):
    """``fn(*args)``, or _FAILED with a problem naming ``what``, the exception and where it was raised."""
    try:
        return fn(*args)
    except Exception as exc:
        problems.append(f"{what}: raised {type(exc).__name__}: {exc} (at {raised_at(exc, near)})")
        return _FAILED


def _sequence(problems: list[str], what: str, value: Any, item: type, expected: str) -> list | None:
    """``value`` as a list of ``item``s, or None with a problem."""
    if value is _FAILED:
        return None
    if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, Iterable):
        problems.append(f"{what}: returned {_what(value)}; expected {expected}")
        return None
    out = list(value)
    bad = [x for x in out if not isinstance(x, item)]
    if bad:
        problems.append(f"{what}: returned {_what(bad[0])} among its items; expected {expected}")
        return None
    return out


def _is_number(x: Any) -> bool:
    return isinstance(x, numbers.Real) and not isinstance(x, bool)


def _pair(value: Any) -> tuple[float, float] | None:
    """Two numbers (a tuple, list or array of them), or None."""
    try:
        items = tuple(value)
    except TypeError:
        return None
    if len(items) != 2 or not all(_is_number(x) for x in items):
        return None
    return float(items[0]), float(items[1])


def _number(problems: list[str], what: str, value: Any, expected: str, ok) -> float | None:
    if value is _FAILED:
        return None
    if not _is_number(value) or not ok(float(value)):
        problems.append(f"{what}: returned {value!r} ({_what(value)}); expected {expected}")
        return None
    return float(value)


# --- specs and records ------------------------------------------------------------------------------

def _specs(problems: list[str], obj, method: str, kind: type) -> list | None:
    label = "VarSpec" if kind is VarSpec else "ParamSpec"
    what = f"{method}()"
    specs = _sequence(problems, what, _call(problems, what, getattr(obj, method), near=type(obj)), kind,
                      f"a sequence of aerokit.{label} (one per {'control' if kind is VarSpec else 'design parameter'})")
    if specs is None:
        return None
    good = True
    for s in specs:
        if not isinstance(s.unit, str) or not s.unit.strip():
            problems.append(f"{what}: {s.name!r} has no unit; expected its unit, e.g. \"deg\", \"N m\", or \"-\" "
                            "for a dimensionless value (the result file records it)")
            good = False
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


def _unique(problems: list[str], what: str, names: list[str]) -> bool:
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


def _records(problems: list[str], what: str, value: Any, kind: type) -> list | None:
    expected = f"a sequence of aerokit.{kind.__name__}"
    items = _sequence(problems, what, value, kind, expected)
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
            if not (_is_number(r.lower) and _is_number(r.upper)):
                problems.append(f"{what}: {r.name!r} has bounds {r.lower!r} and {r.upper!r}; expected numbers "
                                "(math.inf for none)")
                good = False
            elif not r.lower <= r.upper:
                problems.append(f"{what}: {r.name!r} has lower bound {r.lower:g} above upper bound {r.upper:g}")
                good = False
            if not (_is_number(r.scale) and math.isfinite(r.scale) and r.scale > 0):
                problems.append(f"{what}: {r.name!r} has scale {r.scale!r}; expected a finite number > 0")
                good = False
    good &= _unique(problems, what, [r.name for r in items])
    return items if good else None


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


def _finite(problems: list[str], what: str, outputs: list, names: list[str], inputs: list,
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


def _inputs(obj) -> tuple[list[str], list[str], list | None, dict[str, Any] | None]:
    """The problems with a component's controls and parameters; the specs and a symbol for each."""
    problems: list[str] = []
    controls = _specs(problems, obj, "controls", VarSpec)
    params = _specs(problems, obj, "parameters", ParamSpec)
    if controls is None or params is None:
        return problems, [], None, None
    specs = controls + params
    if not _unique(problems, "controls() and parameters()", [s.name for s in specs]):
        return problems, [], None, None
    return problems, [s.name for s in specs], specs, {s.name: ca.SX.sym(s.name) for s in specs}


def _state_problems(obj, values: dict, *extra) -> list[str]:
    """What ``states()`` and ``state_rates(values, ...)`` return, checked: StateSpec records, and a
    scalar rate for each state (``values`` gets a symbol per state)."""
    problems: list[str] = []
    states = _sequence(problems, "states()", _call(problems, "states()", obj.states, near=type(obj)), StateSpec,
                       "a sequence of aerokit.StateSpec")
    if not states:
        return problems
    names = [s.name for s in states]
    if not _unique(problems, "states()", names) or set(names) & set(values):
        if set(names) & set(values):
            problems.append(f"states(): {', '.join(sorted(set(names) & set(values)))} also named by a control or "
                            "parameter")
        return problems
    syms = {**values, **{n: ca.SX.sym(n) for n in names}}
    rates = _call(problems, "state_rates(values, ...)", obj.state_rates, syms, *extra, near=type(obj))
    if rates is _FAILED:
        return problems
    if not isinstance(rates, Mapping):
        problems.append(f"state_rates(values, ...): returned {_what(rates)}; expected a dict of a rate "
                        f"(d/dt, per second) for each state ({', '.join(names)})")
        return problems
    for n in names:
        if n not in rates:
            problems.append(f"state_rates(values, ...): has no rate for state {n!r}")
        elif not_scalar(rates[n]):
            problems.append(f"state_rates(values, ...): the rate of {n!r} is {not_scalar(rates[n])}; expected a "
                            "scalar expression")
    return problems


# --- the components ----------------------------------------------------------------------------------

def device_problems(dev: Device, *, n_random: int = 0, seed: int = 0) -> list[str]:
    """What ``dev`` returns from each Device method, checked."""
    near = type(dev)
    problems, names, specs, syms = _inputs(dev)
    if syms is not None:
        pts = samples(specs, n_random, seed)
        coeff = _call(problems, "aero(values)", dev.aero, dict(syms), near=near)
        if coeff is not _FAILED and not isinstance(coeff, AeroCoefficients):
            problems.append(f"aero(values): returned {_what(coeff)}; expected an aerokit.AeroCoefficients with a "
                            f"scalar expression (or a number) for each of {', '.join(COMPONENTS)}")
        elif coeff is not _FAILED:
            bad = {c: not_scalar(getattr(coeff, c)) for c in COMPONENTS}
            bad = {c: w for c, w in bad.items() if w}
            if bad:
                problems.append("aero(values): returned AeroCoefficients with "
                                + "; ".join(f"{c} {w}" for c, w in bad.items())
                                + "; expected each a scalar: a number or a 1x1 CasADi SX expression of the values")
            else:
                _finite(problems, "aero(values)", [getattr(coeff, c) for c in COMPONENTS], names,
                        [syms[n] for n in names], pts)
        point_syms = {k: ca.SX.sym(k) for k in POINT_SAMPLE}
        point = PointState(**point_syms)
        all_names = names + list(point_syms)
        all_inputs = [syms[n] for n in names] + list(point_syms.values())
        all_pts = [{**p, **POINT_SAMPLE} for p in pts]
        for method, kind in (("constraints", Constraint), ("outputs", Output)):
            what = f"{method}(values, point)"
            recs = _records(problems, what, _call(problems, what, getattr(dev, method), dict(syms), point, near=near),
                            kind)
            if recs:
                _finite(problems, what, [r.expr for r in recs], all_names, all_inputs, all_pts)
    elements = _call(problems, "elements()", dev.elements, near=near)
    names_e = _sequence(problems, "elements()", elements, str, "a sequence of aero-map element names (strings)")
    if names_e is not None:
        _unique(problems, "elements()", names_e)
    _number(problems, "force_height()", _call(problems, "force_height()", dev.force_height, near=near),
            "a height in m, a finite number >= 0", lambda h: math.isfinite(h) and h >= 0)
    return problems


def tyre_problems(tyre: Tyre, *, loads: Sequence[float] | None = None) -> list[str]:
    """What ``tyre`` returns from each Tyre method, checked at ``loads`` (default: 0.5, 1 and 1.5
    times its nominal load, within its load range) and slips of up to 0.3."""
    near = type(tyre)
    problems, names, specs, _ = _inputs(tyre)
    if specs:
        problems.append("controls() and parameters(): a tyre has none (the model reads them from devices and "
                        f"the powertrain only); got {', '.join(names)}")
    fz0 = _number(problems, "nominal_load()", _call(problems, "nominal_load()", tyre.nominal_load, near=near),
                  "a typical vertical load in N, a finite number > 0", lambda x: math.isfinite(x) and x > 0)
    rng = _call(problems, "load_range()", tyre.load_range, near=near)
    lo, hi = 0.0, math.inf
    if rng is not _FAILED:
        pair = _pair(rng)
        if pair is None or not (0 <= pair[0] < pair[1]):
            problems.append(f"load_range(): returned {rng!r}; expected two numbers (lowest, highest) in N with "
                            "0 <= lowest < highest (highest may be math.inf)")
        else:
            lo, hi = pair
    peak = _call(problems, "peak_slip()", tyre.peak_slip, near=near)
    pair = _pair(peak) if peak is not _FAILED else (0.5, 0.5)
    if pair is None or not all(0 < x < 1 for x in pair):
        problems.append(f"peak_slip(): returned {peak!r}; expected two numbers in (0, 1): the slip ratio and the "
                        "slip angle (rad) at which the pure-slip forces peak")
    if loads is None:
        base = fz0 or 4000.0
        loads = [min(max(f * base, lo if lo > 0 else 0.0), hi) for f in (0.5, 1.0, 1.5)]
        loads = [f for f in dict.fromkeys(loads) if f > 0] or [base]
    sr, sa, fz = ca.SX.sym("slip_ratio"), ca.SX.sym("slip_angle"), ca.SX.sym("fz")
    inputs, in_names = [sr, sa, fz], ["slip_ratio", "slip_angle", "fz"]
    pts = [{"slip_ratio": s, "slip_angle": a, "fz": f} for f in loads for s in (-0.3, -0.05, 0.0, 0.05, 0.3)
           for a in (-0.3, -0.05, 0.0, 0.05, 0.3)]
    forces = _call(problems, "forces(slip_ratio, slip_angle, fz)", tyre.forces, sr, sa, fz, near=near)
    fx_fy = None
    if forces is not _FAILED:
        if not isinstance(forces, Sequence) or isinstance(forces, str) or len(forces) != 2:
            problems.append(f"forces(slip_ratio, slip_angle, fz): returned {_what(forces)}; expected a tuple "
                            "(Fx, Fy) of two scalar expressions, in N")
        else:
            bad = [(n, not_scalar(v)) for n, v in zip(("Fx", "Fy"), forces) if not_scalar(v)]
            if bad:
                problems.append("forces(slip_ratio, slip_angle, fz): " + "; ".join(f"{n} is {w}" for n, w in bad)
                                + "; expected scalar expressions of the slips and the load")
            else:
                fx_fy = list(forces)
    mu = _call(problems, "friction(fz)", tyre.friction, fz, near=near)
    if mu is not _FAILED and not_scalar(mu):
        problems.append(f"friction(fz): returned {not_scalar(mu)}; expected a scalar expression of the load")
        mu = _FAILED
    if fx_fy is not None and mu is not _FAILED:
        _finite(problems, "forces(slip_ratio, slip_angle, fz) and friction(fz)", fx_fy + [mu], in_names, inputs, pts)
    numeric = _call(problems, "friction(fz) on numbers", tyre.friction, ca.DM(loads[0]), near=near)
    if numeric is not _FAILED:
        try:
            float(ca.DM(numeric))
        except Exception:
            problems.append(f"friction(fz) on numbers: returned {_what(numeric)} for a casadi.DM load; expected a "
                            "number (aerokit checks the friction coefficient at the static and the solution's loads)")
    fx_s, fy_s = ca.SX.sym("fx"), ca.SX.sym("fy")
    for method, args, arg_names, vals in (
            ("grip_constraints(fx, fy, fz)", (fx_s, fy_s, fz), ["fx", "fy", "fz"],
             [{"fx": 100.0, "fy": 200.0, "fz": f} for f in loads]),
            ("slip_constraints(slip_ratio, slip_angle, fz)", (sr, sa, fz), in_names, pts)):
        recs = _records(problems, method, _call(problems, method, getattr(tyre, method.split("(")[0]), *args,
                                                near=near), Constraint)
        if recs:
            _finite(problems, method, [r.expr for r in recs], arg_names, list(args), vals)
    return problems


def powertrain_problems(pt: Powertrain, *, n_random: int = 0, seed: int = 0) -> list[str]:
    """What ``pt`` returns from each Powertrain method, checked."""
    near = type(pt)
    problems, names, specs, syms = _inputs(pt)
    if syms is None:
        return problems
    pts = samples(specs, n_random, seed)
    w = [ca.SX.sym(f"omega_{x}") for x in WHEELS]
    w_names = [f"omega_{x}" for x in WHEELS]
    inputs = [syms[n] for n in names] + w
    all_pts = [{**p, **{n: WHEEL_SPEED_SAMPLE for n in w_names}} for p in pts]
    exprs: list = []
    torques = _call(problems, "wheel_torques(values)", pt.wheel_torques, dict(syms), near=near)
    if torques is not _FAILED:
        if not isinstance(torques, Sequence) or isinstance(torques, str) or len(torques) != 4:
            problems.append(f"wheel_torques(values): returned {_what(torques)}"
                            + (f" of {len(torques)}" if isinstance(torques, Sequence) else "")
                            + "; expected four scalar expressions, the torques (N m) at fl, fr, rl, rr")
        else:
            bad = [(x, not_scalar(t)) for x, t in zip(WHEELS, torques) if not_scalar(t)]
            if bad:
                problems.append("wheel_torques(values): " + "; ".join(f"{x} is {b}" for x, b in bad)
                                + "; expected scalar expressions of the values")
            else:
                _finite(problems, "wheel_torques(values)", list(torques), names, [syms[n] for n in names], pts)
    for method, kind in (("constraints", Constraint), ("outputs", Output)):
        what = f"{method}(values, wheel_speeds)"
        recs = _records(problems, what, _call(problems, what, getattr(pt, method), dict(syms), list(w), near=near),
                        kind)
        if recs:
            exprs = [r.expr for r in recs]
            _finite(problems, what, exprs, names + w_names, inputs, all_pts)
    problems += _state_problems(pt, dict(syms), list(w))
    pvals = {s.name: s.value for s in specs if isinstance(s, ParamSpec)}
    speeds = np.array([10.0, 100.0, 200.0])
    tmax = _call(problems, "max_drive_torque(wheel_speed, params)", pt.max_drive_torque, speeds, dict(pvals),
                 near=near)
    if tmax is not _FAILED:
        arr = np.asarray(tmax, dtype=float) if _numeric(tmax) else None
        if arr is None or arr.shape != speeds.shape or not np.all(np.isfinite(arr)) or np.any(arr < 0):
            problems.append(f"max_drive_torque(wheel_speed, params): returned {_shown_array(tmax)} for wheel speeds "
                            f"{speeds.tolist()} rad/s; expected a numpy array of the same shape, finite and >= 0 (N m)")
    total = np.array([-1000.0, 0.0, 1000.0])
    guess = _call(problems, "guess_controls(total_torque, params)", pt.guess_controls, total, dict(pvals), near=near)
    if guess is not _FAILED:
        controls = [s.name for s in specs if isinstance(s, VarSpec)]
        if not isinstance(guess, Mapping):
            problems.append(f"guess_controls(total_torque, params): returned {_what(guess)}; expected a dict of an "
                            f"array for each control ({', '.join(controls) or 'none'})")
        else:
            missing = [c for c in controls if c not in guess]
            if missing:
                problems.append(f"guess_controls(total_torque, params): has no {', '.join(map(repr, missing))}; "
                                "expected an array for every control")
            for c in controls:
                if c in guess and not _broadcasts(guess[c], total.shape):
                    problems.append(f"guess_controls(total_torque, params): {c!r} is {_shown_array(guess[c])}; "
                                    f"expected finite numbers of the shape of total_torque {total.shape}")
    return problems


def _numeric(x) -> bool:
    try:
        np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        return False
    return True


def _broadcasts(x, shape) -> bool:
    if not _numeric(x):
        return False
    arr = np.asarray(x, dtype=float)
    try:
        np.broadcast_to(arr, shape)
    except ValueError:
        return False
    return bool(np.all(np.isfinite(arr)))


def _shown_array(x) -> str:
    return f"{np.asarray(x).tolist()!r}" if _numeric(x) else _what(x)


def track_problems(track: Any) -> list[str]:
    """What a Track returns, checked at points along its length."""
    if not isinstance(track, Track):
        return [f"open(ref, search_path, smoothing): returned {_what(track)}; expected an aerokit.Track "
                "(e.g. aerokit.CentrelineTrack) or None when ref is not this source's"]
    problems: list[str] = []
    near = type(track)
    name = getattr(track, "name", None)
    if not isinstance(name, str) or not name:
        problems.append(f"name: {name!r}; expected the track's name, a non-empty string")
    length = getattr(track, "length", None)
    if not _is_number(length) or not (math.isfinite(length) and length > 0):
        problems.append(f"length: {length!r}; expected the lap length in m, a finite number > 0")
        return problems
    sectors = getattr(track, "sectors", ())
    try:
        ok = list(sectors) == sorted(sectors) and all(0 < float(x) < length for x in sectors)
    except (TypeError, ValueError):
        ok = False
    if not ok:
        problems.append(f"sectors: {sectors!r}; expected increasing distances in m inside (0, {length:g})")
    s = np.linspace(0.0, float(length), 64, endpoint=False)
    methods = [("curvature", False), ("width_left", True), ("width_right", True), ("heading", False)]
    flat = _call(problems, "is_flat()", track.is_flat, near=near)
    if flat is not _FAILED and not isinstance(flat, (bool, np.bool_)):
        problems.append(f"is_flat(): returned {_what(flat)}; expected True or False")
    three_d = flat is not _FAILED and isinstance(flat, (bool, np.bool_)) and not flat
    if three_d:  # a 3-D road: its geometry is checked too
        methods += [(m, False) for m in ("elevation", "slope", "banking", "slope_rate", "banking_rate")]
    for method, positive in methods:
        got = _call(problems, f"{method}(s)", getattr(track, method), s, near=near)
        if got is _FAILED:
            continue
        arr = np.asarray(got, dtype=float) if _numeric(got) else None
        if arr is None or arr.shape != s.shape or not np.all(np.isfinite(arr)) or (positive and np.any(arr <= 0)):
            shown = _what(got) if arr is None or arr.shape != s.shape else \
                f"values from {np.nanmin(arr):g} to {np.nanmax(arr):g}" + ("" if np.all(np.isfinite(arr)) else " and NaN")
            problems.append(f"{method}(s): returned {shown} for s of shape {s.shape}; expected finite numbers of "
                            "the same shape" + (", all > 0 (m)" if positive else ""))
    if three_d:
        for method in ("slope", "banking"):
            got = np.asarray(getattr(track, method)(s), dtype=float) if not any(
                p.startswith(f"{method}(s)") for p in problems) else None
            if got is not None and got.shape == s.shape and np.abs(got).max() >= math.pi / 2:
                problems.append(f"{method}(s): returned values up to {np.abs(got).max():g} rad; expected angles in "
                                "radians within (-pi/2, pi/2)")
    xy = _call(problems, "position(s)", track.position, s, near=near)
    if xy is not _FAILED:
        if (not isinstance(xy, Sequence) or len(xy) != 2 or not all(_numeric(c) for c in xy)
                or any(np.asarray(c, dtype=float).shape != s.shape or not np.all(np.isfinite(c)) for c in xy)):
            problems.append(f"position(s): returned {_what(xy)}; expected a tuple (x, y) of two finite arrays of the "
                            f"shape of s {s.shape}")
    return problems


# --- configuration classes ----------------------------------------------------------------------------

def config_problems(config_cls: Any, prefix: str = "") -> list[str]:
    """Every field of a component's Config declared with ``aerokit.config.field``: a unit and a doc."""
    if not attrs.has(config_cls):
        return [f"Config: {config_cls!r} is not an attrs class; expected @attrs.frozen(kw_only=True) fields "
                "declared with aerokit.config.field"]
    problems = []
    try:
        attrs.resolve_types(config_cls)
    except Exception:
        pass  # annotations that do not resolve are reported where the table is structured
    for f in attrs.fields(config_cls):
        if not f.init:
            continue
        key = prefix + f.name
        meta = f.metadata
        if "unit" not in meta or "doc" not in meta:
            problems.append(f"Config field {key!r}: declared without aerokit.config.field (no unit, no doc); expected "
                            f"{f.name} = field(unit=..., doc=..., ...): `aerokit plugins NAME`, messages and result "
                            "files show both")
        else:
            if not isinstance(meta["doc"], str) or not meta["doc"].strip():
                problems.append(f"Config field {key!r}: no doc; expected field(doc=...) with a one-line description")
            if not isinstance(meta["unit"], str) or not meta["unit"].strip():
                problems.append(f"Config field {key!r}: no unit; expected field(unit=...), \"-\" for a dimensionless "
                                "value or text")
        if isinstance(f.type, type) and attrs.has(f.type) and f.type is not Param:  # a nested table
            problems += config_problems(f.type, prefix=f"{key}.")
    return problems


def component_problems(kind: str, obj: Any, *, n_random: int = 0, seed: int = 0,
                       loads: Sequence[float] | None = None) -> list[str]:
    """The contract checks of one built component of ``kind`` (device, tyre, powertrain):
    its Config's fields, then what its methods return (at ``n_random`` random points of its
    inputs too; a tyre at ``loads``)."""
    problems = config_problems(type(obj).Config)
    if kind == "device":
        problems += device_problems(obj, n_random=n_random, seed=seed)
    elif kind == "tyre":
        problems += tyre_problems(obj, loads=loads)
    elif kind == "powertrain":
        problems += powertrain_problems(obj, n_random=n_random, seed=seed)
    return problems


def track_source_problems(source: Any, ref: str, search_path: Sequence[Path] = (), smoothing: float = 5.0):
    """A TrackSource checked: what ``available``, ``searched`` and ``open`` return, the track it
    opens for ``ref`` (:func:`track_problems`), and None for a name that is not its own.
    Returns (problems, the track or None)."""
    if not isinstance(source, TrackSource):
        return [f"registered as {_what(source)}; expected an aerokit.TrackSource instance"], None
    problems: list[str] = []
    near = type(source)
    paths = [Path(p) for p in search_path]
    _sequence(problems, "available(search_path)", _call(problems, "available(search_path)", source.available, paths,
                                                         near=near), TrackInfo, "a list of aerokit.TrackInfo")
    _sequence(problems, "searched(ref, search_path)", _call(problems, "searched(ref, search_path)", source.searched,
                                                             ref, paths, near=near), str, "a list of strings")
    track = _call(problems, f"open({ref!r}, search_path, smoothing)",
                  lambda: source.open(ref, paths, smoothing=smoothing), near=near)
    if track is None:
        problems.append(f"open({ref!r}, search_path, smoothing): returned None; expected the track {ref!r}")
    elif track is not _FAILED:
        problems += track_problems(track)
    foreign = "no-such-track-" + "x" * 12
    other = _call(problems, f"open({foreign!r}, search_path, smoothing)",
                  lambda: source.open(foreign, paths, smoothing=smoothing), near=near)
    if other is not None and other is not _FAILED:
        problems.append(f"open({foreign!r}, search_path, smoothing): returned {_what(other)}; expected None for a "
                        "name that is not this source's (aerokit then asks the next source)")
    return problems, (track if isinstance(track, Track) else None)


# --- the host's side: one PluginError naming who ------------------------------------------------------

def identify(entry: Any) -> str:
    """``plugin 'x' (distribution d 1.0)`` for a registry entry (or anything with those attributes)."""
    return (f"plugin {getattr(entry, 'plugin', '?')!r} (distribution {getattr(entry, 'distribution', '?')} "
            f"{getattr(entry, 'version', '?')})")


def plugin_error(entry: Any, component: str, problems: list[str]) -> PluginError:
    """One error for a component that broke the contract: who, then every problem."""
    head = f"{identify(entry)}: {component} does not keep the aerokit plugin contract (docs/plugins.md):"
    return PluginError(head + "\n" + "\n".join(f"  - {p}" for p in problems))


def check_components(registry: Any, built: Iterable[tuple[Any, Any]], source: str = "") -> None:
    """Check each built component of a run; ``built`` holds (its ComponentConfig, the object).

    Raises one PluginError for the first component that breaks the contract, naming its plugin,
    distribution and version, the component and where the run asked for it, and every problem."""
    for comp, obj in built:
        if obj is None:
            continue
        problems = component_problems(comp.kind, obj)
        if problems:
            entry = registry.entry(comp.kind, comp.plugin)
            where = comp.source or source
            raise plugin_error(entry, _component_label(comp, where), problems)


def _component_label(comp: Any, where: str) -> str:
    if comp.kind == "device":
        return f"device {comp.plugin!r} (the device {comp.name!r} of {where})"
    return f"{comp.kind} {comp.plugin!r} (the [{comp.kind}] of {where})"


def construction_problem(exc: Exception, cls: type) -> str:
    """The problem of a constructor that raised something other than a configuration problem."""
    return (f"__init__(name, config, context): raised {type(exc).__name__}: {exc} (at {raised_at(exc, cls)}); "
            "expected a component built from its validated Config (raise ValueError for a configuration it cannot "
            "accept)")


def construction_error(registry: Any, comp: Any, exc: Exception, source: str = "") -> PluginError:
    """A component whose constructor raised something other than a configuration problem."""
    entry = registry.entry(comp.kind, comp.plugin)
    return plugin_error(entry, _component_label(comp, comp.source or source), [construction_problem(exc, comp.cls)])
