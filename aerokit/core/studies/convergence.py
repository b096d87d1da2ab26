"""Grid study (the paper's Figure 6): one configuration solved at several steps, coarse to fine.

Each finer grid starts from the previous solution interpolated over distance (primal only: a
different grid is a different problem), so the fine solves cost little more than a warm start.
The finest grid is the reference: lap time and objective differences are against it.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from contextlib import ExitStack
from pathlib import Path

import attrs

from ..results.atomic import claim_output
from ..config.load import RunConfig
from ..contract.errors import ConfigError, ResultFileError, SolveFailed
from ..results.hdf5 import write_result
from ..host.plugins import PluginSet
from ..results.record import Result
from .run import run


@attrs.frozen(kw_only=True)
class GridPoint:
    step: float  # requested, m
    output: Path
    result: Result | None
    error: str | None


def run_convergence(cfg: RunConfig, steps: Sequence[float], plugins: PluginSet, out_dir: Path, *,
                    overwrite: bool = False, on_start: Callable[[float], None] | None = None,
                    progress=None, local=None) -> list[GridPoint]:
    """Solve ``cfg`` at each step, coarse to fine, each from the previous solution (``local``: see run.run)."""
    steps = sorted({float(s) for s in steps}, reverse=True)  # coarse to fine
    if not steps or min(steps) <= 0:
        raise ConfigError("--steps: give one or more positive grid steps in metres, e.g. 20,10,5")
    stem = Path(cfg.source).stem
    outputs = [out_dir / f"{stem}-{s:g}m.h5" for s in steps]
    if not overwrite:
        taken = [str(o) for o in outputs if o.exists()]
        if taken:
            raise ResultFileError(f"result files already exist: {', '.join(taken)}; pass --overwrite")
    with ExitStack() as claims:  # every output writable and ours before the first solve
        for out in outputs:
            claims.enter_context(claim_output(out, overwrite=overwrite))
        return _solve_steps(cfg, steps, outputs, plugins, overwrite=overwrite, on_start=on_start,
                            progress=progress, local=local)


def _solve_steps(cfg, steps, outputs, plugins, *, overwrite, on_start, progress, local) -> list[GridPoint]:
    points: list[GridPoint] = []
    init = None
    for step, out in zip(steps, outputs):
        if on_start:
            on_start(step)
        try:
            res = run(cfg.with_value("grid.step", step), plugins, command=f"aerokit convergence {cfg.source} (step {step:g} m)",
                      progress=progress, init=init, local=local)
            err = None
        except SolveFailed as exc:
            res, err = exc.result, str(exc)
        if res is not None:
            write_result(res, out, overwrite=overwrite)
            if res.success:
                init = res
        points.append(GridPoint(step=step, output=out, result=res, error=err))
    return points


def convergence_table(points: Sequence[GridPoint]) -> list[dict]:
    """Rows: step, intervals, variables, iterations, wall time, lap time and its difference to the finest."""
    done = [p for p in points if p.result is not None and p.result.success]
    ref = min(done, key=lambda p: p.step).result if done else None
    rows = []
    for p in points:
        r = p.result
        row = {"step_m": p.step, "output": str(p.output) if r is not None else None, "error": p.error}
        if r is not None:
            row.update(intervals=r.grid.get("intervals"), variables=r.solver.n_variables,
                       iterations=r.solver.iterations, wall_time_s=r.solver.wall_time, laptime_s=r.laptime,
                       objective=r.solver.objective, success=r.success,
                       dynamics_defect=r.checks.get("dynamics_defect"))
            if ref is not None:
                row["laptime_diff_percent"] = 100 * (r.laptime - ref.laptime) / ref.laptime
        rows.append(row)
    return rows
