"""EXPERIMENT (not used by aerokit): a parametric predictor step before a warm-started design point.

    python benchmarks/experiments/predictor.py [CONFIG] [--point TOML] [--runs 1]

Default: configs/quickstart.toml, and the point "brake balance fixed 0.01 above the optimum".
Writes the "predictor" section of BENCHMARKS.md.

The idea (sIPOPT's): at the optimum of the base problem, one linear solve of the primal-dual
KKT system predicts how the solution moves when the bounds move (a fixed design parameter is a
bound). Active bounds and inequality rows enter through the barrier terms Sigma = z / slack of
the converged point; rows with Sigma below 1e-6 are taken as inactive (their multiplier stays
zero). The step solves

    [ H + Sigma_x + reg      J_A^T          ] [dw]   [ -(grad L) - H_wp dp + Sigma_x d(bounds) ]
    [ J_A              -Sigma_g^-1 - 1e-10  ] [dl] = [  (new bound - g) or Sigma-weighted bound shift ]

with the fixed variables' change dp moved to the right-hand side, then IPOPT starts from
w + dw (clipped into the new bounds) and the updated multipliers (a multiplier that would change
sign is set to zero). CasADi's own sparse LDL solves it; its MUMPS interface returned wrong
solutions on this indefinite matrix (residual 75 where LDL gives 1e-3), CSparse's LU took 6 min.

Everything here is generic: the StructuredNLP's evaluator, bounds and multipliers only.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import casadi as ca
import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks"))
from _md import write_section  # noqa: E402

SIGMA_MIN = 1e-6


def predictor_step(ev, w0, lx0, lg0, old, new, reg: float = 0.0, eps: float = 1e-12):
    """(dw, dlam_g, dlam_x, seconds, linear residual) from the base optimum to the new bounds."""
    from aerokit.core.ocp.structured import _triplets, sparse_dm

    t0 = time.perf_counter()
    lbx0, ubx0, lbg0, ubg0 = old
    lbx1, ubx1, lbg1, ubg1 = new
    n, m = w0.size, lg0.size

    def shift(a, b):
        ok = np.isfinite(a) & np.isfinite(b)
        return np.where(ok, np.where(ok, b, 0) - np.where(ok, a, 0), 0.0)

    fixed = lbx1 == ubx1
    dw_fix = np.where(fixed, lbx1 - w0, 0.0)
    SL = np.where(np.isfinite(lbx0), np.maximum(-lx0, 0) / np.maximum(w0 - lbx0, eps), 0.0)
    SU = np.where(np.isfinite(ubx0), np.maximum(lx0, 0) / np.maximum(ubx0 - w0, eps), 0.0)
    dlb, dub = shift(lbx0, lbx1), shift(ubx0, ubx1)
    _, g = ev.f_g(w0)
    eq = (lbg0 == ubg0) & (lbg1 == ubg1)
    GL = np.where(np.isfinite(lbg0), np.maximum(-lg0, 0) / np.maximum(g - lbg0, eps), 0.0)
    GU = np.where(np.isfinite(ubg0), np.maximum(lg0, 0) / np.maximum(ubg0 - g, eps), 0.0)
    Sg = np.maximum(GL + GU, 1e-14)
    rhs_g = np.where(eq, lbg1 - g, (GL * shift(lbg0, lbg1) + GU * shift(ubg0, ubg1)) / Sg)
    jr, jc, jv = _triplets(ev.jac_g(w0))
    hr, hc, hv = _triplets(ev.hess_lag(w0, 1.0, lg0))  # upper triangle
    off = hr != hc
    r_dual = ev.grad_f(w0) + np.bincount(jc, weights=jv * lg0[jr], minlength=n) + lx0
    h_dw = (np.bincount(hr, weights=hv * dw_fix[hc], minlength=n)
            + np.bincount(hc[off], weights=hv[off] * dw_fix[hr[off]], minlength=n))
    rhs_x = -r_dual - h_dw + SL * dlb + SU * dub
    rhs_g = rhs_g - np.bincount(jr, weights=jv * dw_fix[jc], minlength=m)
    free = np.nonzero(~fixed)[0]
    pos = np.full(n, -1, np.int64)
    pos[free] = np.arange(free.size)
    rows_kept = np.nonzero(eq | (GL + GU > SIGMA_MIN))[0]
    rpos = np.full(m, -1, np.int64)
    rpos[rows_kept] = np.arange(rows_kept.size)
    nf, ma = free.size, rows_kept.size
    kh = (pos[hr] >= 0) & (pos[hc] >= 0)
    kj = (pos[jc] >= 0) & (rpos[jr] >= 0)
    kho = kh & off
    rows = [pos[hr[kh]], pos[hc[kho]], np.arange(nf), nf + rpos[jr[kj]], pos[jc[kj]], nf + np.arange(ma)]
    cols = [pos[hc[kh]], pos[hr[kho]], np.arange(nf), pos[jc[kj]], nf + rpos[jr[kj]], nf + np.arange(ma)]
    diag_g = np.where(eq, 0.0, -1.0 / Sg)[rows_kept] - 1e-10
    vals = [hv[kh], hv[kho], (SL + SU)[free] + reg, jv[kj], jv[kj], diag_g]
    K = sparse_dm(nf + ma, nf + ma, np.concatenate(rows), np.concatenate(cols), np.concatenate(vals))
    rhs = np.concatenate([rhs_x[free], rhs_g[rows_kept]])
    sol = np.asarray(ca.Linsol("kkt", "ldl", K.sparsity()).solve(K, ca.DM(rhs))).reshape(-1)
    resid = float(np.max(np.abs(np.asarray(ca.mtimes(K, ca.DM(sol))).reshape(-1) - rhs)))
    dw = dw_fix.copy()
    dw[free] = sol[:nf]
    dl = np.zeros(m)
    dl[rows_kept] = sol[nf:]
    dlx = (SL + SU) * dw - SU * dub - SL * dlb
    return dw, dl, dlx, time.perf_counter() - t0, resid


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("config", nargs="?", type=Path, default=ROOT / "configs" / "quickstart.toml")
    ap.add_argument("--mu", default="1e-5,1e-6", help="warm barrier starts to try")
    ap.add_argument("--reg", default="0,10", help="Hessian regularisations of the predictor to try")
    args = ap.parse_args()
    os.environ.setdefault("AEROKIT_TRACK_PATH", str(ROOT.parent / "shared" / "tracks"))
    from aerokit.core.config.load import load_config
    from aerokit.core.host.plugins import make_plugin_manager
    from aerokit.core.ocp.build import build_problem
    from aerokit.core.studies.run import run
    from aerokit.core.solve.ipopt import Solver

    plugins = make_plugin_manager()
    cfg0 = load_config(args.config, plugins.registry)
    base = run(cfg0, plugins)
    p0 = build_problem(cfg0, plugins)
    bb = base.parameter("brake_balance").value
    label = f"brake balance fixed at {bb + 0.01:.3f} (+0.01)"
    cfg1 = cfg0.with_value("powertrain.brake_balance", float(f"{bb + 0.01:.6f}"))  # the point, fixed
    p1 = build_problem(cfg1, plugins)
    solver = Solver(p1, cfg1.solver)
    ev = solver.evaluator
    w0 = base.warm_start["w"] / p1.scale
    lx0, lg0 = base.warm_start["lam_x"], base.warm_start["lam_g"]
    old, new = (p0.lbx, p0.ubx, p0.lbg, p0.ubg), (p1.lbx, p1.ubx, p1.lbg, p1.ubg)
    starts = {"no predictor (aerokit's warm start)": (np.clip(w0, p1.lbx, p1.ubx), lx0, lg0, "", "")}
    for reg in (float(r) for r in args.reg.split(",")):
        dw, dl, dlx, secs, resid = predictor_step(ev, w0, lx0, lg0, old, new, reg=reg)
        lg1, lx1 = lg0 + dl, lx0 + dlx
        lg1 = np.where(np.sign(lg1) != np.sign(lg0), 0.0, lg1)
        lx1 = np.where(np.sign(lx1) != np.sign(lx0), 0.0, lx1)
        starts[f"predictor, reg {reg:g}"] = (np.clip(w0 + dw, p1.lbx, p1.ubx), lx1, lg1, f"{secs:.2f}", f"{resid:.1e}")
    lines = ["## Parametric predictor before a warm design point (experiment)", "",
             f"Written by `python benchmarks/experiments/predictor.py {args.config.relative_to(ROOT).as_posix()}`: "
             f"the point '{label}' warm-started from the base optimum (lap {base.laptime:.3f} s), with and without "
             "one sIPOPT-style KKT predictor step (see the script's docstring). Iterations are deterministic; "
             "times are single runs.", "",
             "| start | predictor (s) | linear residual | infeasibility at start | warm mu_init | iterations | "
             "IPOPT (s) | objective | status |", "|---|---|---|---|---|---|---|---|---|"]
    for name, (w, lx, lg, secs, resid) in starts.items():
        inf = solver.primal_infeasibility(w, p1.lbg, p1.ubg)
        for mu in (float(x) for x in args.mu.split(",")):
            _, _, _, rec, _ = solver.solve(stage="point", w0=w, lbx=p1.lbx, ubx=p1.ubx, lbg=p1.lbg, ubg=p1.ubg,
                                           lam_x0=lx, lam_g0=lg, extra_options={"mu_init": mu})
            row = (f"| {name} | {secs} | {resid} | {inf:.3g} | {mu:g} | {rec.iterations} | {rec.wall_time:.1f} | "
                   f"{rec.objective:.6f} | {rec.return_status} |")
            print(row, flush=True)
            lines.append(row)
    write_section("predictor", lines)


if __name__ == "__main__":
    main()
