"""Solving a sweep: every point not done yet, on a Dask cluster (a ``LocalCluster`` by default)
or one after another in this process, each writing its own HDF5 result; the client keeps the
index (:mod:`aerokit.core.results.sweep_index`).

Warm start: each point starts from the nearest solved point of its (configuration, track)
group (primal and dual values; :class:`~.planner.Planner`); a group's first points start cold.
"""


from __future__ import annotations

import logging
import math
import os
import stat
import time
import traceback
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

import attrs

from ...config.ipopt_options import LocalOptions
from ...config.load import load_config
from ...contract.errors import AerokitError, SolveFailed, SolverStartFailed, import_optional
from ...host.plugins import make_plugin_manager
from ...ocp.structured import FunctionCache
from ...results.atomic import claim_output
from ...results.hdf5 import read_result, write_result
from ...results.sweep_index import INDEX_NAME, claim_index, result_cell, write_index
from ...solve.ipopt import IpoptLog
from ..run import run
from .planner import Planner
from .spec import SweepPoint, SweepSpec, expand, write_points



def require_dask() -> None:
    """Raise MissingPart (exit code 2), naming the extra to install, when Dask's ``distributed``
    is not installed: a sweep without ``serial`` needs it."""
    import_optional("distributed", "sweep", "a sweep on a Dask cluster",
                    alternative="or solve the points one after another in this process with --serial")


def _worker_cache():
    """The FunctionCache of the Dask worker running this task (made on first use)."""
    from dask.distributed import get_worker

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
    bounds reuse the built NLP functions. IPOPT's log is created afresh (never through a link)
    when the point is solved; a log IPOPT could not write is a warning in the row's error.
    """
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
        log = None
        if task.get("ipopt_log"):
            log = IpoptLog.create(task["ipopt_log"])
            local = log.options(local)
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
        lost = log.lost() if log is not None else None
        if lost:
            row["error"] = "; ".join(e for e in (row["error"], f"warning: {lost}") if e)
    except AerokitError as exc:
        row["error"] = str(exc)
    except Exception as exc:  # a point must never stop the sweep: record what happened
        row["error"] = f"{type(exc).__name__}: {exc} ({traceback.extract_tb(exc.__traceback__)[-1].filename})"
    row["wall_s"] = time.perf_counter() - t0
    row["point"] = task["id"]
    return row


# --- running -----------------------------------------------------------------------------------------------

@attrs.frozen(kw_only=True)
class SweepOutcome:
    index: Path
    rows: tuple[dict, ...]
    skipped: int  # points already done by an earlier run
    wall_time: float


def _done(prev: Mapping | None, point: SweepPoint) -> bool:
    """Whether the earlier row ``prev`` says ``point`` is solved and its own result file is there (a
    regular file: a symbolic link planted in its place is not a result, the point is solved again)."""
    if prev is None or prev.get("status") not in ("ok", "not_converged", "invalid"):
        return False
    try:
        return stat.S_ISREG(os.lstat(point.result).st_mode)
    except OSError:
        return False


def run_sweep(spec: SweepSpec, registry, *, scheduler: str | None = None, workers: int = 2, serial: bool = False,
              disabled: Sequence[str] = (), on_start: Callable[[int, int], None] | None = None,
              on_point: Callable[[dict], None] | None = None, hsl_library: str | Path | None = None,
              ipopt_logs: bool = False) -> SweepOutcome:
    """Solve every point not done yet; returns the index rows in point order.

    ``hsl_library`` (else each worker's $AEROKIT_HSL_LIBRARY) and ``ipopt_logs`` (IPOPT's log of
    each point beside its result, points/<id>.ipopt.log) travel with the tasks, never in the
    points' configurations. The index is claimed (:func:`claim_output`) before anything is written or solved, so an
    unwritable output folder, or a second sweep into the same folder, is refused at the start; an
    index.csv there that this sweep file did not write is never replaced (:func:`claim_index`).
    A row's result file is always the point's own (OUTPUT/points/<id>.h5), never the path an
    earlier index names. Without ``serial``, Dask's ``distributed`` must be installed (``aerokit[sweep]``)."""
    if not serial:
        require_dask()
    with claim_output(spec.output / INDEX_NAME, overwrite=True):
        return _run_sweep(spec, registry, scheduler=scheduler, workers=workers, serial=serial,
                          disabled=disabled, on_start=on_start, on_point=on_point,
                          hsl_library=hsl_library, ipopt_logs=ipopt_logs)


def _run_sweep(spec: SweepSpec, registry, *, scheduler, workers, serial, disabled, on_start,
               on_point, hsl_library, ipopt_logs) -> SweepOutcome:
    t0 = time.perf_counter()
    points = expand(spec, registry, write=False)
    index = spec.output / INDEX_NAME
    previous = {str(r["point"]): r for r in claim_index(index, spec.source, {p.id for p in points})}
    write_points(spec, points)
    by_id = {p.id: p for p in points}
    rows: dict[str, dict] = {}
    for p in points:
        prev = previous.get(p.id)
        rows[p.id] = ({**prev, **p.row(), "result": result_cell(spec.output, p.result)} if _done(prev, p)
                      else {**p.row(), "status": "pending"})
    todo = [p for p in points if rows[p.id]["status"] == "pending"]
    skipped = len(points) - len(todo)

    def ordered():
        return [rows[p.id] for p in points]

    write_index(index, spec.keys, ordered(), sweep=spec.source)
    if on_start:
        on_start(len(todo), skipped)

    def task(p: SweepPoint) -> dict:
        out = {"id": p.id, "toml": str(p.toml), "result": str(p.result), "disabled": tuple(disabled)}
        if hsl_library is not None:
            out["hsl_library"] = str(hsl_library)
        if ipopt_logs:
            out["ipopt_log"] = str(p.result.with_suffix(".ipopt.log"))
        return out

    def seed_of(seed: dict | None) -> dict | None:  # the seed point's own result file, not the index's
        if seed is None or seed.get("point") not in by_id:
            return None
        return {**seed, "result": str(by_id[seed["point"]].result)}

    def finish(p: SweepPoint, row: dict) -> None:
        rows[p.id] = {**p.row(), **row, "result": result_cell(spec.output, p.result) if row.get("result") else ""}
        write_index(index, spec.keys, ordered(), sweep=spec.source)
        if on_point:
            on_point(rows[p.id])

    planner = Planner(spec, points, rows)
    if serial:
        cache = FunctionCache()
        while (nxt := planner.next()) is not None:
            p, seed = nxt
            finish(p, solve_point(task(p), seed_of(seed), cache))
            planner.done(p)
    elif todo:  # nothing to solve: no cluster to start or reach
        _run_dask(planner, task, seed_of, finish, scheduler=scheduler, workers=workers)
    return SweepOutcome(index=index, rows=tuple(ordered()), skipped=skipped, wall_time=time.perf_counter() - t0)


def _run_dask(planner: Planner, task, seed_of, finish, *, scheduler, workers) -> None:
    from dask.distributed import Client, LocalCluster, as_completed

    cluster = None
    if scheduler is None:
        from distributed.deploy.spec import SpecCluster

        before = set(SpecCluster._instances)
        try:
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0",
                                   silence_logs=logging.ERROR)
            client = Client(cluster)
        except BaseException:  # e.g. Ctrl-C while the workers start: close what was started
            for started in set(SpecCluster._instances) - before:
                _close(None, started)
            raise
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
            f = client.submit(solve_point, {**task(p), "in_worker": True}, seed_of(seed), pure=False, key=f"aerokit-point-{p.id}-{time.time_ns()}")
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
    finally:  # also on Ctrl-C: the index already holds every finished point
        for f in in_flight:
            f.cancel()
        _close(client, cluster)


def _close(client, cluster) -> None:
    """Close the client and the local cluster; a failure to close (workers still starting or
    already gone after a Ctrl-C) is logged, never put in place of what ended the sweep, and Dask
    does not try again at exit (its worker processes end with this one)."""
    for part in (client, cluster):
        if part is None:
            continue
        try:
            part.close()
        except Exception as exc:
            if part is cluster:
                part.shutdown_on_close = False
            logging.getLogger("aerokit.sweep").debug("closing %s: %s: %s", type(part).__name__,
                                                     type(exc).__name__, exc)
