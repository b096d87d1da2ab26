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
from ..ocp.warmstart import warm_start_vector
from ..results.record import Parameter, Result, Series, SolverStats, TrackData
from ..solve.ipopt import Progress, Solver, fallback_homotopy, steering_homotopy
from .sensitivity import value_sensitivities


#: IPOPT outcomes a retry cannot mend (the user's limits, or a stop)
NO_RETRY = {"Maximum_CpuTime_Exceeded", "Maximum_WallTime_Exceeded", "User_Requested_Stop"}


def _sample_trajectory(prob: NLPProblem, w_phys: np.ndarray):
    """States, controls, algebraics and outputs at the collocation points, ordered along the lap."""
    lay, model = prob.layout, prob.model
    parts = lay.unpack(w_phys)
    N, d = lay.N, lay.d
    xc = parts["xc"].transpose(1, 2, 0).reshape(lay.nx, N * d)  # interval-major: (k, j)
    zc = parts["z"].transpose(1, 2, 0).reshape(lay.nz, N * d)
    uc = prob.controls_at_colloc(parts["u"]).reshape(lay.nu, N * d)  # interval-major, like xc
    s = prob.s_colloc.T.reshape(-1)
    kap = prob.kappa_colloc.T.reshape(-1)
    res = prob.point.function.map(N * d)(xc, uc, zc, np.tile(parts["p"][:, None], (1, N * d)), s[None, :],
                                          kap[None, :])
    outs = np.array(res[4])
    sf = np.array(res[1]).reshape(N, d)
    # time: exact quadrature of S_f inside each interval (Eq. 32), cumulative over the lap
    col = prob.collocation
    h = prob.mesh.h[:, None]
    t_int = h * sf @ col.B  # interval durations
    t_start = np.concatenate([[0.0], np.cumsum(t_int)])
    t = (t_start[:-1, None] + h * sf @ col.A.T).reshape(-1)
    traj: dict[str, Series] = {}
    groups: dict[str, list[str]] = {"states": [], "controls": [], "algebraics": [], "outputs": []}
    for i, sp in enumerate(model.states):
        traj[sp.name] = Series(values=xc[i], unit=sp.unit, description=sp.description)
        groups["states"].append(sp.name)
    for i, sp in enumerate(model.controls):
        traj[sp.name] = Series(values=uc[i], unit=sp.unit, description=sp.description)
        groups["controls"].append(sp.name)
    for i, sp in enumerate(model.algebraics):
        traj[sp.name] = Series(values=zc[i], unit=sp.unit, description=sp.description)
        groups["algebraics"].append(sp.name)
    for i, o in enumerate(prob.point.outputs):
        traj[o.name] = Series(values=outs[i], unit=o.unit, description=o.description)
        groups["outputs"].append(o.name)
    laptime = float(t_start[-1])
    mesh = {"s": prob.s_mesh.copy()}
    for i, sp in enumerate(model.states):
        mesh[sp.name] = np.concatenate([parts["x"][i], parts["x"][i][:1]])
    return s, t, laptime, traj, {k: tuple(v) for k, v in groups.items()}, mesh, parts["p"]


def sector_times(s: np.ndarray, t: np.ndarray, laptime: float, length: float, sectors: tuple[float, ...]):
    if not sectors:
        return (laptime,)
    ss = np.concatenate([[0.0], s, [length]])
    tt = np.concatenate([[0.0], t, [laptime]])
    marks = np.interp(np.array(sectors), ss, tt)
    edges = np.concatenate([[0.0], marks, [laptime]])
    return tuple(float(x) for x in np.diff(edges))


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
    stages, histories = [], []

    def solve_plan(plan, w, lam_x, lam_g, tag=""):
        """Run the stages of ``plan`` in order; each failed stage is retried once. Returns (w, lx, lg, ok)."""
        for name, relaxed in plan:
            name = tag + name
            lbg, ubg = prob.lbg.copy(), prob.ubg.copy()
            for ctrl, rate in relaxed.items():
                prob.set_rate_limit(lbg, ubg, ctrl, rate)
            if on_stage:
                on_stage(name)
            w_in, lx_in, lg_in = w, lam_x, lam_g
            w, lam_x, lam_g, rec, hist = solver.solve(stage=name, w0=w_in, lbx=prob.lbx, ubx=prob.ubx, lbg=lbg,
                                                      ubg=ubg, lam_x0=lx_in, lam_g0=lg_in, max_iter=max_iter)
            stages.append(rec)
            histories.append(hist)
            if not rec.success and rec.return_status not in NO_RETRY and max_iter is None:
                # the same stage once more from where it started, with a different barrier start
                retry = {"mu_init": 1e-5} if lx_in is not None else {"mu_init": 1e-1}
                if on_stage:
                    on_stage(f"{name} (retry)")
                w2, lx2, lg2, rec2, hist2 = solver.solve(stage=f"{name}_retry", w0=w_in, lbx=prob.lbx, ubx=prob.ubx,
                                                         lbg=lbg, ubg=ubg, lam_x0=lx_in, lam_g0=lg_in,
                                                         extra_options=retry)
                stages.append(rec2)
                histories.append(hist2)
                if rec2.success:
                    w, lam_x, lam_g, rec = w2, lx2, lg2, rec2
            if not rec.success:
                return w, lam_x, lam_g, False  # do not tighten a problem whose relaxed version failed
        return w, lam_x, lam_g, True

    w_start = w
    plan = steering_homotopy(prob) if init is None else [("solve", {})]
    w, lam_x, lam_g, success = solve_plan(plan, w, lam_x, lam_g)
    fallback = fallback_homotopy(prob)
    if (not success and init is None and len(plan) == 1 and fallback and max_iter is None
            and stages[-1].return_status not in NO_RETRY):
        # a direct cold solve failed: take the longer road, relaxed steering-rate limits first
        w, lam_x, lam_g, success = solve_plan(fallback, w_start, None, None, tag="fallback_")
    final = stages[-1]
    w_phys = w * prob.scale
    s, t, laptime, traj, groups, mesh, pvals = _sample_trajectory(prob, w_phys)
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
    params = tuple(Parameter(name=p.name, value=float(v), unit=p.unit, optimised=p.optimise, lower=p.lower,
                             upper=p.upper, description=p.description, sensitivity=sv)
                   for p, v, sv in zip(prob.model.parameters, pvals, sens))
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
        valid=not invalid, invalid_reason="; ".join(invalid))
    if not success:
        raise SolveFailed(f"IPOPT did not converge: {final.return_status} after {stats.iterations} iterations "
                          f"(stage {final.name}); largest constraint violation {inf:.3g}", result=result)
    if invalid:
        raise SolveFailed(f"IPOPT converged ({final.return_status}, {stats.iterations} iterations) but the solution "
                          "is not physically valid: " + "; ".join(invalid), result=result)
    return result


def _track_data(prob: NLPProblem) -> TrackData:
    tr = prob.track
    s = np.linspace(0.0, tr.length, max(int(tr.length / 2.0), 16), endpoint=False)
    x, y = tr.position(s)
    return TrackData(name=tr.name, origin=getattr(tr, "origin", ""), length=tr.length, s=s, x=x, y=y,
                     heading=tr.heading(s), kappa=tr.curvature(s), width_left=tr.width_left(s),
                     width_right=tr.width_right(s), sectors=tuple(tr.sectors))

