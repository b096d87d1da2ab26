"""Contract checks for plugin authors (use them in your own tests).

    from aerokit.testing import check_device, check_tyre, check_powertrain, check_track_source

    def test_my_flap_keeps_the_contract():
        check_device(MyFlap, {"open_drag": -0.03}, symmetric=True)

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

Components are built with :func:`default_context`: the study's car and its Table 4 aero map,
which ship with aerokit (``aerokit.build_context()``), so the checks work from a plain install.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np

from aerokit import COMPONENTS, AerokitError, BuildContext, Device, Powertrain, Track, Tyre, build_context
from aerokit.core.config.structure import load_component_config
from aerokit.core.host.component_checks import component_problems, track_source_problems
from aerokit.core.host.plugin_errors import construction_problem
from aerokit.core.host.value_checks import samples, symbolic_inputs

__all__ = ["ContractError", "build", "check_device", "check_powertrain", "check_track_source", "check_tyre",
           "default_context"]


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
