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

Functions here return lists of problems, each starting with the method it is about (the checks
they are made of are in :mod:`.value_checks`); :func:`check_components` turns them into one
PluginError naming the plugin, its distribution and version and the component
(:mod:`.plugin_errors`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import attrs
import casadi as ca
import numpy as np

from ..contract.aero import COMPONENTS, AeroCoefficients
from ..contract.fields import Param
from ..contract.interfaces import CHASSIS_INPUTS, POWERTRAIN_PREFIX, WHEELS, Device, PointState, Powertrain, Track, TrackInfo, TrackSource, Tyre
from ..contract.variables import Constraint, Output, ParamSpec, VarSpec
from .plugin_errors import component_error
from .value_checks import (FAILED, attempt, broadcasts, checked_number, checked_records, described, finite_values,
                           is_number, is_numeric, not_scalar, number_pair, samples, sequence_of, shown_array,
                           state_problems, symbolic_inputs, unique_names)

#: values of the point state at which device constraints and outputs are evaluated
POINT_SAMPLE = {"s": 100.0, "kappa": 0.0, "vx": 40.0, "vy": 0.0, "yaw_rate": 0.0, "ax": 0.0, "ay": 5.0, "steer": 0.02,
                "drive": 0.5, "brake": 0.0}
#: wheel speeds (rad/s) at which powertrain limits and outputs are evaluated
WHEEL_SPEED_SAMPLE = 150.0
#: the wheel torques (N m) and speeds (rad/s) of the point state at which device constraints are evaluated
WHEEL_SAMPLE = {**{f"torque_{w}": 500.0 for w in WHEELS}, **{f"omega_{w}": WHEEL_SPEED_SAMPLE for w in WHEELS}}


def chassis_input_problems(inputs, names, syms, pts) -> list[str]:
    """What is wrong with what a device's ``chassis_inputs(values)`` returned."""
    what = "chassis_inputs(values)"
    if not isinstance(inputs, Mapping):
        return [f"{what}: returned {described(inputs)}; expected a mapping of chassis inputs "
                f"({', '.join(CHASSIS_INPUTS)}, powertrain.<parameter>) to expressions"]
    problems, exprs = [], []
    for key, value in inputs.items():
        if key == "wheel_torque_offsets":
            if not isinstance(value, Sequence) or isinstance(value, str) or len(value) != 4:
                problems.append(f"{what}: 'wheel_torque_offsets' is {described(value)}; expected four torques "
                                f"(N m at {', '.join(WHEELS)})")
                continue
            items = list(value)
        elif key in CHASSIS_INPUTS or (isinstance(key, str) and key.startswith(POWERTRAIN_PREFIX)):
            items = [value]
        else:
            problems.append(f"{what}: sets {key!r}; a device may set {', '.join(CHASSIS_INPUTS)} or "
                            "powertrain.<parameter> (a design parameter of the powertrain)")
            continue
        bad = [not_scalar(e) for e in items if not_scalar(e)]
        if bad:
            problems.append(f"{what}: {key!r} is {bad[0]}; expected scalar expressions of the values")
        else:
            exprs += items
    if exprs and not problems:
        finite_values(problems, what, exprs, names, syms, pts)
    return problems

# --- the components ----------------------------------------------------------------------------------

def device_problems(dev: Device, *, n_random: int = 0, seed: int = 0) -> list[str]:
    """What ``dev`` returns from each Device method, checked."""
    near = type(dev)
    problems, names, specs, syms = symbolic_inputs(dev)
    if syms is not None:
        pts = samples(specs, n_random, seed)
        coeff = attempt(problems, "aero(values)", dev.aero, dict(syms), near=near)
        if coeff is not FAILED and not isinstance(coeff, AeroCoefficients):
            problems.append(f"aero(values): returned {described(coeff)}; expected an aerokit.AeroCoefficients with a "
                            f"scalar expression (or a number) for each of {', '.join(COMPONENTS)}")
        elif coeff is not FAILED:
            bad = {c: not_scalar(getattr(coeff, c)) for c in COMPONENTS}
            bad = {c: w for c, w in bad.items() if w}
            if bad:
                problems.append("aero(values): returned AeroCoefficients with "
                                + "; ".join(f"{c} {w}" for c, w in bad.items())
                                + "; expected each a scalar: a number or a 1x1 CasADi SX expression of the values")
            else:
                finite_values(problems, "aero(values)", [getattr(coeff, c) for c in COMPONENTS], names,
                              [syms[n] for n in names], pts)
        inputs = attempt(problems, "chassis_inputs(values)", dev.chassis_inputs, dict(syms), near=near)
        if inputs is not FAILED:
            problems += chassis_input_problems(inputs, names, [syms[n] for n in names], pts)
        point_syms = {k: ca.SX.sym(k) for k in POINT_SAMPLE}
        wheel_syms = {k: ca.SX.sym(k) for k in WHEEL_SAMPLE}
        point = PointState(**point_syms, wheel_torques=tuple(wheel_syms[f"torque_{w}"] for w in WHEELS),
                           wheel_speeds=tuple(wheel_syms[f"omega_{w}"] for w in WHEELS))
        all_names = names + list(point_syms) + list(wheel_syms)
        all_inputs = [syms[n] for n in names] + list(point_syms.values()) + list(wheel_syms.values())
        all_pts = [{**p, **POINT_SAMPLE, **WHEEL_SAMPLE} for p in pts]
        for method, kind in (("constraints", Constraint), ("outputs", Output)):
            what = f"{method}(values, point)"
            got = attempt(problems, what, getattr(dev, method), dict(syms), point, near=near)
            recs = checked_records(problems, what, got, kind)
            if recs:
                finite_values(problems, what, [r.expr for r in recs], all_names, all_inputs, all_pts)
        problems += state_problems(dev, dict(syms), [x.name for x in dev.states()], (point,),
                                   (all_names, all_inputs, all_pts))
    elements = attempt(problems, "elements()", dev.elements, near=near)
    names_e = sequence_of(problems, "elements()", elements, str, "a sequence of aero-map element names (strings)")
    if names_e is not None:
        unique_names(problems, "elements()", names_e)
    checked_number(problems, "force_height()", attempt(problems, "force_height()", dev.force_height, near=near),
                   "a height in m, a finite number >= 0", lambda h: math.isfinite(h) and h >= 0)
    return problems


def tyre_problems(tyre: Tyre, *, loads: Sequence[float] | None = None) -> list[str]:
    """What ``tyre`` returns from each Tyre method, checked at ``loads`` (default: 0.5, 1 and 1.5
    times its nominal load, within its load range) and slips of up to 0.3."""
    near = type(tyre)
    problems, names, specs, _ = symbolic_inputs(tyre)
    if specs:
        problems.append("controls() and parameters(): a tyre has none (the model reads them from devices and "
                        f"the powertrain only); got {', '.join(names)}")
    fz0 = checked_number(problems, "nominal_load()",
                         attempt(problems, "nominal_load()", tyre.nominal_load, near=near),
                         "a typical vertical load in N, a finite number > 0", lambda x: math.isfinite(x) and x > 0)
    rng = attempt(problems, "load_range()", tyre.load_range, near=near)
    lo, hi = 0.0, math.inf
    if rng is not FAILED:
        pair = number_pair(rng)
        if pair is None or not (0 <= pair[0] < pair[1]):
            problems.append(f"load_range(): returned {rng!r}; expected two numbers (lowest, highest) in N with "
                            "0 <= lowest < highest (highest may be math.inf)")
        else:
            lo, hi = pair
    peak = attempt(problems, "peak_slip()", tyre.peak_slip, near=near)
    pair = number_pair(peak) if peak is not FAILED else (0.5, 0.5)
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
    forces = attempt(problems, "forces(slip_ratio, slip_angle, fz)", tyre.forces, sr, sa, fz, near=near)
    fx_fy = None
    if forces is not FAILED:
        if not isinstance(forces, Sequence) or isinstance(forces, str) or len(forces) != 2:
            problems.append(f"forces(slip_ratio, slip_angle, fz): returned {described(forces)}; expected a tuple "
                            "(Fx, Fy) of two scalar expressions, in N")
        else:
            bad = [(n, not_scalar(v)) for n, v in zip(("Fx", "Fy"), forces) if not_scalar(v)]
            if bad:
                problems.append("forces(slip_ratio, slip_angle, fz): " + "; ".join(f"{n} is {w}" for n, w in bad)
                                + "; expected scalar expressions of the slips and the load")
            else:
                fx_fy = list(forces)
    mu = attempt(problems, "friction(fz)", tyre.friction, fz, near=near)
    if mu is not FAILED and not_scalar(mu):
        problems.append(f"friction(fz): returned {not_scalar(mu)}; expected a scalar expression of the load")
        mu = FAILED
    if fx_fy is not None and mu is not FAILED:
        finite_values(problems, "forces(slip_ratio, slip_angle, fz) and friction(fz)", fx_fy + [mu], in_names,
                      inputs, pts)
    numeric = attempt(problems, "friction(fz) on numbers", tyre.friction, ca.DM(loads[0]), near=near)
    if numeric is not FAILED:
        try:
            float(ca.DM(numeric))
        except Exception:
            problems.append(f"friction(fz) on numbers: returned {described(numeric)} for a casadi.DM load; expected a "
                            "number (aerokit checks the friction coefficient at the static and the solution's loads)")
    fx_s, fy_s = ca.SX.sym("fx"), ca.SX.sym("fy")
    for method, args, arg_names, vals in (
            ("grip_constraints(fx, fy, fz)", (fx_s, fy_s, fz), ["fx", "fy", "fz"],
             [{"fx": 100.0, "fy": 200.0, "fz": f} for f in loads]),
            ("slip_constraints(slip_ratio, slip_angle, fz)", (sr, sa, fz), in_names, pts)):
        got = attempt(problems, method, getattr(tyre, method.split("(")[0]), *args, near=near)
        recs = checked_records(problems, method, got, Constraint)
        if recs:
            finite_values(problems, method, [r.expr for r in recs], arg_names, list(args), vals)
    return problems


def powertrain_problems(pt: Powertrain, *, n_random: int = 0, seed: int = 0,
                        reserved: Mapping[str, str] | None = None) -> list[str]:
    """What ``pt`` returns from each Powertrain method, checked. ``reserved``: the chassis's
    variables by name, which a powertrain's own (unprefixed) names must not repeat."""
    near = type(pt)
    problems, names, specs, syms = symbolic_inputs(pt)
    if syms is None:
        return problems
    clashes = [n for n in names if n in (reserved or {})]
    if clashes:
        return problems + [f"controls(), parameters() and states(): {n!r} is also {reserved[n]}; expected a name of "
                           "its own (a powertrain's names are not prefixed)" for n in clashes]
    pts = samples(specs, n_random, seed)
    w = [ca.SX.sym(f"omega_{x}") for x in WHEELS]
    w_names = [f"omega_{x}" for x in WHEELS]
    inputs = [syms[n] for n in names] + w
    all_pts = [{**p, **{n: WHEEL_SPEED_SAMPLE for n in w_names}} for p in pts]
    exprs: list = []
    torques = attempt(problems, "wheel_torques(values)", pt.wheel_torques, dict(syms), near=near)
    if torques is not FAILED:
        if not isinstance(torques, Sequence) or isinstance(torques, str) or len(torques) != 4:
            problems.append(f"wheel_torques(values): returned {described(torques)}"
                            + (f" of {len(torques)}" if isinstance(torques, Sequence) else "")
                            + "; expected four scalar expressions, the torques (N m) at fl, fr, rl, rr")
        else:
            bad = [(x, not_scalar(t)) for x, t in zip(WHEELS, torques) if not_scalar(t)]
            if bad:
                problems.append("wheel_torques(values): " + "; ".join(f"{x} is {b}" for x, b in bad)
                                + "; expected scalar expressions of the values")
            else:
                finite_values(problems, "wheel_torques(values)", list(torques), names, [syms[n] for n in names], pts)
    for method, kind in (("constraints", Constraint), ("outputs", Output)):
        what = f"{method}(values, wheel_speeds)"
        got = attempt(problems, what, getattr(pt, method), dict(syms), list(w), near=near)
        recs = checked_records(problems, what, got, kind)
        if recs:
            exprs = [r.expr for r in recs]
            finite_values(problems, what, exprs, names + w_names, inputs, all_pts)
    problems += state_problems(pt, dict(syms), [x.name for x in pt.states()], (list(w),),
                               (names + w_names, inputs, all_pts))
    demands = attempt(problems, "demands(values)", pt.demands, dict(syms), near=near)
    if demands is not FAILED:
        if not isinstance(demands, Mapping) or set(demands) - {"drive", "brake"}:
            problems.append(f"demands(values): returned {described(demands)}; expected a mapping with the keys "
                            "'drive' and/or 'brake' (dimensionless demands)")
        else:
            bad = [(k, not_scalar(e)) for k, e in demands.items() if not_scalar(e)]
            if bad:
                problems.append("demands(values): " + "; ".join(f"{k} is {b}" for k, b in bad)
                                + "; expected scalar expressions of the values")
            elif demands:
                finite_values(problems, "demands(values)", list(demands.values()), names,
                              [syms[n] for n in names], pts)
    pvals = {s.name: s.value for s in specs if isinstance(s, ParamSpec)}
    speeds = np.array([10.0, 100.0, 200.0])
    tmax = attempt(problems, "max_drive_torque(wheel_speed, params)", pt.max_drive_torque, speeds, dict(pvals),
                   near=near)
    if tmax is not FAILED:
        arr = np.asarray(tmax, dtype=float) if is_numeric(tmax) else None
        if arr is None or arr.shape != speeds.shape or not np.all(np.isfinite(arr)) or np.any(arr < 0):
            problems.append(f"max_drive_torque(wheel_speed, params): returned {shown_array(tmax)} for wheel speeds "
                            f"{speeds.tolist()} rad/s; expected a numpy array of the same shape, finite and >= 0 (N m)")
    total = np.array([-1000.0, 0.0, 1000.0])
    guess = attempt(problems, "guess_controls(total_torque, params)", pt.guess_controls, total, dict(pvals), near=near)
    if guess is not FAILED:
        controls = [s.name for s in pt.controls()]  # (its states are VarSpecs among the specs too)
        if not isinstance(guess, Mapping):
            problems.append(f"guess_controls(total_torque, params): returned {described(guess)}; expected a dict of an "
                            f"array for each control ({', '.join(controls) or 'none'})")
        else:
            missing = [c for c in controls if c not in guess]
            if missing:
                problems.append(f"guess_controls(total_torque, params): has no {', '.join(map(repr, missing))}; "
                                "expected an array for every control")
            for c in controls:
                if c in guess and not broadcasts(guess[c], total.shape):
                    problems.append(f"guess_controls(total_torque, params): {c!r} is {shown_array(guess[c])}; "
                                    f"expected finite numbers of the shape of total_torque {total.shape}")
    return problems


def track_problems(track: Any) -> list[str]:
    """What a Track returns, checked at points along its length."""
    if not isinstance(track, Track):
        return [f"open(ref, search_path, smoothing): returned {described(track)}; expected an aerokit.Track "
                "(e.g. aerokit.CentrelineTrack) or None when ref is not this source's"]
    problems: list[str] = []
    near = type(track)
    name = getattr(track, "name", None)
    if not isinstance(name, str) or not name:
        problems.append(f"name: {name!r}; expected the track's name, a non-empty string")
    length = getattr(track, "length", None)
    if not is_number(length) or not (math.isfinite(length) and length > 0):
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
    flat = attempt(problems, "is_flat()", track.is_flat, near=near)
    if flat is not FAILED and not isinstance(flat, (bool, np.bool_)):
        problems.append(f"is_flat(): returned {described(flat)}; expected True or False")
    three_d = flat is not FAILED and isinstance(flat, (bool, np.bool_)) and not flat
    if three_d:  # a 3-D road: its geometry is checked too
        methods += [(m, False) for m in ("elevation", "slope", "banking", "slope_rate", "banking_rate")]
    for method, positive in methods:
        got = attempt(problems, f"{method}(s)", getattr(track, method), s, near=near)
        if got is FAILED:
            continue
        arr = np.asarray(got, dtype=float) if is_numeric(got) else None
        if arr is None or arr.shape != s.shape or not np.all(np.isfinite(arr)) or (positive and np.any(arr <= 0)):
            shown = described(got) if arr is None or arr.shape != s.shape else \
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
    xy = attempt(problems, "position(s)", track.position, s, near=near)
    if xy is not FAILED:
        if (not isinstance(xy, Sequence) or len(xy) != 2 or not all(is_numeric(c) for c in xy)
                or any(np.asarray(c, dtype=float).shape != s.shape or not np.all(np.isfinite(c)) for c in xy)):
            problems.append(f"position(s): returned {described(xy)}; expected a tuple (x, y) of two finite arrays "
                            f"of the shape of s {s.shape}")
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
                       loads: Sequence[float] | None = None, reserved: Mapping[str, str] | None = None) -> list[str]:
    """The contract checks of one built component of ``kind`` (device, tyre, powertrain):
    its Config's fields, then what its methods return (at ``n_random`` random points of its
    inputs too; a tyre at ``loads``); ``reserved``, the chassis's variable names (a powertrain's)."""
    problems = config_problems(type(obj).Config)
    if kind == "device":
        problems += device_problems(obj, n_random=n_random, seed=seed)
    elif kind == "tyre":
        problems += tyre_problems(obj, loads=loads)
    elif kind == "powertrain":
        problems += powertrain_problems(obj, n_random=n_random, seed=seed, reserved=reserved)
    return problems


def track_source_problems(source: Any, ref: str, search_path: Sequence[Path] = (), smoothing: float = 5.0):
    """A TrackSource checked: what ``available``, ``searched`` and ``open`` return, the track it
    opens for ``ref`` (:func:`track_problems`), and None for a name that is not its own.
    Returns (problems, the track or None)."""
    if not isinstance(source, TrackSource):
        return [f"registered as {described(source)}; expected an aerokit.TrackSource instance"], None
    problems: list[str] = []
    near = type(source)
    paths = [Path(p) for p in search_path]
    sequence_of(problems, "available(search_path)",
                attempt(problems, "available(search_path)", source.available, paths, near=near), TrackInfo,
                "a list of aerokit.TrackInfo")
    sequence_of(problems, "searched(ref, search_path)",
                attempt(problems, "searched(ref, search_path)", source.searched, ref, paths, near=near), str,
                "a list of strings")
    track = attempt(problems, f"open({ref!r}, search_path, smoothing)",
                    lambda: source.open(ref, paths, smoothing=smoothing), near=near)
    if track is None:
        problems.append(f"open({ref!r}, search_path, smoothing): returned None; expected the track {ref!r}")
    elif track is not FAILED:
        problems += track_problems(track)
    foreign = "no-such-track-" + "x" * 12
    other = attempt(problems, f"open({foreign!r}, search_path, smoothing)",
                    lambda: source.open(foreign, paths, smoothing=smoothing), near=near)
    if other is not None and other is not FAILED:
        problems.append(f"open({foreign!r}, search_path, smoothing): returned {described(other)}; expected None for a "
                        "name that is not this source's (aerokit then asks the next source)")
    return problems, (track if isinstance(track, Track) else None)


# --- the host's call ------------------------------------------------------------------------------------

def check_components(registry: Any, built: Iterable[tuple[Any, Any]], source: str = "",
                     reserved: Mapping[str, str] | None = None) -> None:
    """Check each built component of a run; ``built`` holds (its ComponentConfig, the object);
    ``reserved``, the chassis's variables by name (:func:`aerokit.core.ocp.model.chassis_names`).

    Raises one PluginError for the first component that breaks the contract, naming its plugin,
    distribution and version, the component and where the run asked for it, and every problem."""
    for comp, obj in built:
        if obj is None:
            continue
        problems = component_problems(comp.kind, obj, reserved=reserved)
        if problems:
            raise component_error(registry, comp, problems, source)
