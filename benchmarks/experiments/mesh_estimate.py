"""Which per-interval estimate should drive the adaptive mesh's refinement (experiment)?

    python benchmarks/experiments/mesh_estimate.py [--config configs/quickstart.toml] [--step 20]
        [--rounds 3] [--fractions 0.5,0.8] [--uniform 10,5] [--reference 32.2476]

Solves once on the adaptive mesh's initial spacing, then, for each candidate estimate and bulk-marking
fraction, refines and re-solves (warm from the round before) ``--rounds`` times; the uniform steps are
solved cold beside them. Candidates: the IDAS re-integration defect (aerokit's), the controls' kinks
(the second difference of each control's mesh values, relative to its range: where a continuous
piecewise-linear control bends hard, at a drive/brake switch or an ABS-limited stop, a shorter
interval lets the optimum switch sooner), and the two combined (each normalised by its lap sum).
The re-integration defect measures how well each interval integrates the dynamics for its controls;
the lap-time error of a coarse mesh is mostly of the other kind, controls that cannot change fast
enough, which the defect does not see. The lap-time error against the reference, for the intervals
and the wall time each sequence costs, says which estimate finds the intervals that cost lap time.
Writes the section "mesh_estimate" of BENCHMARKS.md. Laps are deterministic: one run each.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks"))
from _md import write_section  # noqa: E402


def control_kinks(prob, res) -> np.ndarray:
    """(N,) per interval k: the largest, over the controls, of |U_{k-1} - 2 U_k + U_{k+1}| plus the same at
    k + 1, relative to the control's range (periodic over the lap)."""
    parts = prob.layout.unpack(np.asarray(res.warm_start["w"], float))
    u = parts["u"]  # (nu, N) mesh values
    spans = []
    for c in prob.model.controls:
        lo, hi = float(c.lower), float(c.upper)
        spans.append(hi - lo if np.isfinite(hi - lo) and hi > lo else max(float(np.abs(u).max()), 1.0))
    d2 = np.abs(np.roll(u, 1, axis=1) - 2 * u + np.roll(u, -1, axis=1)) / np.array(spans)[:, None]
    return np.max(d2 + np.roll(d2, -1, axis=1), axis=0)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--config", default=str(ROOT / "configs" / "quickstart.toml"))
    ap.add_argument("--step", type=float, default=20.0)
    ap.add_argument("--rounds", type=int, default=3, help="refinement rounds after the first solve")
    ap.add_argument("--fractions", default="0.5,0.8", help="refine_fraction values (bulk marking)")
    ap.add_argument("--uniform", default="10,5", help="uniform steps solved cold for comparison")
    ap.add_argument("--max-step", type=float, default=None, help="grid.max_step (default: the config's)")
    ap.add_argument("--reference", type=float, default=32.2476,
                    help="reference lap (s): the quick start at a uniform 1.25 m (BENCHMARKS.md, mesh accuracy)")
    args = ap.parse_args()
    os.environ.setdefault("AEROKIT_TRACK_PATH", str(ROOT.parent / "shared" / "tracks"))

    import attrs

    from aerokit.core.config.load import load_config
    from aerokit.core.host.plugins import make_plugin_manager
    from aerokit.core.ocp.assembler import assemble
    from aerokit.core.ocp.build import build_problem
    from aerokit.core.ocp.mesh import refine
    from aerokit.core.studies.run import _run_once, initial_mesh

    plugins = make_plugin_manager()
    cfg0 = load_config(args.config, plugins.registry)
    rows = []
    for step in [float(x) for x in args.uniform.split(",") if x]:
        cfg = attrs.evolve(cfg0, grid=attrs.evolve(cfg0.grid, step=step), sensitivities=())
        t0 = time.perf_counter()
        r = _run_once(cfg, plugins, sensitivities=False)
        rows.append((f"uniform {step:g} m (cold)", r.grid["intervals"], r.laptime, r.solver.iterations,
                     time.perf_counter() - t0))
        print(rows[-1], flush=True)
    longest = {"max_step": args.max_step} if args.max_step else {}
    cfg = attrs.evolve(cfg0, grid=attrs.evolve(cfg0.grid, mesh="adaptive", step=args.step, **longest), sensitivities=())
    g = cfg.grid
    base = build_problem(cfg, plugins)
    mesh1 = initial_mesh(cfg, base)
    t0 = time.perf_counter()
    r1 = _run_once(cfg, plugins, prob=assemble(base.model, base.track, g, mesh1), sensitivities=False)
    wall1 = time.perf_counter() - t0
    rows.append(("round 1 on the initial spacing (cold)", mesh1.N, r1.laptime, r1.solver.iterations, wall1))
    print(rows[-1], flush=True)

    def defect(prob, res):
        e = res.interval_error
        return np.nan_to_num(e, nan=np.nanmax(e))

    def combined(prob, res):
        a, b = defect(prob, res), control_kinks(prob, res)
        return a / a.sum() + b / b.sum()

    estimates = {"re-integration defect": defect, "control kinks": control_kinks, "defect + kinks": combined}
    for fraction in [float(x) for x in args.fractions.split(",")]:
        for name, fn in estimates.items():
            mesh, res, prob, total = mesh1, r1, None, wall1
            prob = assemble(base.model, base.track, g, mesh)
            for k in range(args.rounds):
                step = refine(mesh, fn(prob, res), fraction=fraction, min_step=g.min_step, max_step=g.max_step)
                mesh = step.mesh
                prob = assemble(base.model, base.track, g, mesh)
                t0 = time.perf_counter()
                res = _run_once(cfg, plugins, prob=prob, init=res, sensitivities=False)
                total += time.perf_counter() - t0
                rows.append((f"{name}, fraction {fraction:g}, round {k + 2} ({step.split} split, {step.merged} "
                             f"merged; wall of all rounds)", mesh.N, res.laptime, res.solver.iterations, total))
                print(rows[-1], flush=True)
    ref = args.reference
    title = "## Which estimate drives the mesh refinement (experiment)" + (
        f", max_step {args.max_step:g} m" if args.max_step else "")
    lines = [title, "",
             f"`python benchmarks/experiments/mesh_estimate.py --config {Path(args.config).name} --step {args.step:g} "
             f"--rounds {args.rounds} --fractions {args.fractions} --uniform '{args.uniform}'"
             + (f" --max-step {args.max_step:g}" if args.max_step else "") + "`: round 1 on the adaptive mesh's initial spacing "
             f"(initial step {args.step:g} m), then up to {args.rounds} rounds refined by each estimate with bulk "
             f"marking (min_step {g.min_step:g} m, max_step {g.max_step:g} m), each warm (primal) from the one "
             f"before; the uniform steps solved cold beside them. Error against {ref:.4f} s. Wall times are single "
             "runs on a shared machine (two other solves ran throughout); laps and iterations are deterministic.", "",
             "| solve | intervals | lap (s) | error (%) | iterations | wall (s) |", "|---|---|---|---|---|---|"]
    for name, n, lap, its, wall in rows:
        lines.append(f"| {name} | {n} | {lap:.4f} | {100 * (lap - ref) / ref:+.3f} | {its} | {wall:.1f} |")
    write_section("mesh_estimate" + (f"_max{args.max_step:g}" if args.max_step else ""), lines)


if __name__ == "__main__":
    main()
