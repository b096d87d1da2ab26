"""Writing result files (docs/results-format.md): the layout, the two checksums, and the one
writer ``aerokit run``, ``Result.save`` and the sweeps use, through
:func:`aerokit.core.results.atomic.atomic_file` (a temporary file beside the target, moved into
place; an existing file is replaced only when asked). Reading is :mod:`.hdf5`, which shares the
checksums defined here. It imports the Result record for annotations only, so the record can
save itself.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import TYPE_CHECKING

import h5py
import numpy as np

from .atomic import atomic_file
from .hdf5_guard import Damaged, Inventory, read_attribute

if TYPE_CHECKING:
    from .record import Result

ENCODING_TYPE = "aerokit-result"
ENCODING_VERSION = "1.4"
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


def _names(f: h5py.File, inventory: Inventory | None) -> dict:
    """Every object of ``f`` by its name (h5py's: no leading ``/``, the root ``""``)."""
    if inventory is not None:
        return inventory.objects
    names = [""]
    f.visit(names.append)
    return {n: (f[n] if n else f) for n in names}


def _data_parts(val):
    """The bytes the data checksum takes of one dataset's content (``d[()]``), in order."""
    if isinstance(val, bytes):
        yield val
    elif isinstance(val, str):
        yield val.encode()
    elif (arr := np.asarray(val)).dtype == object:
        yield from (item if isinstance(item, bytes) else str(item).encode() for item in arr.reshape(-1))
    else:
        yield np.ascontiguousarray(arr).tobytes()


def _checksum(f: h5py.File, inventory: Inventory | None = None) -> str:
    """SHA-256 over every dataset, sorted by path: the path, then the data."""
    return _checksums(f, inventory)[0]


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


def _full_checksum(f: h5py.File, inventory: Inventory | None = None) -> str:
    """SHA-256 over the root and every group and dataset, sorted by path: the path, then every
    attribute (but the two checksums) sorted by name, then a dataset's data. With the ``inventory``
    of :func:`~.hdf5_guard.survey`, what the attributes read as is counted against its budget."""
    return _checksums(f, inventory)[1]


def _checksums(f: h5py.File, inventory: Inventory | None = None) -> tuple[str, str]:
    """(:func:`_checksum`, :func:`_full_checksum`) in one pass: each dataset is read once."""
    objects = _names(f, inventory)
    paths = {h5py.h5o.get_info(o.id).addr: "/" + n for n, o in objects.items()}
    value = ((lambda o, k: o.attrs[k]) if inventory is None
             else (lambda o, k: read_attribute(o, k, inventory.budget)))

    def ref_name(ref) -> str:
        try:
            return paths.get(h5py.h5o.get_info(h5py.h5r.dereference(ref, f.id)).addr, "?") if ref else ""
        except (KeyError, OSError, ValueError) as exc:
            raise Damaged(f"an object reference (of a dimension scale) points to no object ({exc})") from None

    data, full = hashlib.sha256(), hashlib.sha256()
    for n in sorted(objects):
        obj = objects[n]
        kind = b"D" if isinstance(obj, h5py.Dataset) else b"G"
        full.update(kind + _canonical("/" + n, ref_name))
        for key in sorted(obj.attrs):
            if n == "" and key in (FULL_SUM, DATA_SUM):
                continue
            full.update(_canonical(key, ref_name) + _canonical(value(obj, key), ref_name))
        if kind == b"D":
            val = obj[()]
            data.update(n.encode())
            for part in _data_parts(val):
                data.update(part)
            full.update(_canonical(val, ref_name))
    return data.hexdigest(), full.hexdigest()


def write_result(result: Result, path: str | Path, *, overwrite: bool = False) -> Path:
    """Write ``result`` to ``path`` atomically. Refuses to replace an existing file unless ``overwrite``."""
    path = Path(path)
    with atomic_file(path, overwrite=overwrite) as fh:  # h5py writes through this descriptor only
        with h5py.File(fh, "w", track_order=True) as f:
            _write(f, result)
            data_sum, full_sum = _checksums(f)
            f.attrs[DATA_SUM] = data_sum
            f.attrs[FULL_SUM] = full_sum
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
            per = f"s/{v.unit}" if v.unit and v.unit != "-" else "s per unit"
            d = _ds(sg2, v.key, v.sensitivity, per, f"d(lap time)/d({v.key})")
            d.attrs.update({"value": v.value, "step": v.step, "error": v.error, "value_unit": v.unit})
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
    if r.laws:  # (1.4) each control law, drawn over its most effective signals
        lg = f.create_group("laws", track_order=True)
        lg.attrs["long_name"] = "the control laws: family, inputs, the law drawn over its most effective signals"
        for x in r.laws:
            g = lg.create_group(f"{x['device']}.{x['control']}", track_order=True)
            g.attrs.update({k: (json.dumps(v) if isinstance(v, list) else v) for k, v in x.items()
                            if not isinstance(v, np.ndarray)})
            for k, v in x.items():
                if isinstance(v, np.ndarray):
                    _ds(g, k, v)
    wg = f.create_group("warm_start", track_order=True)
    for k, v in r.warm_start.items():
        if v is not None:
            _ds(wg, k, v)
