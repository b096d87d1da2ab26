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


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--base", type=Path, default=None)
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()
    os.environ.setdefault("AEROKIT_TRACK_PATH", str(ROOT.parent / "shared" / "tracks"))
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        base = args.base
        cold = None
        if base is None:
            base = tmp / "c1.h5"
            wall, r = aerokit_run(C1, base)
            cold = (wall, r)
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
        bb = b.parameter("brake_balance").value
        rw = b.parameter("rear_wing.angle").value
        points = {
            f"brake balance fixed at {bb + 0.01:.3f} (+0.01)": f"[powertrain]\nbrake_balance = {bb + 0.01:.6f}\n",
            f"rear wing fixed at {rw + 1.0:.2f} deg (+1)": (
                '[[devices]]\nname = "rear_wing"\nangle = ' + f"{rw + 1.0:.6f}\n"),
        }
        rows = []
        for label, extra in points.items():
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
    lines = ["## Warm-started design points", "",
             f"Written by `python benchmarks/warm_start.py --runs {args.runs}`: C1 on Catalunya at 10 m re-solved "
             "with one design parameter fixed at a new value, from the C1 solution (`aerokit run --init`, primal "
             "and dual values), each run a fresh process; and the same re-solve in one long-lived process that "
             "built the C1 problem before (`run(..., cache=FunctionCache())`, as a sweep worker does: bounds "
             "swapped, functions reused). Medians.", "",
             "| design point | iterations | IPOPT (s) | whole run wall (s) | in one process: wall (s) | of which "
             "build (s) | lap time (s) | status |",
             "|---|---|---|---|---|---|---|---|"]
    if cold is not None and cold[1] is not None:
        r = cold[1]
        lines.append(f"| cold C1 (reference) | {r.solver.iterations} | {r.solver.solve_time:.1f} | {cold[0]:.1f} | | | "
                     f"{r.laptime:.3f} | {r.solver.return_status} |")
    for label, ok, inproc in rows:
        if not ok:
            lines.append(f"| {label} | failed | | | | | | |")
            continue
        its = statistics.median(r.solver.iterations for _, r in ok)
        ip = statistics.median(r.solver.solve_time for _, r in ok)
        wall = statistics.median(w for w, _ in ok)
        lap = statistics.median(r.laptime for _, r in ok)
        in_wall = statistics.median(w for w, _ in inproc)
        in_build = statistics.median(r.solver.build_time for _, r in inproc)
        lines.append(f"| {label} | {its:.0f} | {ip:.1f} | {wall:.1f} | {in_wall:.1f} | {in_build:.2f} | {lap:.3f} | "
                     f"{ok[0][1].solver.return_status} |")
    write_section("warm_start", lines)


if __name__ == "__main__":
    main()
