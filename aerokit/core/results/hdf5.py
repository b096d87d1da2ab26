"""Result files: one HDF5 file per run, layout documented in docs/results-format.md.

Files are written through :func:`aerokit.core.results.atomic.atomic_file` (an exclusively created
temporary file beside the target, moved into place), so a crash, Ctrl-C or SIGTERM never leaves
half a file where a result should be; an existing file is never overwritten unless asked. Two
SHA-256 checksums are stored at the root and checked on reading, so truncation, corruption or an
edit is reported as such: ``content-sha256`` over every dataset's bytes (format 1.0) and
``full-sha256`` over every group's and dataset's attributes and data (from format 1.1). Reading
uses h5py only: nothing in a file is ever executed or unpickled.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import h5py
import numpy as np

from .atomic import atomic_file
from ..contract.errors import ResultFileError
from .record import LapSummary, Parameter, Result, Series, SolverStats, SolveStage, TrackData, ValueSensitivity

ENCODING_TYPE = "aerokit-result"
ENCODING_VERSION = "1.3"
FULL_SUM = "full-sha256"  # attribute names of the two checksums (docs/results-format.md)
DATA_SUM = "content-sha256"
_STR = h5py.string_dtype("utf-8")


def _ds(group: h5py.Group, name: str, data, unit: str | None = None, long_name: str | None = None):
    arr = np.asarray(data)
    if arr.dtype.kind in "US" or arr.dtype == object:
        d = group.create_dataset(name, data=np.asarray(data, dtype=object), dtype=_STR)
    else:
        d = group.create_dataset(name, data=arr)
    if unit is not None:
        d.attrs["units"] = unit
    if long_name is not None:
        d.attrs["long_name"] = long_name
    return d


def _checksum(f: h5py.File) -> str:
    h = hashlib.sha256()
    names: list[str] = []
    f.visit(lambda n: names.append(n) if isinstance(f[n], h5py.Dataset) else None)
    for n in sorted(names):
        d = f[n]
        h.update(n.encode())
        val = d[()]
        if isinstance(val, bytes):
            h.update(val)
        elif isinstance(val, str):
            h.update(val.encode())
        else:
            arr = np.asarray(val)
            if arr.dtype == object:
                for item in arr.reshape(-1):
                    h.update(item if isinstance(item, bytes) else str(item).encode())
            else:
                h.update(np.ascontiguousarray(arr).tobytes())
    return h.hexdigest()


def _canonical(v, ref_name) -> bytes:
    """Bytes that stand for one attribute value or dataset content, the same whenever it is read;
    ``ref_name`` gives the path of the object an HDF5 reference points to."""
    if isinstance(v, h5py.Reference):  # dimension-scale bookkeeping: the object it points to
        return b"r" + _canonical(ref_name(v), ref_name)
    if isinstance(v, str):
        v = v.encode()
        return b"s%d:" % len(v) + v
    if isinstance(v, bytes):
        return b"b%d:" % len(v) + v
    arr = np.asarray(v)
    head = f"{arr.dtype.str}{arr.shape}".encode()
    if arr.dtype.names:
        return head + b"".join(_canonical(rec[n], ref_name) for rec in arr.reshape(-1) for n in arr.dtype.names)
    if arr.dtype == object:
        return head + b"".join(_canonical(x, ref_name) for x in arr.reshape(-1))
    return head + np.ascontiguousarray(arr).tobytes()


def _full_checksum(f: h5py.File) -> str:
    """SHA-256 over the root and every group and dataset, sorted by path: the path, then every
    attribute (but the two checksums) sorted by name, then a dataset's data."""
    names = [""]
    f.visit(names.append)
    objects = {n: (f[n] if n else f) for n in names}
    paths = {h5py.h5o.get_info(o.id).addr: "/" + n for n, o in objects.items()}

    def ref_name(ref) -> str:
        return paths.get(h5py.h5o.get_info(h5py.h5r.dereference(ref, f.id)).addr, "?") if ref else ""

    h = hashlib.sha256()
    for n in sorted(names):
        obj = objects[n]
        kind = b"D" if isinstance(obj, h5py.Dataset) else b"G"
        h.update(kind + _canonical("/" + n, ref_name))
        for key in sorted(obj.attrs):
            if n == "" and key in (FULL_SUM, DATA_SUM):
                continue
            h.update(_canonical(key, ref_name) + _canonical(obj.attrs[key], ref_name))
        if kind == b"D":
            h.update(_canonical(obj[()], ref_name))
    return h.hexdigest()


def write_result(result: Result, path: str | Path, *, overwrite: bool = False) -> Path:
    """Write ``result`` to ``path`` atomically. Refuses to replace an existing file unless ``overwrite``."""
    path = Path(path)
    with atomic_file(path, overwrite=overwrite) as fh:  # h5py writes through this descriptor only
        with h5py.File(fh, "w", track_order=True) as f:
            _write(f, result)
            f.attrs[DATA_SUM] = _checksum(f)
            f.attrs[FULL_SUM] = _full_checksum(f)
    return path


def _write(f: h5py.File, r: Result) -> None:
    a = f.attrs
    a["encoding-type"] = ENCODING_TYPE
    a["encoding-version"] = ENCODING_VERSION
    a["aerokit_version"] = r.aerokit_version
    a["created_utc"] = r.created_utc
    a["command"] = r.command
    a["config_source"] = r.config_source
    a["laptime_s"] = r.laptime
    a["success"] = bool(r.success)
    a["physically_valid"] = bool(r.valid)
    a["invalid_reason"] = r.invalid_reason
    _ds(f, "config_toml", r.config_text)
    pg = f.create_group("plugins", track_order=True)
    for key in ("name", "distribution", "version"):
        _ds(pg, key, [p[key] for p in r.plugins] or [""])
    cg = f.create_group("components", track_order=True)
    for key in ("kind", "name", "plugin"):
        _ds(cg, key, [c[key] for c in r.components] or [""])
    gg = f.create_group("grid", track_order=True)
    for k, v in r.grid.items():
        gg.attrs[k] = v
    # track
    tg = f.create_group("track", track_order=True)
    tg.attrs.update({"name": r.track.name, "origin": r.track.origin, "length": r.track.length})
    ts = _ds(tg, "s", r.track.s, "m", "distance along the centre line")
    ts.make_scale("s")
    for name, unit, long in (("x", "m", "centre-line x"), ("y", "m", "centre-line y"),
                             ("heading", "rad", "centre-line heading"), ("kappa", "1/m", "centre-line curvature"),
                             ("width_left", "m", "distance to the left edge"),
                             ("width_right", "m", "distance to the right edge")):
        d = _ds(tg, name, getattr(r.track, name), unit, long)
        d.dims[0].attach_scale(ts)
    _ds(tg, "sectors", np.asarray(r.track.sectors, float), "m", "sector boundaries")
    if r.track.three_dimensional:  # the road in 3-D (absent for a flat track)
        for name, unit, long in (("elevation", "m", "centre-line height above the track's datum (up +)"),
                                 ("slope", "rad", "road slope (uphill +)"),
                                 ("banking", "rad", "road banking (right edge lower +)")):
            d = _ds(tg, name, getattr(r.track, name), unit, long)
            d.dims[0].attach_scale(ts)
    # solution
    sg = f.create_group("solution", track_order=True)
    ss = _ds(sg, "s", r.s, "m", "distance along the centre line (collocation points)")
    ss.make_scale("s")
    dt = _ds(sg, "t", r.t, "s", "time")
    dt.dims[0].attach_scale(ss)
    for group, names in r.groups.items():
        g = sg.create_group(group, track_order=True)
        for name in names:
            ser = r.trajectory[name]
            d = _ds(g, name, ser.values, ser.unit, ser.description)
            d.dims[0].attach_scale(ss)
    mg = sg.create_group("mesh", track_order=True)
    ms = _ds(mg, "s", r.mesh["s"], "m", "mesh distances (closed: last = lap length)")
    ms.make_scale("s")
    units = {n: r.trajectory[n].unit for n in r.groups.get("states", ())}
    for name, val in r.mesh.items():
        if name != "s":
            d = _ds(mg, name, val, units.get(name, "-"), f"{name} at the mesh points")
            d.dims[0].attach_scale(ms)
    _ds(sg, "sector_times", np.asarray(r.sector_times, float), "s", "sector times")
    if r.interval_error is not None or r.refinement:  # (1.2) outside /solution/mesh, which 1.1 readers list
        rg = f.create_group("refinement", track_order=True)
        if r.interval_error is not None:
            _ds(rg, "error_estimate", np.asarray(r.interval_error, float), "-",
                "error estimate of each mesh interval (s[k] to s[k+1] of /solution/mesh/s): the re-integration "
                "defect, largest over the states, relative to each state's scale")
        if r.refinement:
            og = rg.create_group("rounds", track_order=True)
            og.attrs["long_name"] = "the solves of an adaptive mesh, in order"
            for key in r.refinement[0]:
                _ds(og, key, np.asarray([row[key] for row in r.refinement]))
    # parameters
    pg = f.create_group("parameters", track_order=True)
    for p in r.parameters:
        d = _ds(pg, p.name, p.value, p.unit, p.description)
        d.attrs.update({"optimised": p.optimise, "lower": p.lower, "upper": p.upper,
                        "sensitivity_s_per_unit": p.sensitivity})
    if r.value_sensitivities:
        sg2 = f.create_group("value_sensitivities", track_order=True)
        sg2.attrs["long_name"] = "d(objective)/d(value) at the optimum, s per unit of the config value"
        for v in r.value_sensitivities:
            d = _ds(sg2, v.key, v.sensitivity, "s per unit", f"d(lap time)/d({v.key})")
            d.attrs.update({"value": v.value, "step": v.step, "error": v.error})
    # solver
    vg = f.create_group("solver", track_order=True)
    st = r.solver
    vg.attrs.update({"return_status": st.return_status, "success": st.success, "iterations": st.iterations,
                     "wall_time_s": st.wall_time, "build_time_s": st.build_time, "solve_time_s": st.solve_time,
                     "objective": st.objective, "regularisation": st.regularisation,
                     "n_variables": st.n_variables, "n_constraints": st.n_constraints,
                     "primal_infeasibility": st.primal_infeasibility, "linear_solver": st.linear_solver})
    stg = vg.create_group("stages", track_order=True)
    for i, stage in enumerate(st.stages):
        g = stg.create_group(f"{i:02d}_{stage.name}", track_order=True)
        g.attrs.update({"name": stage.name, "return_status": stage.return_status, "success": stage.success,
                        "iterations": stage.iterations, "wall_time_s": stage.wall_time,
                        "objective": stage.objective, "function_time_s": stage.function_time,
                        "options_json": json.dumps(stage.options, sort_keys=True)})
    hg = vg.create_group("history", track_order=True)
    for k, v in st.history.items():
        _ds(hg, k, v)
    cg = f.create_group("checks", track_order=True)
    for k, v in r.checks.items():
        cg.attrs[k] = v
    if r.integrals:
        ig = f.create_group("integrals", track_order=True)
        ig.attrs["long_name"] = "time integrals over the lap of the outputs declared integrate (net)"
        for name, v in r.integrals.items():
            d = _ds(ig, name, v["net"], v["unit"], f"integral over the lap of {name}: {v.get('description', '')}")
            d.attrs.update({"positive": v["positive"], "negative": v["negative"]})
    if r.summaries:  # (1.3) what the components declared for the user, by component
        yg = f.create_group("summaries", track_order=True)
        yg.attrs["long_name"] = "the lap summaries the components declared, by component"
        for s in r.summaries:
            cg2 = yg[s.component] if s.component in yg else yg.create_group(s.component, track_order=True)
            d = _ds(cg2, s.name, s.value, s.unit, s.description)
            d.attrs.update({"label": s.label, "channel": s.channel, "take": s.take, "scale": s.scale})
    if r.component_states:  # (1.3) each state's closure and (end) bounds, and the key that set them
        xg = f.create_group("component_states", track_order=True)
        xg.attrs["long_name"] = "the component states: closure, start, bounds, end bounds and the key that set them"
        for x in r.component_states:
            xg.create_group(x["name"], track_order=True).attrs.update({k: v for k, v in x.items() if k != "name"})
    wg = f.create_group("warm_start", track_order=True)
    for k, v in r.warm_start.items():
        if v is not None:
            _ds(wg, k, v)


def _attr(obj, key, default=None):
    v = obj.attrs.get(key, default)
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.generic):
        return v.item()
    return v


def _text(d) -> str:
    v = d[()]
    return v.decode() if isinstance(v, bytes) else str(v)


def _strings(d) -> list[str]:
    return [x.decode() if isinstance(x, bytes) else str(x) for x in np.asarray(d[()]).reshape(-1)]


def read_result(path: str | Path) -> Result:
    """Read a result file; refuse foreign, newer or corrupted files with a clear message."""
    path = Path(path)
    if not path.is_file():
        raise ResultFileError(f"{path}: no such result file")
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise ResultFileError(f"{path}: not a readable HDF5 file (truncated or corrupted?): {exc}") from None
    with f:
        kind = _attr(f, "encoding-type")
        if kind != ENCODING_TYPE:
            raise ResultFileError(f"{path}: not an aerokit result (encoding-type {kind!r})")
        ver = str(_attr(f, "encoding-version", "?"))
        major = ver.split(".")[0]
        if major != ENCODING_VERSION.split(".")[0]:
            raise ResultFileError(f"{path}: result format version {ver} is not supported by this aerokit "
                                  f"(reads {ENCODING_VERSION.split('.')[0]}.x); upgrade aerokit")
        try:
            stored, full = _attr(f, DATA_SUM), _attr(f, FULL_SUM)
            if full is None and ver != "1.0":  # from 1.1 on every file has both
                raise ResultFileError(f"{path}: checksum {FULL_SUM} missing: the file is corrupted or was modified")
            if stored is None or _checksum(f) != stored or (full is not None and _full_checksum(f) != full):
                raise ResultFileError(f"{path}: checksum mismatch: the file is corrupted or was modified")
            return _read(f)
        except ResultFileError:
            raise
        except (KeyError, OSError, ValueError, TypeError) as exc:
            raise ResultFileError(f"{path}: damaged result file ({type(exc).__name__}: {exc})") from None


def _read(f: h5py.File) -> Result:
    names, dists, vers = (_strings(f["plugins"][k]) for k in ("name", "distribution", "version"))
    plugins = tuple({"name": n, "distribution": d, "version": v} for n, d, v in zip(names, dists, vers) if n)
    kinds, cnames, cplug = (_strings(f["components"][k]) for k in ("kind", "name", "plugin"))
    components = tuple({"kind": k, "name": n, "plugin": p} for k, n, p in zip(kinds, cnames, cplug) if k)
    tg = f["track"]
    track = TrackData(name=_attr(tg, "name"), origin=_attr(tg, "origin"), length=float(_attr(tg, "length")),
                      s=tg["s"][()], x=tg["x"][()], y=tg["y"][()], heading=tg["heading"][()], kappa=tg["kappa"][()],
                      width_left=tg["width_left"][()], width_right=tg["width_right"][()],
                      sectors=tuple(float(x) for x in tg["sectors"][()]),
                      **{k: tg[k][()] for k in ("elevation", "slope", "banking") if k in tg})
    sg = f["solution"]
    traj: dict[str, Series] = {}
    groups: dict[str, tuple[str, ...]] = {}
    for group in ("states", "controls", "algebraics", "outputs"):
        if group not in sg:
            continue
        g = sg[group]
        groups[group] = tuple(g.keys())
        for name in g:
            d = g[name]
            traj[name] = Series(values=d[()], unit=_attr(d, "units", "-"), description=_attr(d, "long_name", ""))
    mesh = {k: sg["mesh"][k][()] for k in sg["mesh"]}
    rg = f["refinement"] if "refinement" in f else {}
    interval_error = rg["error_estimate"][()] if "error_estimate" in rg else None
    refinement: tuple[dict, ...] = ()
    if "rounds" in rg:
        keys = list(rg["rounds"].keys())
        cols = {k: rg["rounds"][k][()] for k in keys}
        refinement = tuple({k: cols[k][i].item() for k in keys} for i in range(len(cols[keys[0]])))
    params = tuple(Parameter(name=k, value=float(d[()]), unit=_attr(d, "units", "-"), optimise=bool(_attr(d, "optimised")),
                             lower=float(_attr(d, "lower")), upper=float(_attr(d, "upper")),
                             description=_attr(d, "long_name", ""),
                             sensitivity=float(_attr(d, "sensitivity_s_per_unit", float("nan"))))
                   for k, d in f["parameters"].items())
    vg = f["solver"]
    stages = []
    for key in sorted(vg["stages"]):
        g = vg["stages"][key]
        stages.append(SolveStage(name=_attr(g, "name"), return_status=_attr(g, "return_status"),
                                 success=bool(_attr(g, "success")), iterations=int(_attr(g, "iterations")),
                                 wall_time=float(_attr(g, "wall_time_s")), objective=float(_attr(g, "objective")),
                                 function_time=float(_attr(g, "function_time_s", 0.0)),
                                 options=json.loads(_attr(g, "options_json", "{}"))))
    stats = SolverStats(return_status=_attr(vg, "return_status"), success=bool(_attr(vg, "success")),
                        iterations=int(_attr(vg, "iterations")), wall_time=float(_attr(vg, "wall_time_s")),
                        build_time=float(_attr(vg, "build_time_s")), solve_time=float(_attr(vg, "solve_time_s")),
                        objective=float(_attr(vg, "objective")), regularisation=float(_attr(vg, "regularisation")),
                        n_variables=int(_attr(vg, "n_variables")), n_constraints=int(_attr(vg, "n_constraints")),
                        stages=tuple(stages), primal_infeasibility=float(_attr(vg, "primal_infeasibility")),
                        linear_solver=_attr(vg, "linear_solver", "mumps"),
                        history={k: vg["history"][k][()] for k in vg["history"]})
    grid = {k: _attr(f["grid"], k) for k in f["grid"].attrs}
    integrals = _integrals(f)
    return Result(config_text=_text(f["config_toml"]), config_source=_attr(f, "config_source", ""),
                  created_utc=_attr(f, "created_utc", ""), aerokit_version=_attr(f, "aerokit_version", ""),
                  command=_attr(f, "command", ""), plugins=plugins, components=components, grid=grid,
                  laptime=float(_attr(f, "laptime_s")), sector_times=tuple(float(x) for x in sg["sector_times"][()]),
                  parameters=params, solver=stats, track=track, s=sg["s"][()], t=sg["t"][()], trajectory=traj,
                  groups=groups, mesh=mesh,
                  warm_start={k: f["warm_start"][k][()] for k in f["warm_start"]} if "warm_start" in f else {},
                  checks={k: _attr(f["checks"], k) for k in f["checks"].attrs} if "checks" in f else {},
                  value_sensitivities=_value_sensitivities(f),
                  valid=bool(_attr(f, "physically_valid", True)), invalid_reason=_attr(f, "invalid_reason", ""),
                  interval_error=interval_error, refinement=refinement, integrals=integrals,
                  summaries=_summaries(f, integrals), component_states=_component_states(f))


def _integrals(f: h5py.File) -> dict:
    if "integrals" not in f:  # files written before 0.2.0
        return {}
    return {k: {"net": float(d[()]), "positive": float(_attr(d, "positive")), "negative": float(_attr(d, "negative")),
                "unit": _attr(d, "units", "-"),
                "description": str(_attr(d, "long_name", "")).split(": ", 1)[-1]}
            for k, d in f["integrals"].items()}


def _summaries(f: h5py.File, integrals: dict) -> tuple[LapSummary, ...]:
    if "summaries" not in f:  # files written before 1.3: the net integral of each integrated output
        return tuple(LapSummary(component="", name=f"{k}_integral", label=f"{k} over the lap", value=v["net"],
                                unit=v["unit"], channel=k, take="net", description=v["description"])
                     for k, v in integrals.items())
    return tuple(LapSummary(component=c, name=k, label=str(_attr(d, "label", k)), value=float(d[()]),
                            unit=str(_attr(d, "units", "")), channel=str(_attr(d, "channel", "")),
                            take=str(_attr(d, "take", "")), description=str(_attr(d, "long_name", "")),
                            scale=float(_attr(d, "scale", 1.0)))
                 for c, g in f["summaries"].items() for k, d in g.items())


def _component_states(f: h5py.File) -> tuple[dict, ...]:
    if "component_states" not in f:  # files written before 1.3
        return ()
    return tuple({"name": k, **{a: _attr(g, a) for a in g.attrs}} for k, g in f["component_states"].items())


def _value_sensitivities(f: h5py.File) -> tuple:
    if "value_sensitivities" not in f:
        return ()
    return tuple(ValueSensitivity(key=k, value=float(_attr(d, "value")), sensitivity=float(d[()]),
                                  step=float(_attr(d, "step")), error=str(_attr(d, "error", "")))
                 for k, d in f["value_sensitivities"].items())
