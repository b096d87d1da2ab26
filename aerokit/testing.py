"""Contract checks for plugin authors (use them in your own tests).

    from aerokit.testing import check_device, check_tyre, check_powertrain

    def test_my_flap_keeps_the_contract():
        check_device(MyFlap, {"open_drag": -0.03}, symmetric=True)

Each check builds the component from a config table exactly as aerokit does (so config errors
surface as they would for a user), then verifies: every variable has a unit, finite bounds
and a positive scale; the symbolic outputs are CasADi expressions that are finite and have
finite derivatives at the bounds, the middle and random points of the declared ranges;
claimed symmetries hold. A failure raises ``ContractError`` naming what broke.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np

from aerokit.core.contract.aero import COMPONENTS, AeroCoefficients, PolynomialAeroMap
from aerokit.core.config.structure import load_component_config
from aerokit.core.contract.interfaces import BuildContext, Device, PointState, Powertrain, Tyre
from aerokit.core.contract.variables import ParamSpec, VarSpec

__all__ = ["ContractError", "build", "check_device", "check_powertrain", "check_tyre", "default_context"]

_ROOT = Path(__file__).resolve().parents[1]


class ContractError(AssertionError):
    """A plugin broke the aerokit plugin contract."""


def default_context() -> BuildContext:
    """The study's car and Table 4 aero map (from the aerokit checkout), for building components in tests."""
    from aerokit.core.config.load import load_config
    from aerokit.core.host.plugins import make_plugin_manager

    cfg = load_config(_ROOT / "configs" / "quickstart.toml", make_plugin_manager().registry)
    amap = PolynomialAeroMap.load(cfg.aero_map) if cfg.aero_map else None
    return BuildContext(vehicle=cfg.vehicle, aero_map=amap, base_dir=cfg.base_dir)


def build(cls: type, table: Mapping[str, Any] | None = None, *, name: str = "under_test",
          context: BuildContext | None = None):
    """Validate ``table`` with ``cls.Config`` and build the component, as a run would."""
    cfg = load_component_config(cls.Config, dict(table or {}), path=name, source="test")
    return cls(name=name, config=cfg, context=context or default_context())


def _check_specs(specs, kind: str) -> None:
    names = set()
    for s in specs:
        if not isinstance(s, (VarSpec, ParamSpec)):
            raise ContractError(f"{kind} {s!r} is not a VarSpec/ParamSpec")
        if not s.unit:
            raise ContractError(f"{kind} {s.name!r} has no unit")
        if not (math.isfinite(s.lower) and math.isfinite(s.upper)):
            raise ContractError(f"{kind} {s.name!r} needs finite bounds (got [{s.lower}, {s.upper}])")
        if not s.scale > 0:
            raise ContractError(f"{kind} {s.name!r} needs a positive scale")
        if s.name in names:
            raise ContractError(f"{kind} name {s.name!r} is declared twice")
        names.add(s.name)


def _samples(specs, n_random: int, rng) -> list[dict[str, float]]:
    lo = np.array([s.lower for s in specs])
    hi = np.array([s.upper for s in specs])
    pts = [lo, hi, 0.5 * (lo + hi)] + [lo + (hi - lo) * rng.random(len(specs)) for _ in range(n_random)]
    return [dict(zip([s.name for s in specs], p)) for p in pts]


def _finite_with_derivatives(outputs: list, inputs: list, samples: list[list[float]], what: str) -> np.ndarray:
    x = ca.vertcat(*inputs) if inputs else ca.SX(0, 1)
    y = ca.vertcat(*outputs)
    try:
        f = ca.Function("contract", [x], [y, ca.jacobian(y, x)])
    except Exception as exc:
        raise ContractError(f"{what}: outputs are not differentiable CasADi expressions of the inputs: {exc}")
    vals = []
    for s in samples:
        out, jac = f(s)
        out, jac = np.array(out), np.array(jac)
        if not (np.all(np.isfinite(out)) and np.all(np.isfinite(jac))):
            raise ContractError(f"{what}: NaN or infinite value or derivative at inputs {s}")
        vals.append(out.ravel())
    return np.array(vals)


def _built_with_specs(cls: type, base: type, table, context):
    """Build ``cls`` (a ``base`` subclass), check its control and parameter specs; symbols for each."""
    if not issubclass(cls, base):
        raise ContractError(f"{cls!r} is not an aerokit.{base.__name__} subclass")
    obj = build(cls, table, context=context)
    controls, params = list(obj.controls()), list(obj.parameters())
    _check_specs(controls, "control")
    _check_specs(params, "parameter")
    specs = controls + params
    return obj, controls, params, specs, {s.name: ca.SX.sym(s.name) for s in specs}


def check_device(cls: type, table: Mapping[str, Any] | None = None, *, symmetric: bool = False,
                 context: BuildContext | None = None, n_random: int = 20, seed: int = 0) -> Device:
    """Check a Device subclass built from ``table``. ``symmetric``: claims equal left/right lift, no side force."""
    dev, controls, params, specs, syms = _built_with_specs(cls, Device, table, context)
    for c in controls:
        if c.rate_limit is not None and not c.rate_limit > 0:
            raise ContractError(f"control {c.name!r}: rate limit must be > 0")
    coeff = dev.aero(dict(syms))
    if not isinstance(coeff, AeroCoefficients):
        raise ContractError(f"aero() must return AeroCoefficients, got {type(coeff).__name__}")
    outs = [ca.SX(getattr(coeff, c)) for c in COMPONENTS]
    rng = np.random.default_rng(seed)
    samples = [[p[s.name] for s in specs] for p in _samples(specs, n_random, rng)] if specs else [[]]
    vals = _finite_with_derivatives(outs, list(syms.values()), samples, f"{cls.__name__}.aero")
    if symmetric:
        i_l, i_r = COMPONENTS.index("CL_left"), COMPONENTS.index("CL_right")
        i_s = [COMPONENTS.index("CS_front"), COMPONENTS.index("CS_rear")]
        if not np.allclose(vals[:, i_l], vals[:, i_r]) or not np.allclose(vals[:, i_s], 0.0):
            raise ContractError(f"{cls.__name__} claims symmetry but gives unequal side lift or a side force")
    elements = dev.elements()
    if isinstance(elements, str) or not all(isinstance(e, str) for e in elements):
        raise ContractError(f"elements() must return the names of aero-map elements (got {elements!r})")
    if len(set(elements)) != len(elements):
        raise ContractError(f"elements() names an element twice: {list(elements)}")
    h = dev.force_height()
    if not (isinstance(h, (int, float)) and h >= 0):
        raise ContractError(f"force_height() must be a height >= 0 in m (got {h!r})")
    # extra constraints and outputs must be expressions of the declared inputs and the point state
    point_syms = {k: ca.SX.sym(k) for k in ("s", "kappa", "vx", "vy", "yaw_rate", "ax", "ay")}
    point = PointState(**point_syms)
    cons = list(dev.constraints(dict(syms), point))
    for c in cons:
        if not c.lower <= c.upper:
            raise ContractError(f"constraint {c.name!r}: lower bound above upper bound")
    if cons:
        allx = list(syms.values()) + list(point_syms.values())
        vals = [s + [100.0, 0.0, 40.0, 0.0, 0.0, 0.0, 5.0] for s in samples]
        _finite_with_derivatives([c.expr for c in cons], allx, vals, f"{cls.__name__}.constraints")
    return dev


def check_tyre(cls: type, table: Mapping[str, Any] | None = None, *, loads=(1000.0, 4000.0, 8000.0),
               context: BuildContext | None = None) -> Tyre:
    """Check a Tyre: finite, differentiable, odd forces; positive friction; peak slips inside the range."""
    if not issubclass(cls, Tyre):
        raise ContractError(f"{cls!r} is not an aerokit.Tyre subclass")
    tyre = build(cls, table, context=context)
    sr, sa, fz = ca.SX.sym("sr"), ca.SX.sym("sa"), ca.SX.sym("fz")
    fx, fy = tyre.forces(sr, sa, fz)
    mu = tyre.friction(fz)
    samples = [[s, a, f] for f in loads for s in (-0.3, -0.05, 0.0, 0.05, 0.3) for a in (-0.3, -0.05, 0.0, 0.05, 0.3)]
    vals = _finite_with_derivatives([fx, fy, mu], [sr, sa, fz], samples, f"{cls.__name__}.forces")
    if np.any(vals[:, 2] <= 0):
        raise ContractError(f"{cls.__name__}.friction must be positive over loads {loads}")
    odd = ca.Function("odd", [sr, sa, fz], [fx, fy])
    for s in samples:
        a = np.array(odd(*s)).ravel()
        b = np.array(odd(-s[0], -s[1], s[2])).ravel()
        if not np.allclose(a, -b, rtol=1e-9, atol=1e-9):
            raise ContractError(f"{cls.__name__}.forces must be odd in the slips (at {s})")
    psr, psa = tyre.peak_slip()
    if not (0 < psr < 1 and 0 < psa < 1):
        raise ContractError(f"peak_slip() should give slips in (0, 1), got {(psr, psa)}")
    fxs, fys = ca.SX.sym("fx"), ca.SX.sym("fy")
    for c in tyre.grip_constraints(fxs, fys, fz):
        _finite_with_derivatives([c.expr], [fxs, fys, fz], [[100.0, 200.0, f] for f in loads],
                                 f"{cls.__name__}.grip_constraints")
    return tyre


def check_powertrain(cls: type, table: Mapping[str, Any] | None = None, *, context: BuildContext | None = None,
                     n_random: int = 20, seed: int = 0) -> Powertrain:
    """Check a Powertrain: specs, finite differentiable torques and limits, numeric helpers consistent."""
    pt, controls, params, specs, syms = _built_with_specs(cls, Powertrain, table, context)
    w = [ca.SX.sym(f"w{i}") for i in range(4)]
    torques = list(pt.wheel_torques(dict(syms)))
    if len(torques) != 4:
        raise ContractError("wheel_torques() must return four torques (fl, fr, rl, rr)")
    cons = [c.expr for c in pt.constraints(dict(syms), w)]
    rng = np.random.default_rng(seed)
    samples = [[p[s.name] for s in specs] + [150.0] * 4 for p in _samples(specs, n_random, rng)]
    _finite_with_derivatives(torques + cons, list(syms.values()) + w, samples, f"{cls.__name__}")
    pvals = {p.name: p.value for p in params}
    tmax = pt.max_drive_torque(np.array([10.0, 100.0, 200.0]), pvals)
    if np.any(~np.isfinite(tmax)) or np.any(tmax < 0):
        raise ContractError("max_drive_torque() must be finite and >= 0")
    g = pt.guess_controls(np.array([-1000.0, 0.0, 1000.0]), pvals)
    missing = [c.name for c in controls if c.name not in g]
    if missing:
        raise ContractError(f"guess_controls() must return every control; missing {missing}")
    return pt
