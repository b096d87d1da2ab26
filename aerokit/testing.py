"""Contract checks for plugin authors (use them in your own tests).

    from aerokit.testing import check_device, check_law, check_tyre, check_powertrain, check_track_source

    def test_my_flap_keeps_the_contract():
        check_device(MyFlap, {"open_drag": -0.03}, symmetric=True)

    def test_my_law_keeps_the_contract():
        check_law(MyLaw, {"inputs": ["vx", "ay"]}, partition_of_unity=True)

Each check builds the component from a config table exactly as aerokit does (so config errors
surface as they would for a user: ``ConfigError``), then runs the contract checks that aerokit
itself runs on every plugin of a run before it solves (one implementation,
``aerokit.core.host.component_checks``): the Config's fields have units and docs; every control,
parameter and output has a unit; controls and optimised parameters have finite bounds; names
are unique; each method returns what its interface says (``aero()`` an ``AeroCoefficients`` of
scalar expressions, ``wheel_torques()`` four, ...), as CasADi expressions of its inputs only that
are finite with finite derivatives at the bounds, the middle and ``n_random`` random points.
On top, what the author claims: ``symmetric=True`` (equal left and right lift, no side force),
and a tyre's forces odd in the slips. A failure raises ``ContractError`` listing every problem.

:func:`check_law` does the same for a family of control laws (a :class:`~aerokit.ControlLaw`
subclass, docs/control-laws.md), built on a control of its own (an angle in deg, 0 to 30, unless
``control`` is given): the Config's fields; ``inputs()`` names signals a law may read;
``coefficients()`` are uniquely named ``Coefficient`` records with lower <= initial <= upper; and
``basis(signals)`` gives one scalar expression of the (scaled) signals per coefficient, finite
with finite derivatives at the ends, the middle and ``n_random`` random points of each signal's
scaled range (-2 to 2; vx 0.2 to 2). ``partition_of_unity=True`` claims the basis is never
negative and sums to one there: weights within the control's bounds then keep the law within them.

Components are built with :func:`default_context`: the study's car and its Table 4 aero map,
which ship with aerokit (``aerokit.build_context()``), so the checks work from a plain install.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import attrs
import casadi as ca
import numpy as np

from aerokit import (COMPONENTS, SIGNALS, AerokitError, BuildContext, Coefficient, ControlLaw, Device, Powertrain,
                     Track, Tyre, VarSpec, build_context, is_signal, signal_names)
from aerokit.core.config.structure import load_component_config
from aerokit.core.host.component_checks import component_problems, config_problems, track_source_problems
from aerokit.core.host.plugin_errors import construction_problem, raised_at
from aerokit.core.host.value_checks import (FAILED, attempt, described, finite_values, is_number, not_scalar,
                                            samples, sequence_of, symbolic_inputs, unique_names)

__all__ = ["ContractError", "build", "check_device", "check_law", "check_powertrain", "check_track_source",
           "check_tyre", "default_context"]


class ContractError(AssertionError):
    """A plugin broke the aerokit plugin contract."""


def default_context() -> BuildContext:
    """The study's car and Table 4 aero map (shipped with aerokit), for building components in tests."""
    return build_context()


def build(cls: type, table: Mapping[str, Any] | None = None, *, name: str = "under_test",
          context: BuildContext | None = None):
    """Validate ``table`` with ``cls.Config`` and build the component, as a run would: a table the
    Config refuses is a ConfigError, a ValueError of the constructor is the component's refusal of
    the configuration (a run reports both as configuration problems); any other exception of the
    constructor breaks the contract (ContractError)."""
    cfg = load_component_config(cls.Config, dict(table or {}), path=name, source="test")
    try:
        return cls(name=name, config=cfg, context=context or default_context())
    except (ValueError, TypeError, AerokitError):
        raise
    except Exception as exc:
        _fail(cls.__name__, [construction_problem(exc, cls)])


def _fail(who: str, problems: Sequence[str]) -> None:
    if problems:
        raise ContractError(f"{who} does not keep the aerokit plugin contract ({len(problems)} problem"
                            f"{'s' if len(problems) != 1 else ''}):\n" + "\n".join(f"  - {p}" for p in problems))


def _built(cls: type, base: type, kind: str, table, context, **kw):
    if not (isinstance(cls, type) and issubclass(cls, base)):
        raise ContractError(f"{cls!r} is not an aerokit.{base.__name__} subclass")
    obj = build(cls, table, context=context)
    _fail(f"{cls.__name__} ({kind})", component_problems(kind, obj, **kw))
    return obj


def check_device(cls: type, table: Mapping[str, Any] | None = None, *, symmetric: bool = False,
                 context: BuildContext | None = None, n_random: int = 20, seed: int = 0) -> Device:
    """Check a Device subclass built from ``table``. ``symmetric``: claims equal left/right lift, no side force."""
    dev = _built(cls, Device, "device", table, context, n_random=n_random, seed=seed)
    if symmetric:
        _, _, specs, syms = symbolic_inputs(dev)  # its controls, parameters and states, as the model hands them
        coeff = dev.aero(dict(syms))
        f = ca.Function("aero", [ca.vertcat(*syms.values()) if syms else ca.SX(0, 1)],
                        [ca.vertcat(*[ca.SX(getattr(coeff, c)) for c in COMPONENTS])])
        vals = np.array([np.array(f([p[s.name] for s in specs])).ravel() for p in samples(specs, n_random, seed)])
        i_l, i_r = COMPONENTS.index("CL_left"), COMPONENTS.index("CL_right")
        i_s = [COMPONENTS.index("CS_front"), COMPONENTS.index("CS_rear")]
        if not np.allclose(vals[:, i_l], vals[:, i_r]) or not np.allclose(vals[:, i_s], 0.0):
            raise ContractError(f"{cls.__name__} claims symmetry but gives unequal side lift or a side force")
    return dev


def check_tyre(cls: type, table: Mapping[str, Any] | None = None, *, loads=(1000.0, 4000.0, 8000.0),
               context: BuildContext | None = None) -> Tyre:
    """Check a Tyre at ``loads`` (N): the contract, positive friction, forces odd in the slips."""
    tyre = _built(cls, Tyre, "tyre", table, context, loads=loads)
    sr, sa, fz = ca.SX.sym("sr"), ca.SX.sym("sa"), ca.SX.sym("fz")
    fx, fy = tyre.forces(sr, sa, fz)
    f = ca.Function("tyre", [sr, sa, fz], [fx, fy, tyre.friction(fz)])
    for load in loads:
        for s in (-0.3, -0.05, 0.0, 0.05, 0.3):
            for a in (-0.3, -0.05, 0.0, 0.05, 0.3):
                x, y, mu = (float(v) for v in f(s, a, load))
                xm, ym, _ = (float(v) for v in f(-s, -a, load))
                if not mu > 0:
                    raise ContractError(f"{cls.__name__}.friction must be positive over loads {tuple(loads)} "
                                        f"(got {mu:g} at {load:g} N)")
                if not np.allclose([x, y], [-xm, -ym], rtol=1e-9, atol=1e-9):
                    raise ContractError(f"{cls.__name__}.forces must be odd in the slips (at slip ratio {s}, slip "
                                        f"angle {a}, load {load:g} N)")
    return tyre


def check_powertrain(cls: type, table: Mapping[str, Any] | None = None, *, context: BuildContext | None = None,
                     n_random: int = 20, seed: int = 0) -> Powertrain:
    """Check a Powertrain: the contract, at the bounds, the middle and ``n_random`` random points."""
    from aerokit.core.ocp.model import chassis_names

    ctx = context or default_context()
    return _built(cls, Powertrain, "powertrain", table, ctx, n_random=n_random, seed=seed,
                  reserved=chassis_names(ctx.vehicle))


def check_track_source(source: Any, ref: str, *, search_path: Sequence[str | Path] = (),
                       smoothing: float = 5.0) -> Track:
    """Check a TrackSource instance: what it lists and says it searched, the track it opens for
    ``ref`` (finite curvature, positive widths, positions and headings of the shape asked for,
    sectors inside the lap), and None for a name that is not its own. Returns the track."""
    problems, track = track_source_problems(source, ref, search_path, smoothing)
    _fail(f"{type(source).__name__} (track source)", problems)
    return track


#: the control :func:`check_law` builds a law on, unless it is given one
LAW_CONTROL = VarSpec(name="angle", unit="deg", lower=0.0, upper=30.0, initial=8.0, scale=5.0)
#: the range of each scaled signal (the signal divided by its typical size) the law checks sample
SCALED_RANGE, SCALED_RANGES = (-2.0, 2.0), {"vx": (0.2, 2.0)}


def check_law(cls: type, table: Mapping[str, Any] | None = None, *, control: VarSpec | None = None,
              sizes: Mapping[str, float] | None = None, partition_of_unity: bool = False, n_random: int = 20,
              seed: int = 0) -> ControlLaw:
    """Check a ControlLaw subclass built from ``table`` (its family's keys of a ``law`` table) on
    ``control`` (default :data:`LAW_CONTROL`, an angle in deg from 0 to 30) with the typical
    sizes ``sizes`` of the device states it reads (``{"state.<name>": scale}``). A table the
    Config refuses is a ConfigError, a ValueError or TypeError of the constructor the family's
    refusal of it. The basis is checked at the ends, the middle and ``n_random`` random points of
    each input's scaled range (-2 to 2; vx 0.2 to 2: the signal divided by its typical size, as
    ``basis`` sees it). ``partition_of_unity``: claims the basis is never negative and sums to one.
    Returns the law."""
    if not (isinstance(cls, type) and issubclass(cls, ControlLaw)):
        raise ContractError(f"{cls!r} is not an aerokit.ControlLaw subclass")
    who = f"{cls.__name__} (control law)"
    config_cls = getattr(cls, "Config", None)
    if not attrs.has(config_cls):
        _fail(who, config_problems(config_cls))
    cfg = load_component_config(config_cls, dict(table or {}), path="law", source="test")
    try:
        law = cls(config=cfg, control=control or LAW_CONTROL, sizes=dict(sizes or {}))
    except (ValueError, TypeError, AerokitError):
        raise
    except Exception as exc:
        _fail(who, [f"__init__(config, control, sizes): raised {type(exc).__name__}: {exc} (at "
                    f"{raised_at(exc, cls)}); expected a law built from its validated Config (raise ValueError for a "
                    "configuration it cannot accept)"])
    problems = config_problems(config_cls) + _law_problems(law, sizes or {}, partition_of_unity=partition_of_unity,
                                                           n_random=n_random, seed=seed)
    _fail(who, problems)
    return law


def _law_problems(law: ControlLaw, sizes: Mapping[str, float], *, partition_of_unity: bool = False,
                 n_random: int = 20, seed: int = 0) -> list[str]:
    """What a built law's ``inputs()``, ``coefficients()`` and ``basis(signals)`` return, checked."""
    problems: list[str] = []
    near = type(law)
    names = sequence_of(problems, "inputs()", attempt(problems, "inputs()", law.inputs, near=near), str,
                        "a sequence of signal names, e.g. (\"vx\", \"ay\")")
    if names is not None:
        for n in names:
            if not is_signal(n):
                problems.append(f"inputs(): {n!r} is not a signal a law may read; the signals: {signal_names()}")
            elif n not in SIGNALS and n not in sizes:
                problems.append(f"inputs(): {n!r} is a state of the device; give check_law its typical size, "
                                f"sizes={{{n!r}: ...}}")
        unique_names(problems, "inputs()", names)
        if problems:  # (the only problems yet) the basis is not called on names that are not signals
            names = None
    coeffs = _coefficients(problems, law)
    if names is None:
        return problems
    syms = [ca.SX.sym(n.replace(".", "_")) for n in names]
    what = "basis(signals)"
    basis = attempt(problems, what, law.basis, dict(zip(names, syms)), near=near)
    if basis is FAILED:
        return problems
    if isinstance(basis, (str, bytes, Mapping)) or not isinstance(basis, Sequence):
        problems.append(f"{what}: returned {described(basis)}; expected a sequence of scalar expressions (or "
                        "numbers), one per coefficient")
        return problems
    bad = [(i, not_scalar(b)) for i, b in enumerate(basis) if not_scalar(b)]
    if bad:
        problems.append(f"{what}: " + "; ".join(f"item {i} is {w}" for i, w in bad)
                        + "; expected scalar expressions of the signals (or numbers)")
        return problems
    if coeffs is not None and len(basis) != len(coeffs):
        problems.append(f"{what}: returned {len(basis)} basis functions for {len(coeffs)} coefficients "
                        f"({', '.join(c.name for c in coeffs)}); expected one per coefficient, in their order")
    specs = [VarSpec(name=n, unit="-", lower=SCALED_RANGES.get(n, SCALED_RANGE)[0],
                     upper=SCALED_RANGES.get(n, SCALED_RANGE)[1]) for n in names]
    pts = samples(specs, n_random, seed)
    vals = finite_values(problems, f"{what} (each signal divided by its typical size)", list(basis), names, syms,
                         pts)
    if partition_of_unity and vals is not None:
        for row, p in zip(vals, pts):
            total, low = float(row.sum()), float(row.min()) if len(row) else 0.0
            if abs(total - 1.0) > 1e-9 or low < -1e-12:
                shown = "{" + ", ".join(f"{k} = {x:.6g}" for k, x in p.items()) + "}"
                problems.append(f"{what}: claimed to be a partition of unity, but at the scaled signals {shown} it "
                                f"sums to {total:.12g}" + (f" and item {int(row.argmin())} is {low:.6g}" if low < -1e-12
                                                         else "")
                                + "; expected basis functions >= 0 that sum to 1 at every point")
                break
    return problems


def _coefficients(problems: list[str], law: ControlLaw) -> list | None:
    """What ``coefficients()`` returns, checked: a non-empty sequence of Coefficient records with
    unique identifier names and lower <= initial <= upper, the initial value finite."""
    what = "coefficients()"
    coeffs = sequence_of(problems, what, attempt(problems, what, law.coefficients, near=type(law)), Coefficient,
                         "a non-empty sequence of aerokit.Coefficient, one per basis function")
    if coeffs is None:
        return None
    if not coeffs:
        problems.append(f"{what}: returned none; expected at least one aerokit.Coefficient (a law has a weight)")
        return None
    good = unique_names(problems, what, [c.name for c in coeffs])
    for c in coeffs:
        if not isinstance(c.name, str) or not c.name.isidentifier():
            problems.append(f"{what}: name {c.name!r}; expected an identifier (the weight becomes the design "
                            "parameter <device>.law.<control>.<name>)")
            good = False
        nums = (c.lower, c.initial, c.upper)
        if not all(map(is_number, nums)):
            problems.append(f"{what}: {c.name!r} has lower, initial and upper {nums!r}; expected numbers")
            good = False
        elif any(map(math.isnan, nums)) or not math.isfinite(c.initial):
            problems.append(f"{what}: {c.name!r} has lower {c.lower}, initial {c.initial} and upper {c.upper}; "
                            "expected numbers (bounds may be infinite; the initial value finite), no NaN")
            good = False
        elif not c.lower <= c.initial <= c.upper:
            problems.append(f"{what}: {c.name!r} starts at {c.initial:g}, outside its bounds [{c.lower:g}, "
                            f"{c.upper:g}]; expected lower <= initial <= upper")
            good = False
    return coeffs if good else None
