"""One run end to end: config -> components -> model -> NLP -> IPOPT -> Result."""

from __future__ import annotations

import datetime as _dt
import math
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor

import attrs
import numpy as np

from ..config.ipopt_options import LocalOptions
from ..config.load import RunConfig
from ..contract.api import __version__
from ..contract.errors import SolveFailed
from ..host.plugins import PluginSet
from ..ocp.assembler import NLPProblem, assemble
from ..ocp.build import build_problem
from ..ocp.checks import checks_and_error
from ..ocp.guess import initial_guess, speed_profile
from ..ocp.mesh import Mesh, initial_spacing, refine
from ..ocp.structured import FunctionCache
from ..ocp.sample import sample_solution
from ..ocp.states import end_bound_violations
from ..ocp.warmstart import warm_start_vector
from ..results.record import Provenance, Result, SolverStats, TrackData
from ..solve.ipopt import Progress, Solver, ensure_log
from ..solve.strategy import solve_stages
from .sensitivity import value_sensitivities


def run(cfg: RunConfig, plugins: PluginSet, *, command: str = "", verbose: bool = False,
        progress: Callable[[Progress], None] | None = None, on_stage: Callable[[str], None] | None = None,
        max_iter: int | None = None, max_wall_time: float | None = None,
        init: Result | None = None, cache: FunctionCache | None = None,
        local: LocalOptions | None = None) -> Result:
    """Solve the minimum-lap-time problem of ``cfg``. Raises SolveFailed (carrying the Result) if IPOPT fails
    or the solution is not physically valid.

    ``cache``: functions of problems solved before in this process; a problem of the same
    structure (differing only in bounds) reuses them instead of building its own.
    ``local``: this machine's HSL library and IPOPT log (command line or environment, never ``cfg``).
    With ``grid.mesh = "adaptive"`` the run is several solves on refined meshes (:func:`run_adaptive`).
    IPOPT's log (``local.ipopt_log``) gets every stage of every solve appended; it is created here
    (never through a symbolic link) unless the caller created it (:class:`~..solve.ipopt.IpoptLog`).
    """
    ensure_log(local.ipopt_log if local is not None else None)
    kw = dict(command=command, verbose=verbose, progress=progress, on_stage=on_stage, max_iter=max_iter,
              max_wall_time=max_wall_time, cache=cache, local=local)
    if cfg.grid.mesh == "adaptive":
        return run_adaptive(cfg, plugins, init=init, **kw)
    return _run_once(cfg, plugins, init=init, **kw)


def _run_once(cfg: RunConfig, plugins: PluginSet, *, command: str = "", verbose: bool = False,
              progress: Callable[[Progress], None] | None = None, on_stage: Callable[[str], None] | None = None,
              max_iter: int | None = None, max_wall_time: float | None = None,
              init: Result | None = None, cache: FunctionCache | None = None,
              local: LocalOptions | None = None, prob: NLPProblem | None = None,
              sensitivities: bool = True) -> Result:
    """One solve of ``cfg`` (on ``prob`` when given, else on the problem of ``cfg``'s uniform grid)."""
    t_run = time.perf_counter()
    wall_limit = max_wall_time if max_wall_time is not None else cfg.solver.max_wall_time
    deadline = time.time() + wall_limit if wall_limit else None
    if on_stage:
        on_stage("building the problem")
    if prob is None:
        prob = build_problem(cfg, plugins)
    scfg = cfg.solver if max_iter is None else attrs.evolve(cfg.solver, max_iter=max_iter)
    local = local or LocalOptions()
    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="aerokit-start") as pool:
        # the starting point is computed while the solver's functions are built: both spend most of
        # their time in CasADi and numpy, which release the GIL, so on two cores they overlap
        start = pool.submit(_start_point, prob, init, scfg.compile)
        solver = Solver(prob, scfg, verbose=verbose, progress=progress, deadline=deadline, cache=cache, local=local)
        if on_stage:
            on_stage("initial guess")
        w, lam_x, lam_g = start.result()
    build_time = time.perf_counter() - t_run
    outcome = solve_stages(prob, solver, w, lam_x, lam_g, warm=init is not None, max_iter=max_iter, on_stage=on_stage)
    w, lam_x, lam_g, success = outcome.w, outcome.lam_x, outcome.lam_g, outcome.success
    stages, histories = outcome.stages, outcome.histories
    final = stages[-1]
    w_phys = w * prob.scale
    sol = sample_solution(prob, w_phys, lam_x, lam_g)
    f_total, _ = solver.evaluator.f_g(w)
    lap_quad = float(np.sum(prob.laptime_weights.T.reshape(-1) * sol.trajectory["time_per_metre"].values))
    inf = solver.primal_infeasibility(w, prob.lbg, prob.ubg)
    wall = time.perf_counter() - t_run
    hist = {k: np.concatenate([h[k] for h in histories]) for k in histories[0]} if histories else {}
    stats = SolverStats(return_status=final.return_status, success=success,
                        iterations=sum(st.iterations for st in stages), wall_time=wall, build_time=build_time,
                        solve_time=sum(st.wall_time for st in stages), objective=float(f_total),
                        regularisation=float(f_total - lap_quad), n_variables=prob.n_w, n_constraints=prob.n_g,
                        stages=tuple(stages), primal_infeasibility=inf, linear_solver=scfg.linear_solver,
                        history=hist)
    if on_stage:
        on_stage("checking the solution between the collocation points")
    checked, interval_error = checks_and_error(prob, w_phys, sol.s, sol.trajectory)
    invalid = checked.invalid_reasons()
    checks = checked.as_dict()
    if getattr(prob.track, "repairs", ()):
        checks["track_repairs"] = "; ".join(prob.track.repairs)
    if getattr(prob.track, "warnings", ()):  # e.g. a crossing taken as a bridge
        checks["track_warnings"] = "; ".join(prob.track.warnings)
    sol = attrs.evolve(sol, checks=checks, valid=not invalid, invalid_reason="; ".join(invalid),
                       interval_error=interval_error)
    value_sens = ()
    if cfg.sensitivities and lam_x is not None and sensitivities:
        if on_stage:
            on_stage("sensitivities to " + ", ".join(cfg.sensitivities))
        value_sens = value_sensitivities(cfg, plugins, prob, w_phys, lam_x, lam_g)
    result = Result.of(sol, provenance(cfg, plugins, command), solver=stats, track=_track_data(prob),
                       value_sensitivities=value_sens,
                       grid={"step": prob.mesh.step, "requested_step": cfg.grid.step, "degree": cfg.grid.degree,
                             "scheme": cfg.grid.scheme, "controls": prob.controls,
                             "reg_reference_step": cfg.grid.reg_reference_step, "intervals": prob.layout.N,
                             "mesh": cfg.grid.mesh, "min_step": float(prob.mesh.h.min()),
                             "max_step": float(prob.mesh.h.max()), "rounds": 1})
    if not success:
        raise SolveFailed(f"IPOPT did not converge: {final.return_status} after {stats.iterations} iterations "
                          f"(stage {final.name}); largest constraint violation {inf:.3g}"
                          + "".join(f"; {m}" for m in end_bound_violations(prob.model, sol.mesh)), result=result)
    if invalid:
        raise SolveFailed(f"IPOPT converged ({final.return_status}, {stats.iterations} iterations) but the solution "
                          "is not physically valid: " + "; ".join(invalid), result=result)
    return result


def _start_point(prob: NLPProblem, init: Result | None, compile_code: bool):
    """(w, lam_x, lam_g): the warm start from ``init``, or aerokit's initial guess (no multipliers)."""
    if init is not None:
        return warm_start_vector(prob, init)
    return initial_guess(prob, compile_code=compile_code), None, None


def provenance(cfg: RunConfig, plugins: PluginSet, command: str) -> Provenance:
    """Where a result of ``cfg`` comes from, now."""
    return Provenance(config_text=cfg.text, config_source=cfg.source,
                      created_utc=_dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
                      aerokit_version=__version__, command=command,
                      plugins=tuple({"name": p.name, "distribution": p.distribution, "version": p.version}
                                    for p in plugins.plugins),
                      components=tuple({"kind": c.kind, "name": c.name, "plugin": c.plugin}
                                       for c in (cfg.tyre, cfg.powertrain, *cfg.devices)))


def initial_mesh(cfg: RunConfig, prob: NLPProblem) -> Mesh:
    """The first mesh of an adaptive run: the step wanted from the track's curvature and the
    quasi-steady speed profile of the initial guess (:func:`~aerokit.core.ocp.mesh.initial_spacing`),
    between ``grid.min_step`` and ``grid.max_step``: ``grid.step`` in a 100 m radius corner
    (0.01 rad of heading per metre) and where the car brakes or accelerates at 5 m/s^2,
    in proportion shorter where sharper or harder."""
    g = cfg.grid
    s, kappa, _speed, accel = speed_profile(prob, compile_code=cfg.solver.compile)
    want = initial_spacing(s, kappa, accel, g.max_step, heading_step=0.01 * g.step, accel_length=5.0 * g.step)
    return Mesh.from_spacing(prob.track.length, s, want, g.min_step, g.max_step)


def run_adaptive(cfg: RunConfig, plugins: PluginSet, *, init: Result | None = None, on_stage=None,
                 max_wall_time: float | None = None, **kw) -> Result:
    """An adaptive-mesh run: solve on the initial mesh (or on ``init``'s mesh when that was an
    adaptive one of the same track), estimate each interval's error (the re-integration defect
    of :func:`~aerokit.core.ocp.checks.interval_error`), split the intervals that carry
    ``grid.refine_fraction`` of it and merge where it is far below the mean, re-solve from the
    previous solution interpolated onto the new mesh; stop when the lap time changes by less than
    ``grid.tolerance`` between two rounds, when nothing can be split, or after ``grid.max_rounds``
    solves. Every round is counted in the result's wall time and iterations."""
    t0 = time.perf_counter()
    g = cfg.grid
    wall_limit = max_wall_time if max_wall_time is not None else cfg.solver.max_wall_time
    if on_stage:
        on_stage("building the problem")
    base = build_problem(cfg, plugins)  # the model, the track and the checks of the configuration
    if init is not None and init.grid.get("mesh") == "adaptive" and init.mesh["s"].size > 4 \
            and abs(float(init.mesh["s"][-1]) - base.track.length) <= 1e-6 * base.track.length:
        mesh = Mesh.from_points(np.asarray(init.mesh["s"], float))
    else:
        mesh = initial_mesh(cfg, base)
    rounds: list[dict] = []
    solved: list[SolverStats] = []  # every round's
    previous: Result | None = init
    result: Result | None = None
    for r in range(g.max_rounds):
        prob = assemble(base.model, base.track, g, mesh)
        left = None if wall_limit is None else max(wall_limit - (time.perf_counter() - t0), 1e-3)
        t_round = time.perf_counter()
        last = r == g.max_rounds - 1
        try:
            result = _run_once(cfg, plugins, init=previous, on_stage=on_stage, max_wall_time=left, prob=prob,
                               sensitivities=False, **kw)
        except SolveFailed as exc:
            if exc.result is None:
                raise
            rounds.append(_round_row(r, exc.result, time.perf_counter() - t_round, 0, 0))
            solved.append(exc.result.solver)
            raise SolveFailed(str(exc), result=_adaptive_result(exc.result, rounds, solved, t0, cfg)) from None
        solved.append(result.solver)
        est = result.interval_error
        change = (result.laptime - rounds[-1]["laptime_s"]) / result.laptime if rounds else math.inf
        step = refine(mesh, est, fraction=g.refine_fraction, min_step=g.min_step, max_step=g.max_step)
        stop = ("the lap time changed by less than grid.tolerance" if abs(change) < g.tolerance
                else "no interval can be split" if step.split == 0 else "grid.max_rounds solved" if last else "")
        rounds.append(_round_row(r, result, time.perf_counter() - t_round, 0 if stop else step.split,
                                 0 if stop else step.merged))
        if on_stage:
            on_stage(f"mesh round {r + 1}: {mesh.N} intervals ({mesh.h.min():.2f}-{mesh.h.max():.2f} m), "
                     f"lap {result.laptime:.4f} s" + (f" ({100 * change:+.4f} %)" if len(rounds) > 1 else "")
                     + f", largest estimate {np.nanmax(est):.2e}; "
                     + (f"done: {stop}" if stop else f"next: {step.split} split, {step.merged} merged"))
        if stop:
            break
        previous, mesh = result, step.mesh
    assert result is not None
    final = _adaptive_result(result, rounds, solved, t0, cfg)
    if cfg.sensitivities and final.warm_start.get("lam_x") is not None:
        final = _with_sensitivities(cfg, plugins, final, mesh, base, on_stage)
    return final


def _round_row(r: int, res: Result, wall: float, split: int, merged: int) -> dict:
    est = res.interval_error
    return {"round": r + 1, "intervals": int(res.grid.get("intervals", 0)), "laptime_s": float(res.laptime),
            "iterations": int(res.solver.iterations), "wall_time_s": float(wall),
            "max_estimate": float(np.nanmax(est)) if est is not None and est.size else math.nan,
            "split": int(split), "merged": int(merged), "success": bool(res.success)}


def _adaptive_result(res: Result, rounds: list[dict], solved: list[SolverStats], t0: float,
                     cfg: RunConfig) -> Result:
    """The last round's result with the whole run's figures: wall, build and IPOPT time,
    iterations, stages (``meshR_<stage>``) and iteration history of every round, the rounds
    themselves and the mesh settings."""
    g = cfg.grid
    stages = tuple(attrs.evolve(s, name=f"mesh{i + 1}_{s.name}") for i, st in enumerate(solved) for s in st.stages)
    keys = [k for k in res.solver.history if all(k in st.history for st in solved)]
    history = {k: np.concatenate([np.asarray(st.history[k]) for st in solved]) for k in keys}
    st = attrs.evolve(res.solver, wall_time=time.perf_counter() - t0, iterations=sum(s.iterations for s in stages),
                      solve_time=sum(s.solve_time for s in solved), build_time=sum(s.build_time for s in solved),
                      stages=stages, history=history)
    grid = {**res.grid, "mesh": "adaptive", "rounds": len(rounds), "tolerance": g.tolerance,
            "refine_fraction": g.refine_fraction, "requested_min_step": g.min_step,
            "requested_max_step": g.max_step}
    return attrs.evolve(res, solver=st, grid=grid, refinement=tuple(rounds))


def _with_sensitivities(cfg, plugins, res: Result, mesh: Mesh, base: NLPProblem, on_stage) -> Result:
    prob = assemble(base.model, base.track, cfg.grid, mesh)
    if on_stage:
        on_stage("sensitivities to " + ", ".join(cfg.sensitivities))
    ws = res.warm_start
    return attrs.evolve(res, value_sensitivities=value_sensitivities(cfg, plugins, prob, ws["w"], ws["lam_x"],
                                                                     ws["lam_g"]))


def _track_data(prob: NLPProblem) -> TrackData:
    tr = prob.track
    s = np.linspace(0.0, tr.length, max(int(tr.length / 2.0), 16), endpoint=False)
    x, y = tr.position(s)
    return TrackData(name=tr.name, origin=getattr(tr, "origin", ""), length=tr.length, s=s, x=x, y=y,
                     heading=tr.heading(s), kappa=tr.curvature(s), width_left=tr.width_left(s),
                     width_right=tr.width_right(s), sectors=tuple(tr.sectors),
                     **({} if tr.is_flat() else {"elevation": tr.elevation(s), "slope": tr.slope(s),
                                                 "banking": tr.banking(s)}))

