"""Parameter sweeps: a grid of config values x configurations x tracks, solved in parallel.

A sweep file names base configurations, optional tracks, and values for any config key path
(``vehicle.mass``, ``powertrain.brake_balance``, ``devices.rear_wing.angle``, a device bound
such as ``devices.rear_wing.angle.max``). Every point becomes a self-contained TOML file (the
resolved base configuration with the point's values), solved by :func:`solve_point` on a Dask
cluster (a ``LocalCluster`` by default) or one after another in this process. Each point writes
its own HDF5 result; the client keeps one CSV index of inputs, status and lap time, rewritten
atomically after every point, so an interrupted sweep resumes where it stopped.

Warm start: each point starts from the nearest solved point of its (configuration, track)
group (primal and dual values); a group's first points start cold.
"""

from __future__ import annotations

import csv
import hashlib
import io
import itertools
import json
import math
import os
import time
import tomllib
import traceback
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

import attrs

from ..results.atomic import claim_output, ensure_folder, write_text
from ..config.load import load_config, set_key
from ..contract.errors import AerokitError, ConfigError, SolveFailed, SolverStartFailed
from ..config.tomlwrite import dumps

INDEX_NAME = "index.csv"
SWEEP_KEYS = ("config", "configs", "tracks", "parameters", "output", "warm_start", "warm_mu_init")
WARM_MU_INIT = 1e-4  # barrier start of a warm-started point (docs/sweeps.md: measured against 1e-6 and 1e-5)
FIXED_COLUMNS = ("point", "config", "track")
RESULT_COLUMNS = ("status", "laptime_s", "iterations", "wall_s", "build_s", "warm_started_from", "result", "error")


class SweepError(ConfigError):
    """The sweep file is invalid (exit code 2)."""

    def __init__(self, problems, source=None):
        super().__init__(problems, source)
        n = len(self.problems)
        lines = "\n".join(f"  - {p}" for p in self.problems)
        self.args = (f"invalid sweep file {source or ''} ({n} problem{'s' if n != 1 else ''}):\n{lines}",)


@attrs.frozen(kw_only=True)
class SweepSpec:
    source: Path
    configs: tuple[Path, ...]
    tracks: tuple[str, ...]  # empty: each configuration's own track
    parameters: tuple[tuple[str, tuple], ...]  # (key path, values), in file order
    output: Path
    warm_start: bool = True
    warm_mu_init: float = WARM_MU_INIT

    @property
    def keys(self) -> tuple[str, ...]:
        return tuple(k for k, _ in self.parameters)


@attrs.frozen(kw_only=True)
class SweepPoint:
    id: str
    config: Path  # base configuration
    track: str | None
    values: tuple[tuple[str, object], ...]
    toml: Path  # the point's own resolved configuration
    result: Path
    group: str  # points of one group share a warm start

    def row(self) -> dict:
        return {"point": self.id, "config": str(self.config), "track": self.track or "",
                **{k: v for k, v in self.values}}


def load_sweep(path: str | Path) -> SweepSpec:
    """Read and check a sweep file; every problem names the file and the field."""
    path = Path(path)
    src = str(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise SweepError(f"{src}: file not found", source=src) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SweepError(f"{src}: cannot read: {exc}", source=src) from None
    except tomllib.TOMLDecodeError as exc:
        raise SweepError(f"{src}: not valid TOML: {exc}", source=src) from None
    problems = []
    for key in data:
        if key not in SWEEP_KEYS:
            problems.append(f"{key}: unknown key; allowed: {', '.join(SWEEP_KEYS)}")
    raw = data.get("configs", data.get("config"))
    if "config" in data and "configs" in data:
        problems.append("config, configs: give one of them")
    if isinstance(raw, str):
        raw = [raw]
    configs: list[Path] = []
    if not isinstance(raw, list) or not raw or not all(isinstance(c, str) for c in raw):
        problems.append("configs: the base configuration file(s), e.g. config = \"configs/quickstart.toml\" "
                        "or configs = [\"c1.toml\", \"c4.toml\"] (paths relative to this file)")
    else:
        for c in raw:
            p = (path.parent / c).resolve()
            if not p.is_file():
                problems.append(f"configs: {c}: file not found (looked at {p})")
            configs.append(p)
    tracks = data.get("tracks", [])
    if not isinstance(tracks, list) or not all(isinstance(t, str) and t for t in tracks):
        problems.append("tracks: a list of track names or CSV paths, e.g. tracks = [\"quickstart\", \"Monza\"]")
        tracks = []
    tracks = [str((path.parent / t).resolve()) if t.lower().endswith(".csv") else t for t in tracks]
    params = data.get("parameters", {})
    items: list[tuple[str, tuple]] = []
    if not isinstance(params, Mapping):
        problems.append("parameters: a table of key path = [values], e.g. \"vehicle.mass\" = [1500.0, 1600.0]")
        params = {}
    for key, vals in params.items():
        where = f"parameters.\"{key}\""
        parts = key.split("+")
        bad = _key_problem(parts)
        if bad:
            problems.append(f"{where}: {bad}")
            continue
        if not isinstance(vals, list) or not vals:
            problems.append(f"{where}: a non-empty list of values")
            continue
        if len(parts) > 1 and not all(isinstance(v, list) and len(v) == len(parts) for v in vals):
            problems.append(f"{where}: keys joined by '+' move together: each value is a list of {len(parts)} "
                            f"(one per key), e.g. [[1565.0, 1375.0], [1665.0, 1475.0]] for "
                            "vehicle.mass+vehicle.sprung_mass")
            continue
        if len(set(map(_canonical, vals))) != len(vals):
            problems.append(f"{where}: values repeat")
            continue
        items.append((key, tuple(vals)))
    if not items and not tracks and len(configs) < 2:
        problems.append("parameters: nothing to sweep; give parameter values, tracks, or several configs")
    out = data.get("output", f"results/sweep-{path.stem}")
    if not isinstance(out, str) or not out:
        problems.append("output: the folder for the point results and the index (relative to this file)")
        out = f"results/sweep-{path.stem}"
    warm = data.get("warm_start", True)
    if not isinstance(warm, bool):
        problems.append("warm_start: true or false")
        warm = True
    mu = data.get("warm_mu_init", WARM_MU_INIT)
    if isinstance(mu, bool) or not isinstance(mu, (int, float)) or not 0 < mu < 1:
        problems.append(f"warm_mu_init: a barrier parameter between 0 and 1, e.g. 1e-4 (got {mu!r})")
        mu = WARM_MU_INIT
    if problems:
        raise SweepError([f"{src}: {p}" for p in problems], source=src)
    return SweepSpec(source=path.resolve(), configs=tuple(configs), tracks=tuple(tracks), parameters=tuple(items),
                     output=(path.parent / out).resolve(), warm_start=warm, warm_mu_init=float(mu))


def _key_problem(parts: Sequence[str]) -> str | None:
    """What is wrong with the key paths of one sweep axis (several when joined by '+'), or None."""
    for key in parts:
        if not key or not all(part.isidentifier() for part in key.split(".")):
            return "a key path of identifiers separated by dots, e.g. vehicle.mass (or several joined by '+')"
        if key.split(".")[0] not in ("vehicle", "tyre", "powertrain", "devices", "grid", "solver", "track", "aero"):
            return ("the first part must be a config section: vehicle, tyre, powertrain, devices, grid, solver, "
                    "track or aero")
        if key.startswith("devices.") and len(key.split(".")) < 3:
            return "name the device and its key, e.g. devices.rear_wing.angle"
    if len(set(parts)) != len(parts):
        return "a key appears twice"
    return None


def _canonical(v) -> str:
    return json.dumps(v, sort_keys=True)


def expand(spec: SweepSpec, registry) -> list[SweepPoint]:
    """Every point of the sweep with its own configuration file written (base configs checked first)."""
    bases = {c: load_config(c, registry) for c in spec.configs}  # ConfigError names the base file
    points_dir = spec.output / "points"
    ensure_folder(points_dir)
    tracks: Sequence[str | None] = spec.tracks or (None,)
    combos = list(itertools.product(*[vals for _, vals in spec.parameters])) or [()]
    points = []
    for cpath, track in itertools.product(spec.configs, tracks):
        base = bases[cpath]
        group = hashlib.sha1(_canonical([str(cpath), track]).encode()).hexdigest()[:8]
        for combo in combos:
            values = tuple(zip(spec.keys, combo))
            ident = "p" + hashlib.sha1(_canonical([str(cpath), track, [[k, v] for k, v in values]]).encode()).hexdigest()[:10]
            data = json.loads(json.dumps(base.data))  # a deep copy of plain data
            solver = data.setdefault("solver", {})
            if spec.warm_start and isinstance(solver, dict):
                solver.setdefault("warm_mu_init", spec.warm_mu_init)  # a value the configuration sets wins
            if track is not None:
                data["track"] = {"path": track} if track.lower().endswith(".csv") else {"name": track}
            for k, v in values:
                try:
                    for sub, sv in zip(k.split("+"), v) if "+" in k else [(k, v)]:
                        set_key(data, sub, sv)
                except KeyError as exc:
                    raise SweepError(f"{spec.source}: parameters.\"{k}\": {exc.args[0]} (base {cpath})",
                                     source=str(spec.source)) from None
            toml_path = points_dir / f"{ident}.toml"
            head = [f"# point {ident} of the sweep {spec.source}", f"# base configuration: {cpath}"]
            head += [f"# track: {track}"] if track else []
            head += [f"# {k} = {_canonical(v)}" for k, v in values]
            write_text(toml_path, "\n".join(head) + "\n\n" + dumps(data), overwrite=True)
            points.append(SweepPoint(id=ident, config=cpath, track=track, values=values, toml=toml_path,
                                     result=points_dir / f"{ident}.h5", group=group))
    return points


def _worker_cache():
    """The FunctionCache of the Dask worker running this task (made on first use)."""
    from dask.distributed import get_worker

    from ..ocp.structured import FunctionCache

    worker = get_worker()
    cache = getattr(worker, "aerokit_function_cache", None)
    if cache is None:
        cache = FunctionCache()
        worker.aerokit_function_cache = cache
    return cache


def solve_point(task: Mapping, seed: Mapping | None = None, cache=None) -> dict:
    """Solve one point (in a Dask worker or in this process); never raises, returns its index row.

    ``task``: {"id", "toml", "result", "disabled"}, optionally "hsl_library" and "ipopt_log"
    (from the client's command line: a point's configuration can set neither; without
    "hsl_library" the worker's own $AEROKIT_HSL_LIBRARY applies); ``seed``: the row of the solved
    point to warm-start from (if it converged); ``cache``: a FunctionCache shared by the points
    solved in this process (in a Dask worker: the worker's own), so points that differ only in
    bounds reuse the built NLP functions.
    """
    from ..results.hdf5 import read_result, write_result
    from ..config.ipopt_options import LocalOptions
    from ..host.plugins import make_plugin_manager
    from .run import run

    t0 = time.perf_counter()
    row = {"status": "failed", "laptime_s": math.nan, "iterations": "", "wall_s": math.nan, "build_s": math.nan,
           "warm_started_from": "", "result": "", "error": ""}
    try:
        if cache is None and task.get("in_worker"):
            cache = _worker_cache()
        plugins = make_plugin_manager(disabled=task.get("disabled", ()))
        local = LocalOptions.create(hsl_library=task.get("hsl_library"), ipopt_log=task.get("ipopt_log"),
                                    environ=os.environ)
        cfg = load_config(task["toml"], plugins.registry)
        init = None
        if seed is not None and seed.get("status") == "ok" and seed.get("result"):
            init = read_result(seed["result"])
            row["warm_started_from"] = seed["point"]
        command = f"aerokit sweep (point {task['id']})"
        try:
            try:
                res = run(cfg, plugins, command=command, init=init, cache=cache, local=local)
            except AerokitError as exc:
                if init is None or isinstance(exc, (SolveFailed, SolverStartFailed)):
                    raise
                row["warm_started_from"] = ""  # the seed does not fit this point: start cold
                res = run(cfg, plugins, command=command, cache=cache, local=local)
            row["status"] = "ok"
        except SolveFailed as exc:
            if exc.result is None:
                raise
            res = exc.result
            row["status"] = "invalid" if res.solver.success else "not_converged"
            row["error"] = str(exc)
        write_result(res, task["result"], overwrite=True)
        row.update(laptime_s=res.laptime, iterations=res.solver.iterations, build_s=res.solver.build_time,
                   result=str(task["result"]))
    except AerokitError as exc:
        row["error"] = str(exc)
    except Exception as exc:  # a point must never stop the sweep: record what happened
        row["error"] = f"{type(exc).__name__}: {exc} ({traceback.extract_tb(exc.__traceback__)[-1].filename})"
    row["wall_s"] = time.perf_counter() - t0
    row["point"] = task["id"]
    return row


# --- the index ---------------------------------------------------------------------------------------------

def read_index(path: str | Path) -> list[dict]:
    """Rows of a sweep index (CSV); numbers parsed. Raises ResultFileError if it is not one."""
    from ..contract.errors import ResultFileError

    path = Path(path)
    if path.is_dir():
        path = path / INDEX_NAME
    try:
        with path.open(newline="", encoding="utf-8") as fh:
            rows = list(csv.DictReader(fh))
    except FileNotFoundError:
        raise ResultFileError(f"{path}: no sweep index here") from None
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise ResultFileError(f"{path}: cannot read the sweep index: {exc}") from None
    if rows and not {"point", "status", "laptime_s"} <= set(rows[0]):
        raise ResultFileError(f"{path}: not an aerokit sweep index (needs the columns point, status, laptime_s)")
    return [{k: _parse(v) for k, v in r.items()} for r in rows]


def index_keys(rows: Sequence[Mapping]) -> list[str]:
    """The swept key paths of an index (its columns between the fixed ones and the results)."""
    if not rows:
        return []
    return [k for k in rows[0] if k not in FIXED_COLUMNS and k not in RESULT_COLUMNS]


def _parse(v: str):
    if v is None or v == "":
        return v
    try:
        return json.loads(v)
    except (json.JSONDecodeError, ValueError):
        return v


def _cell(v) -> str:
    if isinstance(v, str):
        return v
    if isinstance(v, float) and math.isnan(v):
        return ""
    return json.dumps(v)


def write_index(path: Path, keys: Sequence[str], rows: Sequence[Mapping]) -> None:
    cols = [*FIXED_COLUMNS, *keys, *RESULT_COLUMNS]
    buf = io.StringIO(newline="")
    w = csv.DictWriter(buf, fieldnames=cols, extrasaction="ignore")
    w.writeheader()
    for r in rows:
        w.writerow({c: _cell(r.get(c, "")) for c in cols})
    write_text(path, buf.getvalue(), overwrite=True)


# --- running -----------------------------------------------------------------------------------------------

@attrs.frozen(kw_only=True)
class SweepOutcome:
    index: Path
    rows: tuple[dict, ...]
    skipped: int  # points already done by an earlier run
    wall_time: float


def _done(prev: Mapping | None, point: SweepPoint) -> bool:
    return (prev is not None and prev.get("status") in ("ok", "not_converged", "invalid")
            and Path(point.result).exists())


def run_sweep(spec: SweepSpec, registry, *, scheduler: str | None = None, workers: int = 2, serial: bool = False,
              disabled: Sequence[str] = (), on_start: Callable[[int, int], None] | None = None,
              on_point: Callable[[dict], None] | None = None, hsl_library: str | Path | None = None,
              ipopt_logs: bool = False) -> SweepOutcome:
    """Solve every point not done yet; returns the index rows in point order.

    ``hsl_library`` (else each worker's $AEROKIT_HSL_LIBRARY) and ``ipopt_logs`` (IPOPT's log of
    each point beside its result, points/<id>.ipopt.log) travel with the tasks, never in the
    points' configurations. The index is claimed (:func:`claim_output`) before anything is written or solved, so an
    unwritable output folder, or a second sweep into the same folder, is refused at the start."""
    with claim_output(spec.output / INDEX_NAME, overwrite=True):
        return _run_sweep(spec, registry, scheduler=scheduler, workers=workers, serial=serial,
                          disabled=disabled, on_start=on_start, on_point=on_point,
                          hsl_library=hsl_library, ipopt_logs=ipopt_logs)


def _run_sweep(spec: SweepSpec, registry, *, scheduler, workers, serial, disabled, on_start,
               on_point, hsl_library, ipopt_logs) -> SweepOutcome:
    t0 = time.perf_counter()
    points = expand(spec, registry)
    index = spec.output / INDEX_NAME
    previous = {}
    if index.exists():
        try:
            previous = {r["point"]: r for r in read_index(index)}
        except AerokitError:
            previous = {}
    rows: dict[str, dict] = {}
    for p in points:
        prev = previous.get(p.id)
        rows[p.id] = {**prev, **p.row()} if _done(prev, p) else {**p.row(), "status": "pending"}
    todo = [p for p in points if rows[p.id]["status"] == "pending"]
    skipped = len(points) - len(todo)

    def ordered():
        return [rows[p.id] for p in points]

    write_index(index, spec.keys, ordered())
    if on_start:
        on_start(len(todo), skipped)

    def task(p: SweepPoint) -> dict:
        out = {"id": p.id, "toml": str(p.toml), "result": str(p.result), "disabled": tuple(disabled)}
        if hsl_library is not None:
            out["hsl_library"] = str(hsl_library)
        if ipopt_logs:
            out["ipopt_log"] = str(p.result.with_suffix(".ipopt.log"))
        return out

    def finish(p: SweepPoint, row: dict) -> None:
        rows[p.id] = {**p.row(), **row}
        write_index(index, spec.keys, ordered())
        if on_point:
            on_point(rows[p.id])

    planner = _Planner(spec, points, rows)
    if serial:
        from ..ocp.structured import FunctionCache

        cache = FunctionCache()
        while (nxt := planner.next()) is not None:
            p, seed = nxt
            finish(p, solve_point(task(p), seed, cache))
            planner.done(p)
    elif todo:  # nothing to solve: no cluster to start or reach
        _run_dask(planner, task, finish, scheduler=scheduler, workers=workers)
    return SweepOutcome(index=index, rows=tuple(ordered()), skipped=skipped, wall_time=time.perf_counter() - t0)


class _Planner:
    """Which pending point to solve next, and from which solved point.

    Warm start from the nearest solved point of the same (configuration, track) group, the
    distance being the swept values' differences over each value's range; a group with no solved
    point starts cold (a second cold start only when a worker would otherwise wait), from the
    point farthest from those already running.
    """

    def __init__(self, spec: SweepSpec, points: Sequence[SweepPoint], rows: dict[str, dict]):
        self.warm = spec.warm_start
        self.rows = rows
        self.points = list(points)
        self.pending = [p for p in points if rows[p.id]["status"] == "pending"]
        self.running: list[SweepPoint] = []
        self.spans = {}  # per axis: the range of each component (keys joined by '+' have several)
        for key, vals in spec.parameters:
            cols = list(zip(*vals)) if "+" in key else [vals]
            spans = []
            for col in cols:
                nums = [v for v in col if isinstance(v, (int, float)) and not isinstance(v, bool)]
                spans.append((max(nums) - min(nums)) if len(nums) == len(col) and len(nums) > 1 else None)
            self.spans[key] = spans

    def distance(self, a: SweepPoint, b: SweepPoint) -> float:
        if a.group != b.group:
            return math.inf
        out = 0.0
        for (key, va), (_, vb) in zip(a.values, b.values):
            pairs = list(zip(va, vb)) if "+" in key else [(va, vb)]
            parts = [abs(x - y) / span if span else float(_canonical(x) != _canonical(y))
                     for span, (x, y) in zip(self.spans.get(key, [None]), pairs)]
            out += sum(parts) / len(parts)  # an axis counts once, however many keys move along it
        return out

    def next(self) -> tuple[SweepPoint, dict | None] | None:
        if not self.pending:
            return None
        choice, seed = self.pending[0], None
        if self.warm:
            solved = [p for p in self.points if self.rows[p.id].get("status") == "ok"]
            best = (math.inf, None, None)
            for p in self.pending:
                for q in solved:
                    dist = self.distance(p, q)
                    if dist < best[0]:
                        best = (dist, p, q)
            if best[1] is not None:
                choice, seed = best[1], dict(self.rows[best[2].id])
            else:  # cold: the pending point farthest from the running ones of its group
                choice = max(self.pending, key=lambda p: min((self.distance(p, r) for r in self.running),
                                                             default=math.inf))
        self.pending.remove(choice)
        self.running.append(choice)
        return choice, seed

    def done(self, p: SweepPoint) -> None:
        self.running.remove(p)


def _run_dask(planner: _Planner, task, finish, *, scheduler, workers) -> None:
    import logging

    from dask.distributed import Client, LocalCluster, as_completed

    cluster = None
    if scheduler is None:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0",
                               silence_logs=logging.ERROR)
        client = Client(cluster)
    else:
        try:
            client = Client(scheduler, timeout=5)
        except (OSError, TimeoutError) as exc:
            raise AerokitError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
    in_flight = {}
    try:
        capacity = max(sum(client.nthreads().values()), 1)
        queue = as_completed()

        def submit_next() -> bool:
            nxt = planner.next()
            if nxt is None:
                return False
            p, seed = nxt
            f = client.submit(solve_point, {**task(p), "in_worker": True}, seed, pure=False, key=f"aerokit-point-{p.id}-{time.time_ns()}")
            in_flight[f] = p
            queue.add(f)
            return True

        while len(in_flight) < capacity and submit_next():
            pass
        for f in queue:
            p = in_flight.pop(f)
            try:
                row = f.result()
            except Exception as exc:  # the worker died (e.g. out of memory): record, carry on
                row = {"status": "failed", "error": f"{type(exc).__name__}: {exc}", "point": p.id}
            planner.done(p)
            finish(p, row)
            while len(in_flight) < capacity and submit_next():
                pass
    finally:
        for f in in_flight:
            f.cancel()
        client.close()
        if cluster is not None:
            cluster.close()
