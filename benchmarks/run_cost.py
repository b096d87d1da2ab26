"""What a cold run costs end to end, and how much of it is outside IPOPT.

    python benchmarks/run_cost.py [CONFIG ...] [--runs 3]

Each run is a fresh `aerokit run CONFIG -q` process (default: configs/paper/c1.toml). From its
result file and the process's own wall time the script splits the run into: IPOPT (every
stage), before IPOPT (problem, IPOPT setup and initial guess: the result's build time), after
IPOPT (sampling the solution) and the rest of the process (imports, configuration, plugin
loading, the checks between the collocation points, sensitivities, writing the file, the
console summary).
Writes the "run_cost" section of BENCHMARKS.md with medians over the runs.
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


def one_run(config: Path, out: Path) -> dict | None:
    from aerokit import read_result

    cmd = [sys.executable, "-m", "aerokit", "run", str(config), "-o", str(out), "--overwrite", "-q"]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0 or not out.exists():
        print(proc.stderr[-2000:], file=sys.stderr)
        return None
    r = read_result(out)
    s = r.solver
    return {"wall": wall, "ipopt": s.solve_time, "before": s.build_time,
            "after": s.wall_time - s.build_time - s.solve_time, "process": wall - s.wall_time,
            "outside": wall - s.solve_time, "iterations": s.iterations, "lap": r.laptime,
            "status": s.return_status}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("configs", nargs="*", type=Path, default=[ROOT / "configs" / "paper" / "c1.toml"])
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()
    os.environ.setdefault("AEROKIT_TRACK_PATH", str(ROOT.parent / "shared" / "tracks"))
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for cfg in args.configs:
            runs = []
            for i in range(args.runs):
                r = one_run(cfg, Path(tmp) / f"run{i}.h5")
                print(cfg.name, i, r, flush=True)
                if r is not None:
                    runs.append(r)
            rows.append((cfg, runs))
    names = " ".join(c.resolve().relative_to(ROOT).as_posix() for c in args.configs)
    lines = ["## A cold run end to end", "",
             f"Written by `python benchmarks/run_cost.py {names} --runs {args.runs}`: each run a fresh "
             "`aerokit run -q` process; medians. Before IPOPT: the problem, IPOPT's setup and the initial guess (the "
             "result's build time); after: sampling the solution; the rest of the process: imports, configuration, "
             "plugins, the checks between the collocation points, sensitivities, writing the result and the console "
             "summary. Outside IPOPT is the process's wall time less IPOPT's.", "",
             "| config | iterations | wall (s) | IPOPT (s) | outside IPOPT (s) | before (s) | after (s) | rest of the process (s) | "
             "lap (s) | converged |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for cfg, runs in rows:
        if not runs:
            lines.append(f"| {cfg.name} | failed | | | | | | | | 0/{args.runs} |")
            continue

        def med(k):
            return statistics.median(r[k] for r in runs)

        ok = sum(r["status"] == "Solve_Succeeded" for r in runs)
        lines.append(f"| {cfg.name} | {med('iterations'):.0f} | {med('wall'):.1f} | {med('ipopt'):.1f} | "
                     f"{med('outside'):.2f} | {med('before'):.2f} | {med('after'):.2f} | {med('process'):.2f} | "
                     f"{runs[0]['lap']:.3f} | {ok}/{args.runs} |")
    write_section("run_cost", lines)


if __name__ == "__main__":
    main()
