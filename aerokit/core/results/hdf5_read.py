"""Reading a result file that passed :mod:`.hdf5_guard` and its checksums into a :class:`Result`:
every group, dataset and attribute of the layout (docs/results-format.md) of its type and shape,
the series of a group of one length, or :class:`~.hdf5_guard.Damaged` naming what and where. A
checksum finds damage, not a forger who recomputes it, so what the presentation relies on (a
number where it formats a number, ``/solution/states/vx``, columns of one length) is checked here.
Also the rule of format 1.0 files, whose attributes no checksum covers (:func:`check_1_0_layout`).
"""

from __future__ import annotations

import attrs
import h5py
import numpy as np

from .checks import Checks
from .hdf5_guard import Damaged, parse_json, parse_toml
from .record import LapSummary, Parameter, Result, Series, SolverStats, SolveStage, TrackData, ValueSensitivity

_MISSING = object()
UNVERIFIED = "format 1.0 files carry no full checksum: lap time, success and solver figures cannot be trusted"
_NUMBER = (int, float)
_SCALAR = (str, int, float, bool)
TRACK_SERIES = ("s", "x", "y", "heading", "kappa", "width_left", "width_right")
TRACK_3D = ("elevation", "slope", "banking")
SERIES_GROUPS = ("states", "controls", "algebraics", "outputs")
#: the attributes of /grid and /checks that readers format, by type (others: any single value)
GRID_TYPES = {**dict.fromkeys(("step", "requested_step", "reg_reference_step", "min_step", "max_step", "tolerance",
                               "refine_fraction", "requested_min_step", "requested_max_step"), _NUMBER),
              **dict.fromkeys(("degree", "intervals", "rounds"), int),
              **dict.fromkeys(("scheme", "controls", "mesh"), str)}
#: the record of /checks (aerokit.core.results.checks.Checks): each field of its type, those without a default required
_TYPES = {"float": _NUMBER, "int": int, "str": str, "bool": bool}
CHECKS_TYPES = {a.name: _TYPES.get(str(a.type), _SCALAR) for a in attrs.fields(Checks)} | {"track_repairs": str}
CHECKS_REQUIRED = tuple(a.name for a in attrs.fields(Checks) if a.default is attrs.NOTHING)
STATE_TYPES = {**dict.fromkeys(("unit", "closure", "bound_key", "display_unit", "description"), str),
               **dict.fromkeys(("start", "lower", "upper", "end_lower", "end_upper", "display_scale"), _NUMBER)}
#: what format 1.0 wrote (aerokit before full-sha256): a file labelled 1.0 holds nothing else
LAYOUT_1_0 = {
    "/": {"encoding-type", "encoding-version", "aerokit_version", "created_utc", "command", "config_source",
          "laptime_s", "success", "content-sha256", "config_toml", "plugins", "components", "grid", "track",
          "solution", "parameters", "value_sensitivities", "solver", "checks", "warm_start"},
    "/grid": {"step", "requested_step", "degree", "scheme", "controls", "reg_reference_step", "intervals"},
    "/track": {"name", "origin", "length", *TRACK_SERIES, "sectors"},
    "/solution": {"s", "t", *SERIES_GROUPS, "mesh", "sector_times"},
    "/checks": {"dynamics_defect", "dynamics_defect_state", "dynamics_defect_s", "integration_failures",
                "grip_usage", "grip_usage_s", "min_wheel_load_N", "min_wheel_load_s", "edge_violation_m",
                "edge_violation_s", "track_repairs"},
}


@attrs.frozen(kw_only=True)
class UnverifiedResult(Result):
    """A result read from a format 1.0 file: its datasets are checked, its attributes (the lap
    time, ``success``, the solver's figures) are covered by no checksum. ``aerokit show`` says
    so, ``aerokit run --init`` refuses it."""

    source: str  # the file
    unverified: str = UNVERIFIED  # why it cannot be trusted

    def summary(self) -> dict:
        return {**super().summary(), "verified": False, "unverified": self.unverified}


def unverified(result: Result, path) -> UnverifiedResult:
    return UnverifiedResult(**attrs.asdict(result, recurse=False), source=str(path))


def check_1_0_layout(f: h5py.File) -> None:
    """A file labelled 1.0 holds only what format 1.0 wrote: anything a later format added
    (``full-sha256``, ``physically_valid``, ``/refinement``, ``/summaries``, a 3-D road, the
    mesh attributes of ``/grid``, ...) makes it damaged, a newer file relabelled."""
    for where, allowed in LAYOUT_1_0.items():
        if where != "/" and where not in f:
            continue
        obj = f[where]
        names = set(obj.attrs) | (set(obj.keys()) if isinstance(obj, h5py.Group) else set())
        extra = sorted(names - allowed)
        if extra:
            at = "" if where == "/" else f" {where}"
            raise Damaged(f"it says format 1.0 but holds{at} {', '.join(extra)}, which format 1.0 never wrote")


def _where(obj) -> str:
    return obj.name or "/"


def _value(obj, key: str):
    v = obj.attrs[key]
    if isinstance(v, np.ndarray):
        if v.shape != ():
            raise Damaged(f"attribute {key} of {_where(obj)} is a list, not a single value")
        v = v[()]
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, bytes):
        try:
            v = v.decode("utf-8")
        except UnicodeDecodeError:
            raise Damaged(f"attribute {key} of {_where(obj)} is not UTF-8 text") from None
    return v


def _typed(obj, key: str, types, default=_MISSING):
    """The attribute ``key`` of ``obj``: a single value of ``types`` (a bool is no number), or ``default``."""
    if key not in obj.attrs:
        if default is _MISSING:
            raise Damaged(f"attribute {key} of {_where(obj)} missing")
        return default
    v = _value(obj, key)
    if not isinstance(v, types) or (isinstance(v, bool) and bool not in _tuple(types)):
        what = {str: "text", int: "a whole number", bool: "true or false", _NUMBER: "a number",
                _SCALAR: "a single value", (bool, int): "true or false"}.get(types, str(types))
        raise Damaged(f"attribute {key} of {_where(obj)} is {type(v).__name__} {v!r:.40}, not {what}")
    return v


def _tuple(types) -> tuple:
    return types if isinstance(types, tuple) else (types,)


def text(obj, key: str, default=_MISSING) -> str:
    return _typed(obj, key, str, default)


def real(obj, key: str, default=_MISSING) -> float:
    v = _typed(obj, key, _NUMBER, default)
    return v if v is default else float(v)


def whole(obj, key: str, default=_MISSING) -> int:
    return _typed(obj, key, int, default)


def flag(obj, key: str, default=_MISSING) -> bool:
    v = _typed(obj, key, (bool, int), default)
    if v is not default and v not in (0, 1):
        raise Damaged(f"attribute {key} of {_where(obj)} is {v}, not true or false")
    return v if v is default else bool(v)


def _attrs_typed(obj, types: dict) -> dict:
    """Every attribute of ``obj``, those named in ``types`` of that type, the others single values."""
    return {k: _typed(obj, k, types.get(k, _SCALAR)) for k in obj.attrs}


def member(g, name: str, kind=h5py.Dataset, default=_MISSING):
    """``g[name]``, a dataset (or group); ``default`` when absent, else damaged."""
    if name not in g:
        if default is _MISSING:
            raise Damaged(f"{_where(g).rstrip('/')}/{name} missing")
        return default
    obj = g[name]
    if not isinstance(obj, kind):
        raise Damaged(f"{obj.name} is not a {'dataset' if kind is h5py.Dataset else 'group'}")
    return obj


def _members(g, kind=h5py.Dataset) -> dict:
    return {k: member(g, k, kind) for k in g}


def vector(d: h5py.Dataset, n: int | None = None, kinds: str = "iuf", at_least: int = 0) -> np.ndarray:
    """A 1-D dataset of numbers (of length ``n``, or at least ``at_least`` long)."""
    if len(d.shape) != 1 or d.dtype.kind not in kinds:
        raise Damaged(f"{d.name} is {_shape(d)}, not a list of numbers")
    if n is not None and d.shape[0] != n:
        raise Damaged(f"{d.name} has {d.shape[0]} values where {n} belong")
    if d.shape[0] < at_least:
        raise Damaged(f"{d.name} has {d.shape[0]} values (at least {at_least} belong)")
    return d[()]


def number(d: h5py.Dataset) -> float:
    if d.shape != () or d.dtype.kind not in "iuf":
        raise Damaged(f"{d.name} is {_shape(d)}, not a single number")
    return float(d[()])


def _shape(d: h5py.Dataset) -> str:
    kind = "text" if h5py.check_string_dtype(d.dtype) else str(d.dtype)
    return f"{kind} of shape {d.shape}"


def strings(d: h5py.Dataset) -> list[str]:
    if h5py.check_string_dtype(d.dtype) is None or len(d.shape) > 1:
        raise Damaged(f"{d.name} is {_shape(d)}, not a list of text")
    try:
        return [x.decode() if isinstance(x, bytes) else str(x) for x in np.asarray(d[()]).reshape(-1)]
    except UnicodeDecodeError:
        raise Damaged(f"{d.name} is not UTF-8 text") from None


def one_text(d: h5py.Dataset) -> str:
    if d.shape != ():
        raise Damaged(f"{d.name} is {_shape(d)}, not one text")
    return strings(d)[0]


def _columns(g, names: tuple[str, ...]) -> list[list[str]]:
    cols = [strings(member(g, k)) for k in names]
    if len({len(c) for c in cols}) > 1:
        raise Damaged(f"the lists of {g.name} have different lengths ({', '.join(str(len(c)) for c in cols)})")
    return cols


def read_layout(f: h5py.File) -> Result:
    names, dists, vers = _columns(member(f, "plugins", h5py.Group), ("name", "distribution", "version"))
    plugins = tuple({"name": n, "distribution": d, "version": v} for n, d, v in zip(names, dists, vers) if n)
    kinds, cnames, cplug = _columns(member(f, "components", h5py.Group), ("kind", "name", "plugin"))
    components = tuple({"kind": k, "name": n, "plugin": p} for k, n, p in zip(kinds, cnames, cplug) if k)
    config_text = one_text(member(f, "config_toml"))
    _check_config(parse_toml(config_text, "/config_toml"))
    sg = member(f, "solution", h5py.Group)
    s = vector(member(sg, "s"), at_least=2)
    traj: dict[str, Series] = {}
    groups: dict[str, tuple[str, ...]] = {}
    for group in SERIES_GROUPS:
        g = member(sg, group, h5py.Group, None if group != "states" else _MISSING)
        if g is None:
            continue
        groups[group] = tuple(g.keys())
        for name, d in _members(g).items():
            if name in traj:
                raise Damaged(f"{d.name} repeats the name of another series of /solution")
            traj[name] = Series(values=vector(d, len(s)), unit=text(d, "units", "-"),
                                description=text(d, "long_name", ""))
    if "vx" not in traj:
        raise Damaged("/solution/states/vx missing")
    mg = member(sg, "mesh", h5py.Group)
    ms = vector(member(mg, "s"), at_least=2)
    mesh = {k: (ms if k == "s" else vector(d, len(ms))) for k, d in _members(mg).items()}
    rg = member(f, "refinement", h5py.Group, {})
    interval_error = vector(rg["error_estimate"], len(ms) - 1) if "error_estimate" in rg else None
    refinement = _rounds(member(rg, "rounds", h5py.Group)) if "rounds" in rg else ()
    integrals = _integrals(f)
    return Result(config_text=config_text, config_source=text(f, "config_source", ""),
                  created_utc=text(f, "created_utc", ""), aerokit_version=text(f, "aerokit_version", ""),
                  command=text(f, "command", ""), plugins=plugins, components=components,
                  grid=_attrs_typed(member(f, "grid", h5py.Group), GRID_TYPES), laptime=real(f, "laptime_s"),
                  sector_times=tuple(float(x) for x in vector(member(sg, "sector_times"))),
                  parameters=_parameters(member(f, "parameters", h5py.Group)),
                  solver=_solver(member(f, "solver", h5py.Group)), track=_track(member(f, "track", h5py.Group)),
                  s=s, t=vector(member(sg, "t"), len(s)), trajectory=traj, groups=groups, mesh=mesh,
                  warm_start=_warm_start(member(f, "warm_start", h5py.Group, {})), checks=_checks(f),
                  value_sensitivities=_value_sensitivities(f),
                  valid=flag(f, "physically_valid", True), invalid_reason=text(f, "invalid_reason", ""),
                  interval_error=interval_error, refinement=refinement, integrals=integrals,
                  summaries=_summaries(f, integrals), component_states=_component_states(f), laws=_laws(f))


def _check_config(cfg: dict) -> None:
    """What readers of the embedded config take from it (the analysis' mass and gravity, the aero map)."""
    for table, keys in (("vehicle", {"mass": _NUMBER, "gravity": _NUMBER}), ("aero", {"map": str})):
        t = cfg.get(table, {})
        if not isinstance(t, dict):
            raise Damaged(f"/config_toml: [{table}] is not a table")
        for key, types in keys.items():
            if key in t and (not isinstance(t[key], types) or isinstance(t[key], bool)):
                raise Damaged(f"/config_toml: {table}.{key} is {type(t[key]).__name__}")


def _track(tg) -> TrackData:
    s = vector(member(tg, "s"), at_least=2)
    length = real(tg, "length")
    if not 0 < length < float("inf"):
        raise Damaged(f"attribute length of /track is {length}")
    series = {k: vector(member(tg, k), len(s)) for k in TRACK_SERIES[1:]}
    road = {k: vector(tg[k], len(s)) for k in TRACK_3D if k in tg}
    return TrackData(name=text(tg, "name"), origin=text(tg, "origin"), length=length, s=s, **series,
                     sectors=tuple(float(x) for x in vector(member(tg, "sectors"))), **road)


def _rounds(og) -> tuple[dict, ...]:
    cols = {k: vector(d, kinds="biuf") for k, d in _members(og).items()}
    if "laptime_s" not in cols:
        raise Damaged(f"{og.name}/laptime_s missing")
    if len({len(c) for c in cols.values()}) > 1:
        raise Damaged(f"the columns of {og.name} have different lengths ("
                      + ", ".join(f"{k} {len(c)}" for k, c in cols.items()) + ")")
    return tuple({k: c[i].item() for k, c in cols.items()} for i in range(len(cols["laptime_s"])))


def _parameters(pg) -> tuple[Parameter, ...]:
    return tuple(Parameter(name=k, value=number(d), unit=text(d, "units", "-"), optimise=flag(d, "optimised"),
                           lower=real(d, "lower"), upper=real(d, "upper"), description=text(d, "long_name", ""),
                           sensitivity=real(d, "sensitivity_s_per_unit", float("nan")))
                 for k, d in _members(pg).items())


def _solver(vg) -> SolverStats:
    stages = []
    sg = member(vg, "stages", h5py.Group)
    for key in sorted(sg):
        g = member(sg, key, h5py.Group)
        options = parse_json(text(g, "options_json", "{}"), f"attribute options_json of {g.name}")
        if not isinstance(options, dict):
            raise Damaged(f"attribute options_json of {g.name} is not a JSON object")
        stages.append(SolveStage(name=text(g, "name"), return_status=text(g, "return_status"),
                                 success=flag(g, "success"), iterations=whole(g, "iterations"),
                                 wall_time=real(g, "wall_time_s"), objective=real(g, "objective"),
                                 function_time=real(g, "function_time_s", 0.0), options=options))
    hg = member(vg, "history", h5py.Group)
    return SolverStats(return_status=text(vg, "return_status"), success=flag(vg, "success"),
                       iterations=whole(vg, "iterations"), wall_time=real(vg, "wall_time_s"),
                       build_time=real(vg, "build_time_s"), solve_time=real(vg, "solve_time_s"),
                       objective=real(vg, "objective"), regularisation=real(vg, "regularisation"),
                       n_variables=whole(vg, "n_variables"), n_constraints=whole(vg, "n_constraints"),
                       stages=tuple(stages), primal_infeasibility=real(vg, "primal_infeasibility"),
                       linear_solver=text(vg, "linear_solver", "mumps"),
                       history={k: vector(d) for k, d in _members(hg).items()})


def _checks(f) -> dict:
    if "checks" not in f:  # files written before the checks
        return {}
    cg = member(f, "checks", h5py.Group)
    checks = _attrs_typed(cg, CHECKS_TYPES)
    missing = [k for k in CHECKS_REQUIRED if k not in checks]
    if checks and missing:
        raise Damaged(f"/checks lacks {', '.join(missing)}")
    return checks


def _warm_start(wg) -> dict:
    ws = {k: vector(d, kinds="f") for k, d in (_members(wg).items() if wg else ())}
    sizes = {k: len(ws[k]) for k in ("w", "lam_x", "scale") if k in ws}
    if len(set(sizes.values())) > 1:
        raise Damaged("the lists of /warm_start have different lengths ("
                      + ", ".join(f"{k} {n}" for k, n in sizes.items()) + ")")
    return ws


def _integrals(f) -> dict:
    if "integrals" not in f:  # files written before 0.2.0
        return {}
    return {k: {"net": number(d), "positive": real(d, "positive"), "negative": real(d, "negative"),
                "unit": text(d, "units", "-"), "description": text(d, "long_name", "").split(": ", 1)[-1]}
            for k, d in _members(member(f, "integrals", h5py.Group)).items()}


def _summaries(f, integrals: dict) -> tuple[LapSummary, ...]:
    if "summaries" not in f:  # files written before 1.3: the net integral of each integrated output
        return tuple(LapSummary(component="", name=f"{k}_integral", label=f"{k} over the lap", value=v["net"],
                                unit=v["unit"], channel=k, take="net", description=v["description"])
                     for k, v in integrals.items())
    return tuple(LapSummary(component=c, name=k, label=text(d, "label", k), value=number(d),
                            unit=text(d, "units", ""), channel=text(d, "channel", ""), take=text(d, "take", ""),
                            description=text(d, "long_name", ""), scale=real(d, "scale", 1.0))
                 for c, g in _members(member(f, "summaries", h5py.Group), h5py.Group).items()
                 for k, d in _members(g).items())


def _component_states(f) -> tuple[dict, ...]:
    if "component_states" not in f:  # files written before 1.3
        return ()
    return tuple({"name": k, **_attrs_typed(g, STATE_TYPES)}
                 for k, g in _members(member(f, "component_states", h5py.Group), h5py.Group).items())


LAW_TEXT = ("device", "control", "form", "unit", "held")
LAW_NUMBERS = ("follow_rms", "follow_max")
#: the largest drawing of a law a file may hold (values per axis)
LAW_POINTS = 1000


def _laws(f) -> tuple[dict, ...]:
    if "laws" not in f:  # files written before 1.4, or a run without laws
        return ()
    out = []
    for name, g in _members(member(f, "laws", h5py.Group), h5py.Group).items():
        rec = {k: text(g, k) for k in LAW_TEXT}
        rec.update({k: real(g, k) for k in LAW_NUMBERS})
        rec.update(weights=whole(g, "weights"), fixed=flag(g, "fixed"))
        for k in ("inputs", "axes"):
            names = parse_json(text(g, k), f"{g.name}@{k}")
            if not isinstance(names, list) or not all(isinstance(x, str) for x in names) or len(names) > 64:
                raise Damaged(f"{g.name}@{k} is not a list of signal names")
            rec[k] = names
        if len(rec["axes"]) > 2:
            raise Damaged(f"{g.name}@axes: a law is drawn over at most two signals")
        grids = [vector(member(g, f"grid_{i}")) for i in range(len(rec["axes"]))]
        if any(x.size > LAW_POINTS or not np.all(np.isfinite(x)) for x in grids):
            raise Damaged(f"{g.name}: a grid of more than {LAW_POINTS} values or not finite")
        values = member(g, "values")
        want = tuple(x.size for x in grids) or (1,)
        if values.shape != want or values.dtype.kind not in "iuf":
            raise Damaged(f"{values.name} is {_shape(values)}; its grids make it {want}")
        rec.update({f"grid_{i}": x for i, x in enumerate(grids)}, values=np.asarray(values[()], float))
        out.append(rec)
    return tuple(out)


def _value_sensitivities(f) -> tuple:
    if "value_sensitivities" not in f:
        return ()
    return tuple(ValueSensitivity(key=k, value=real(d, "value"), sensitivity=number(d), step=real(d, "step"),
                                  error=text(d, "error", ""), unit=text(d, "value_unit", ""))
                 for k, d in _members(member(f, "value_sensitivities", h5py.Group)).items())
