"""Physics guard rails: check a solution against the model between the collocation nodes.

The NLP enforces the dynamics only at the collocation points. After a solve, each interval is
re-integrated from its mesh state with the optimal (constant) controls by a stiff DAE
integrator (IDAS; the load-transfer equations (41)-(42) as the algebraic part, the curvature
interpolated through the interval's collocation points), and the end state is compared with
the next mesh state: the largest difference, relative to each state's scale, is the
discretisation defect (over the intervals that could be integrated; NaN if none could). Also
reported: the tyre grip usage (Eq. 40 as a ratio, 1 at the limit), the vertical wheel loads, the
tyre's friction coefficient at them, and the worst track-edge violation (m).

Physical validity is part of a run's success: :meth:`Checks.invalid_reasons` lists what makes a
solution meaningless whatever IPOPT says (a friction coefficient that is not positive, wheel
loads outside the tyre's valid range, negative grip usage, dynamics that mostly cannot be
re-integrated); the run reports such a solution as not valid. :meth:`Checks.warnings` lists
what the user should look at but does not invalidate the lap (e.g. a coarse grid).
"""

from __future__ import annotations

import contextlib
import io
import logging
import math

import casadi as ca
import numpy as np

from .assembler import NLPProblem
from .pointdata import POINT_DATA, point_data
from ..config.threads import threads
from ..contract.interfaces import WHEELS
from ..results.checks import Checks
from .band import allowed_band
from .native_output import log_lines, to_log

_log = logging.getLogger("aerokit.checks")


def _lagrange_basis(nodes: np.ndarray, t):
    """Symbolic Lagrange basis polynomials through ``nodes`` evaluated at ``t``."""
    out = []
    for j, tj in enumerate(nodes):
        term = 1
        for m, tm in enumerate(nodes):
            if m != j:
                term = term * (t - tm) / (tj - tm)
        out.append(term)
    return out


def reintegrate(prob: NLPProblem, w_phys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """End states of every interval integrated from its mesh state; (nx, N) array and failure mask."""
    lay, col = prob.layout, prob.collocation
    parts = lay.unpack(w_phys)
    nx, nu, nz, npar, d, N = lay.nx, lay.nu, lay.nz, lay.n_params, lay.d, lay.N
    x = ca.SX.sym("x", nx)
    z = ca.SX.sym("z", nz)
    tau = ca.SX.sym("tau")
    n_data = len(POINT_DATA)
    # U_k, U_k+1, params, h, s0, then every data row but s at [0, tau_1..d] (mesh point, collocation points)
    pv = ca.SX.sym("p", 2 * nu + npar + 2 + (n_data - 1) * (d + 1))
    u0, u1, par = pv[:nu], pv[nu:2 * nu], pv[2 * nu:2 * nu + npar]
    u = (1 - tau) * u0 + tau * u1 if prob.controls == "linear" else u0
    h, s0 = pv[2 * nu + npar], pv[2 * nu + npar + 1]
    nodes = np.concatenate([[0.0], col.tau])
    basis = _lagrange_basis(nodes, tau)
    r0 = 2 * nu + npar + 2
    rows = [sum(b * pv[r0 + i * (d + 1) + j] for j, b in enumerate(basis)) for i in range(n_data - 1)]
    dxds, _, alg, _, _ = prob.point(x, u, z, par, ca.vertcat(s0 + tau * h, *rows))
    dae = {"x": x, "z": z, "p": pv, "t": tau, "ode": h * dxds, "alg": alg}
    integ = ca.integrator("aerokit_reintegrate", "idas", dae, 0.0, 1.0,
                          {"abstol": 1e-8, "reltol": 1e-8, "calc_ic": True, "max_num_steps": 20000})
    # each row's values at the nodes of every interval: (rows, d + 1, N)
    at_nodes = np.concatenate([point_data(prob.track, prob.s_mesh[:N])[:, None, :], prob.data_colloc], axis=1)[1:]
    p_all = np.vstack([parts["u"][:, :N], np.roll(parts["u"][:, :N], -1, axis=1), np.tile(parts["p"][:, None], (1, N)),
                       prob.mesh.h[None, :N], prob.s_mesh[None, :N], at_nodes.reshape(-1, N)])
    x0, z0 = parts["x"][:, :N], parts["z"][0, :, :N]
    said = io.StringIO()
    try:  # every interval in one call (in threads); if one fails, interval by interval to find which (and say so)
        with contextlib.redirect_stderr(said):
            n_threads = min(threads(), N)
            mapped = integ.map(N, "thread", n_threads) if n_threads > 1 else integ.map(N)
            ends = np.array(mapped(x0=x0, z0=z0, p=p_all)["xf"])
        log_lines(_log, said.getvalue())
    except RuntimeError:
        ends = np.full((nx, N), np.nan)
        for k in range(N):
            try:
                with to_log(_log):  # IDAS's complaints about a failing interval: the count says it
                    ends[:, k] = np.array(integ(x0=x0[:, k], z0=z0[:, k], p=p_all[:, k])["xf"]).ravel()
            except RuntimeError:
                pass
    return ends, ~np.all(np.isfinite(ends), axis=0)


def solution_checks(prob: NLPProblem, w_phys: np.ndarray, s: np.ndarray, trajectory) -> Checks:
    """All guard-rail figures of a solution (``s`` and ``trajectory`` at the collocation points)."""
    return checks_and_error(prob, w_phys, s, trajectory)[0]


def checks_and_error(prob: NLPProblem, w_phys: np.ndarray, s: np.ndarray, trajectory) -> tuple[Checks, np.ndarray]:
    """:func:`solution_checks`, and the error estimate of each interval from the same
    re-integration: the largest difference between its re-integrated end state and the next mesh
    state, relative to each state's scale (the defect the checks report, per interval; NaN where
    the integration failed). The adaptive mesh refines where it is large (docs/modelling-choices.md)."""
    lay, model = prob.layout, prob.model
    parts = lay.unpack(w_phys)
    ends, failed = reintegrate(prob, w_phys)
    nxt = prob.next_mesh_states(parts)
    scales = np.array([v.scale for v in model.states])
    rel = np.abs(ends - nxt) / scales[:, None]
    interval_error = np.where(failed, np.nan, np.max(np.where(np.isfinite(rel), rel, np.nan), axis=0))
    if failed.all():  # nothing was integrated: the defect is unknown, not zero
        defect, i_state, k_worst = math.nan, 0, 0
    else:
        rel[:, failed] = -np.inf
        i_state, k_worst = np.unravel_index(int(np.argmax(rel)), rel.shape)
        defect = float(rel[i_state, k_worst])
    usages = np.array([trajectory[f"grip_usage_{w}"].values for w in WHEELS])
    fz_all = np.array([trajectory[f"Fz_{w}"].values for w in WHEELS])
    friction = np.array(ca.DM(model.tyre.friction(ca.DM(fz_all.reshape(-1))))).reshape(fz_all.shape)
    usage, usage_low = usages.max(axis=0), usages.min(axis=0)
    loads, loads_high, mu_low = fz_all.min(axis=0), fz_all.max(axis=0), friction.min(axis=0)
    load_lo, load_hi = model.tyre.load_range()
    n = trajectory["n"].values
    left, right = allowed_band(prob.track, model.vehicle, s)
    outside = np.maximum(n - left, -right - n)
    checks = Checks(dynamics_defect=defect, dynamics_defect_state=model.states[i_state].name,
                    dynamics_defect_s=float(prob.s_mesh[k_worst]), integration_failures=int(failed.sum()),
                    grip_usage=float(usage.max()), grip_usage_s=float(s[int(np.argmax(usage))]),
                    min_wheel_load_N=float(loads.min()), min_wheel_load_s=float(s[int(np.argmin(loads))]),
                    edge_violation_m=float(max(outside.max(), 0.0)), edge_violation_s=float(s[int(np.argmax(outside))]),
                    intervals=int(lay.N), min_grip_usage=float(usage_low.min()),
                    min_grip_usage_s=float(s[int(np.argmin(usage_low))]), max_wheel_load_N=float(loads_high.max()),
                    max_wheel_load_s=float(s[int(np.argmax(loads_high))]), min_friction=float(mu_low.min()),
                    min_friction_s=float(s[int(np.argmin(mu_low))]), tyre_load_min_N=float(load_lo),
                    tyre_load_max_N=float(load_hi))
    return checks, interval_error
