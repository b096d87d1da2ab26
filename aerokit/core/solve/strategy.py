"""How a run reaches its solution: the stages it solves, each retried once, and the fallback.

A cold solve first solves the relaxed stages that path constraints declare
(``Constraint.homotopy``, e.g. the drive/brake exclusion with regeneration), then the relaxed
steering-rate limits (``vehicle.steering.homotopy_rate_limit``), each stage warm-starting the
next, and ends with the real problem. A constraint's relaxed stage is a way in: it is solved to
a looser optimality tolerance (``RELAXED_TOL``), stops after ``RELAXED_MAX_ITER`` iterations and
hands its point to the next stage whether it converged or not, and if the plan still fails, the
real problem is solved directly from the initial guess. Any other stage that fails is solved
once more from where it started, with another barrier start; a plan stops at a stage that fails
for good (a relaxed steering limit that fails is not tightened). When a direct cold solve fails
(no homotopy stages), the fallback plan solves at ``fallback_rate_limit`` first. A run warm
started from a result (``--init``) solves the real problem directly. IPOPT outcomes that a
retry cannot mend (the user's limits, a stop) are not retried.
"""

from __future__ import annotations

from collections.abc import Callable

import attrs
import numpy as np

from ..ocp.assembler import NLPProblem
from ..ocp.relaxation import apply_stage, stage_count
from ..results.record import SolveStage
from .ipopt import Solver

#: most iterations of a constraint's relaxed stage: it is a way in, not the answer; where it got to
#: starts the next stage (the measurements behind the figure: docs/solve-speed.md)
RELAXED_MAX_ITER = 200

#: IPOPT's optimality tolerance in a constraint's relaxed stage (or the run's own, if looser): the
#: stage stops when it is feasible and complementary (constr_viol_tol, compl_inf_tol) and its
#: multipliers are close, not when they are exact; the real stage finishes the job (the
#: measurements: docs/solve-speed.md)
RELAXED_TOL = 1e-4

#: IPOPT outcomes a retry cannot mend (the user's limits, or a stop)
NO_RETRY = {"Maximum_CpuTime_Exceeded", "Maximum_WallTime_Exceeded", "User_Requested_Stop"}


def constraint_homotopy(prob: NLPProblem) -> list[tuple[str, dict]]:
    """The relaxed stages the path constraints declare, in order: stage k relaxes every
    constraint that has a k-th relaxed bound (``{"stage": k}``)."""
    n = stage_count(prob.relaxed)
    return [(f"relaxed_{k + 1}" if n > 1 else "relaxed", {"stage": k}) for k in range(n)]


def cold_plan(prob: NLPProblem) -> list[tuple[str, dict[str, float | None]]]:
    """Stages of a cold solve: the constraints' relaxed stages, relaxed steering-rate limits
    (in order), then the real problem.

    A cold start at the paper's 0.1 rad/s does not converge from the quasi-steady guess; each
    relaxed solve is the warm start of the next (see docs/modelling-choices.md).
    """
    st = prob.model.vehicle.steering
    stages: list[tuple[str, dict]] = constraint_homotopy(prob)
    if "delta" in prob.rate_rows:
        for rate in st.homotopy_rate_limit:
            if rate > st.rate_limit:
                stages.append((f"steering_rate_{rate:g}", {"delta": rate}))
    stages.append(("solve", {}))
    return stages


def fallback_homotopy(prob: NLPProblem) -> list[tuple[str, dict[str, float | None]]]:
    """Stages tried when a direct cold solve fails: the fallback steering-rate limit first, then the real one."""
    st = prob.model.vehicle.steering
    if "delta" not in prob.rate_rows or st.fallback_rate_limit is None or st.fallback_rate_limit <= st.rate_limit:
        return []
    return [(f"steering_rate_{st.fallback_rate_limit:g}", {"delta": st.fallback_rate_limit}), ("solve", {})]


@attrs.frozen(kw_only=True, eq=False)
class Outcome:
    """Where the stages ended: the scaled primal point, the multipliers (None if none were
    computed), whether the last plan succeeded, and every stage solved with its iteration history."""

    w: np.ndarray
    lam_x: np.ndarray | None
    lam_g: np.ndarray | None
    success: bool
    stages: tuple[SolveStage, ...]
    histories: tuple[dict, ...]


def solve_stages(prob: NLPProblem, solver: Solver, w: np.ndarray, lam_x: np.ndarray | None = None,
                 lam_g: np.ndarray | None = None, *, warm: bool = False, max_iter: int | None = None,
                 on_stage: Callable[[str], None] | None = None) -> Outcome:
    """Solve ``prob`` from ``w`` (with multipliers when ``warm``) by the plan of this module.
    ``max_iter`` (a user's limit per stage) turns off the retries and the fallback."""
    stages: list[SolveStage] = []
    histories: list[dict] = []

    def solve_plan(plan, w, lam_x, lam_g, tag=""):
        """Run the stages of ``plan`` in order; each failed stage is retried once. Returns (w, lx, lg, ok)."""
        for name, relaxed in plan:
            name = tag + name
            lbg, ubg = prob.lbg.copy(), prob.ubg.copy()
            for key, value in relaxed.items():
                if key == "stage":  # the constraints' relaxed bounds of that stage
                    apply_stage(prob.relaxed, value, lbg, ubg)
                else:  # a control's relaxed rate limit
                    prob.set_rate_limit(lbg, ubg, key, value)
            if on_stage:
                on_stage(name)
            w_in, lx_in, lg_in = w, lam_x, lam_g
            entry = "stage" in relaxed  # a constraint's relaxed stage: a way in, with a bounded cost
            limit = min(max_iter if max_iter is not None else RELAXED_MAX_ITER, RELAXED_MAX_ITER) if entry else max_iter
            loose = {"tol": max(RELAXED_TOL, solver.cfg.tol)} if entry else None
            w, lam_x, lam_g, rec, hist = solver.solve(stage=name, w0=w_in, lbx=prob.lbx, ubx=prob.ubx, lbg=lbg,
                                                      ubg=ubg, lam_x0=lx_in, lam_g0=lg_in, max_iter=limit,
                                                      extra_options=loose, entry=entry)
            stages.append(rec)
            histories.append(hist)
            if entry and not rec.success and rec.return_status not in NO_RETRY and max_iter is None:
                if not np.all(np.isfinite(w)):  # nothing usable: the next stage starts where this one did
                    w, lam_x, lam_g = w_in, lx_in, lg_in
                continue  # where the way in got to is still a start for the next stage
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
    plan = cold_plan(prob) if not warm else [("solve", {})]
    w, lam_x, lam_g, success = solve_plan(plan, w, lam_x, lam_g)
    fallback = fallback_homotopy(prob)
    retry_ok = not success and not warm and max_iter is None and stages[-1].return_status not in NO_RETRY
    if retry_ok and len(plan) == 1 and fallback:
        # a direct cold solve failed: take the longer road, relaxed steering-rate limits first
        w, lam_x, lam_g, success = solve_plan(fallback, w_start, None, None, tag="fallback_")
    elif retry_ok and prob.relaxed:
        # the way in through the relaxed constraints failed: solve the real problem directly
        w, lam_x, lam_g, success = solve_plan([("solve", {})], w_start, None, None, tag="direct_")
    return Outcome(w=w, lam_x=lam_x, lam_g=lam_g, success=success, stages=tuple(stages), histories=tuple(histories))
