"""One run end to end: config -> components -> model -> NLP -> IPOPT -> Result."""

from __future__ import annotations

import datetime as _dt
import time
from collections.abc import Callable

import attrs
import numpy as np

from ..config.ipopt_options import LocalOptions
from ..config.load import RunConfig
from ..contract.api import __version__
from ..contract.errors import SolveFailed
from ..host.plugins import PluginSet
from ..ocp.assembler import NLPProblem
from ..ocp.build import build_problem
from ..ocp.checks import solution_checks
from ..ocp.guess import initial_guess
from ..ocp.structured import FunctionCache
from ..ocp.sample import lap_integrals, sample_solution, sector_times
from ..ocp.warmstart import warm_start_vector
from ..results.record import Parameter, Result, SolverStats, TrackData
from ..solve.ipopt import Progress, Solver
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
    """
    t_run = time.perf_counter()
    wall_limit = max_wall_time if max_wall_time is not None else cfg.solver.max_wall_time
    deadline = time.time() + wall_limit if wall_limit else None
    if on_stage:
        on_stage("building the problem")
    prob = build_problem(cfg, plugins)
    scfg = cfg.solver if max_iter is None else attrs.evolve(cfg.solver, max_iter=max_iter)
    local = local or LocalOptions()
    solver = Solver(prob, scfg, verbose=verbose, progress=progress, deadline=deadline, cache=cache, local=local)
    local.start_log()
    if on_stage:
        on_stage("initial guess")
    lam_x = lam_g = None
    if init is not None:
        w, lam_x, lam_g = warm_start_vector(prob, init)
    else:
        w = initial_guess(prob, compile_code=scfg.compile)
    build_time = time.perf_counter() - t_run
    outcome = solve_stages(prob, solver, w, lam_x, lam_g, warm=init is not None, max_iter=max_iter, on_stage=on_stage)
    w, lam_x, lam_g, success = outcome.w, outcome.lam_x, outcome.lam_g, outcome.success
    stages, histories = outcome.stages, outcome.histories
    final = stages[-1]
    w_phys = w * prob.scale
    s, t, laptime, traj, groups, mesh, pvals = sample_solution(prob, w_phys)
    f_total, _ = solver.evaluator.f_g(w)
    lap_quad = float(np.sum(prob.laptime_weights.T.reshape(-1) * traj["time_per_metre"].values))
    inf = solver.primal_infeasibility(w, prob.lbg, prob.ubg)
    wall = time.perf_counter() - t_run
    hist = {k: np.concatenate([h[k] for h in histories]) for k in histories[0]} if histories else {}
    stats = SolverStats(return_status=final.return_status, success=success,
                        iterations=sum(st.iterations for st in stages), wall_time=wall, build_time=build_time,
                        solve_time=sum(st.wall_time for st in stages), objective=float(f_total),
                        regularisation=float(f_total - lap_quad), n_variables=prob.n_w, n_constraints=prob.n_g,
                        stages=tuple(stages), primal_infeasibility=inf, linear_solver=scfg.linear_solver,
                        history=hist)
    # lap-time sensitivities: -lam_x of each parameter's bound (scaled problem), per physical unit
    p_idx = [prob.layout.p(i) for i in range(len(prob.model.parameters))]
    sens = [float(-lam_x[j] / prob.scale[j]) if lam_x is not None else float("nan") for j in p_idx]
    params = tuple(Parameter.at_optimum(p, float(v), sv) for p, v, sv in zip(prob.model.parameters, pvals, sens))
    track = _track_data(prob)
    if on_stage:
        on_stage("checking the solution between the collocation points")
    checked = solution_checks(prob, w_phys, s, traj)
    invalid = checked.invalid_reasons()
    checks = checked.as_dict()
    if getattr(prob.track, "repairs", ()):
        checks["track_repairs"] = "; ".join(prob.track.repairs)
    value_sens = ()
    if cfg.sensitivities and lam_x is not None:
        if on_stage:
            on_stage("sensitivities to " + ", ".join(cfg.sensitivities))
        value_sens = value_sensitivities(cfg, plugins, prob, w_phys, lam_x, lam_g)
    result = Result(
        value_sensitivities=value_sens,
        config_text=cfg.text, config_source=cfg.source,
        created_utc=_dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        aerokit_version=__version__, command=command,
        plugins=tuple({"name": p.name, "distribution": p.distribution, "version": p.version}
                      for p in plugins.plugins),
        components=tuple({"kind": c.kind, "name": c.name, "plugin": c.plugin}
                         for c in (cfg.tyre, cfg.powertrain, *cfg.devices)),
        grid={"step": prob.mesh.step, "requested_step": cfg.grid.step, "degree": cfg.grid.degree, "scheme": cfg.grid.scheme,
              "controls": prob.controls, "reg_reference_step": cfg.grid.reg_reference_step,
              "intervals": prob.layout.N},
        laptime=laptime, sector_times=sector_times(s, t, laptime, track.length, track.sectors),
        parameters=params, solver=stats, track=track, s=s, t=t, trajectory=traj, groups=groups, mesh=mesh,
        warm_start={"w": w_phys, "lam_x": lam_x, "lam_g": lam_g, "scale": prob.scale}, checks=checks,
        valid=not invalid, invalid_reason="; ".join(invalid), integrals=lap_integrals(prob, traj))
    if not success:
        raise SolveFailed(f"IPOPT did not converge: {final.return_status} after {stats.iterations} iterations "
                          f"(stage {final.name}); largest constraint violation {inf:.3g}"
                          + "".join(f"; {m}" for m in end_bound_violations(prob, mesh)), result=result)
    if invalid:
        raise SolveFailed(f"IPOPT converged ({final.return_status}, {stats.iterations} iterations) but the solution "
                          "is not physically valid: " + "; ".join(invalid), result=result)
    return result


def end_bound_violations(prob: NLPProblem, mesh: dict) -> list[str]:
    """For a failed solve: each free component state that ends outside its end bounds, in words."""
    out = []
    for x in prob.model.component_states:
        if x.periodic:
            continue
        end = float(mesh[x.name][-1])
        tol = 1e-3 * x.scale
        if end > x.end_upper + tol or end < x.end_lower - tol:
            show = (lambda v: f"{v * x.display_scale:.4g} {x.display_unit}") if x.display_unit else \
                (lambda v: f"{v:.4g} {x.unit}")
            bound = x.end_upper if end > x.end_upper else x.end_lower
            out.append(f"{x.name} ({x.description}) ends at {show(end)}, beyond its end bound "
                       f"{show(bound)}" + (f" ({x.bound_key})" if x.bound_key else "")
                       + ": the bound may be out of reach of any lap")
    return out


def _track_data(prob: NLPProblem) -> TrackData:
    tr = prob.track
    s = np.linspace(0.0, tr.length, max(int(tr.length / 2.0), 16), endpoint=False)
    x, y = tr.position(s)
    return TrackData(name=tr.name, origin=getattr(tr, "origin", ""), length=tr.length, s=s, x=x, y=y,
                     heading=tr.heading(s), kappa=tr.curvature(s), width_left=tr.width_left(s),
                     width_right=tr.width_right(s), sectors=tuple(tr.sectors))

