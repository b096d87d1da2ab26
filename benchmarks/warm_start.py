"""Warm-started design points: re-solve C1 on Catalunya with one design parameter changed, from
the C1 solution (primal and dual), as a setup sweep does.

    python benchmarks/warm_start.py [--base RESULT.h5] [--runs 3]

Without --base, C1 is solved first (cold). Each design point is a config extending
configs/paper/c1.toml with one parameter fixed; `aerokit run --init BASE` solves it in a fresh
process. Each point is also re-solved inside one long-lived process that built the C1 problem
before (a FunctionCache, as a sweep worker does): no process start, no rebuilt functions.
Writes the "warm_start" section of BENCHMARKS.md: iterations, IPOPT time and whole-run wall
time (median of the runs), against the cold solve.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _md import write_section  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
C1 = ROOT / "configs" / "paper" / "c1.toml"


def aerokit_run(cfg: Path, out: Path, init: Path | None = None) -> tuple[float, object]:
    from aerokit import read_result

    cmd = [sys.executable, "-m", "aerokit", "run", str(cfg), "-o", str(out), "--overwrite", "-q"]
    if init is not None:
        cmd += ["--init", str(init)]
    t0 = time.perf_counter()
    subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    return wall, (read_result(out) if out.exists() else None)


def in_process(cfg_path: Path, base, plugins, cache) -> tuple[float, object]:
    """One warm re-solve through aerokit.core.studies.run.run in this process, reusing ``cache``."""
    from aerokit.core.config.load import load_config
    from aerokit.core.studies.run import run

    t0 = time.perf_counter()
    r = run(load_config(cfg_path, plugins.registry), plugins, init=base, cache=cache)
    return time.perf_counter() - t0, r


def design_points(base, cfg) -> dict[str, str]:
    """The design points of issue 32, each one value moved from the base optimum: label -> TOML lines."""
    def p(name):
        return base.parameter(name).value

    mu0 = cfg.tyre.config.mu0
    return {
        f"brake balance fixed at {p('brake_balance') + 0.01:.3f} (+0.01)":
            f"[powertrain]\nbrake_balance = {p('brake_balance') + 0.01:.6f}\n",
        f"torque split fixed at {p('torque_split') + 0.01:.3f} (+0.01)":
            f"[powertrain]\ntorque_split = {p('torque_split') + 0.01:.6f}\n",
        f"roll stiffness split fixed at {p('roll_stiffness_split') + 0.01:.3f} (+0.01)":
            f"[vehicle]\nroll_stiffness_split = {p('roll_stiffness_split') + 0.01:.6f}\n",
        f"rear wing fixed at {p('rear_wing.angle') + 1.0:.2f} deg (+1)":
            '[[devices]]\nname = "rear_wing"\nangle = ' + f"{p('rear_wing.angle') + 1.0:.6f}\n",
        f"front wing fixed at {p('front_wing.angle') - 1.0:.2f} deg (-1)":
            '[[devices]]\nname = "front_wing"\nangle = ' + f"{p('front_wing.angle') - 1.0:.6f}\n",
        f"tyre mu0 {mu0 * 1.01:.4f} (+1 %), setup optimised":
            f"[tyre]\nmu0 = {mu0 * 1.01:.6f}\n",
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--base", type=Path, default=None)
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()
    os.environ.setdefault("AEROKIT_TRACK_PATH", str(ROOT.parent / "shared" / "tracks"))
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        base = args.base
        colds = []
        for i in range(args.runs if base is None else 0):  # the cold reference, as often as the points
            out = tmp / f"c1_{i}.h5"
            colds.append(aerokit_run(C1, out))
            print("cold C1", f"{colds[-1][0]:.1f} s", flush=True)
            base = base or out
        from aerokit import read_result
        from aerokit.core.config.load import load_config
        from aerokit.core.host.plugins import make_plugin_manager
        from aerokit.core.ocp.build import build_problem
        from aerokit.core.solve.ipopt import Solver
        from aerokit.core.ocp.structured import FunctionCache

        b = read_result(base)
        plugins = make_plugin_manager()
        cache = FunctionCache()
        c1 = load_config(C1, plugins.registry)
        Solver(build_problem(c1, plugins), c1.solver, cache=cache)  # the long-lived process has built C1
        rows_points = design_points(b, c1)
        rows = []
        for label, extra in rows_points.items():
            cfg = tmp / "point.toml"
            cfg.write_text(f'extends = ["{C1.as_posix()}"]\n\n{extra}')
            runs = []
            for i in range(args.runs):
                wall, r = aerokit_run(cfg, tmp / f"p{i}.h5", init=base)
                runs.append((wall, r))
                print(label, f"{wall:.1f} s", r.solver.iterations if r else "failed", flush=True)
            ok = [(w, r) for w, r in runs if r is not None]
            inproc = []
            for i in range(args.runs):
                wall, r = in_process(cfg, b, plugins, cache)
                inproc.append((wall, r))
                print(label, "in process", f"{wall:.1f} s (build {r.solver.build_time:.2f} s)", r.solver.iterations,
                      flush=True)
            rows.append((label, ok, inproc))
    ok_cold = [(w, r) for w, r in colds if r is not None]
    cold_wall = statistics.median(w for w, _ in ok_cold) if ok_cold else None
    cold_it = statistics.median(r.solver.iterations for _, r in ok_cold) if ok_cold else None
    lines = ["## Warm-started design points", "",
             f"Written by `python benchmarks/warm_start.py --runs {args.runs}`: C1 on Catalunya at 10 m re-solved "
             "with one value moved from the C1 optimum (a design parameter fixed 0.01 or 1 deg away; or the tyre's "
             "mu0 1 % up with the setup still optimised), from the C1 solution (`aerokit run --init`, primal "
             "and dual values), each run a fresh process; and the same re-solve in one long-lived process that "
             "built the C1 problem before (`run(..., cache=FunctionCache())`, as a sweep worker does: bounds "
             "swapped, functions reused; a changed tyre builds its own). Medians; the cold reference is run as "
             "often as each point, in the same session.", "",
             "| design point | iterations | against cold | IPOPT (s) | whole run wall (s) | against cold | in one process: "
             "wall (s) | of which build (s) | lap time (s) | status |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    if ok_cold:
        r = ok_cold[0][1]
        ip = statistics.median(r.solver.solve_time for _, r in ok_cold)
        lines.append(f"| cold C1 (reference) | {cold_it:.0f} | 1.00 | {ip:.1f} | {cold_wall:.1f} | 1.00 | | | "
                     f"{r.laptime:.3f} | {r.solver.return_status} |")
    summary = []
    for label, ok, inproc in rows:
        if not ok:
            lines.append(f"| {label} | failed | | | | | | | | |")
            continue
        its = statistics.median(r.solver.iterations for _, r in ok)
        ip = statistics.median(r.solver.solve_time for _, r in ok)
        wall = statistics.median(w for w, _ in ok)
        lap = statistics.median(r.laptime for _, r in ok)
        in_wall = statistics.median(w for w, _ in inproc)
        in_build = statistics.median(r.solver.build_time for _, r in inproc)
        rel_it = f"{its / cold_it:.2f}" if cold_it else ""
        rel_wall = f"{wall / cold_wall:.2f}" if cold_wall else ""
        summary.append((its, wall, in_wall))
        lines.append(f"| {label} | {its:.0f} | {rel_it} | {ip:.1f} | {wall:.1f} | {rel_wall} | {in_wall:.1f} | "
                     f"{in_build:.2f} | {lap:.3f} | {ok[0][1].solver.return_status} |")
    if summary and cold_wall:
        its = statistics.median(x[0] for x in summary)
        wall = statistics.median(x[1] for x in summary)
        in_wall = statistics.median(x[2] for x in summary)
        lines += ["", f"Over the {len(summary)} points: median {its:.0f} iterations (target: at most 12), whole-run wall "
                  f"{wall / cold_wall:.2f} of the cold run's and {in_wall / cold_wall:.2f} in one process (target: at "
                  "most 0.25)."]
    write_section("warm_start", lines)


if __name__ == "__main__":
    main()
