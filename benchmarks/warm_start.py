"""Warm-started design points: re-solve C1 on Catalunya with one design parameter changed, from
the C1 solution (primal and dual), as a setup sweep does.

    python benchmarks/warm_start.py [--base RESULT.h5] [--runs 3]

Without --base, C1 is solved first (cold). Each design point is a config extending
configs/paper/c1.toml with one parameter fixed; `aerokit run --init BASE` solves it in a fresh
process. Writes the "warm_start" section of BENCHMARKS.md: iterations, IPOPT time and whole-run
wall time (median of the runs), against the cold solve.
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
from _md import machine_lines, update_section  # noqa: E402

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

        b = read_result(base)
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
            rows.append((label, ok))
    lines = ["## Warm-started design points", "",
             f"Written by `python benchmarks/warm_start.py --runs {args.runs}`: C1 on Catalunya at 10 m re-solved "
             "with one design parameter fixed at a new value, from the C1 solution (`aerokit run --init`, primal "
             "and dual values), each run a fresh process. Medians.", "",
             "| design point | iterations | IPOPT (s) | whole run wall (s) | lap time (s) | status |",
             "|---|---|---|---|---|---|"]
    if cold is not None and cold[1] is not None:
        r = cold[1]
        lines.append(f"| cold C1 (reference) | {r.solver.iterations} | {r.solver.solve_time:.1f} | {cold[0]:.1f} | "
                     f"{r.laptime:.3f} | {r.solver.return_status} |")
    for label, ok in rows:
        if not ok:
            lines.append(f"| {label} | failed | | | | |")
            continue
        its = statistics.median(r.solver.iterations for _, r in ok)
        ip = statistics.median(r.solver.solve_time for _, r in ok)
        wall = statistics.median(w for w, _ in ok)
        lap = statistics.median(r.laptime for _, r in ok)
        lines.append(f"| {label} | {its:.0f} | {ip:.1f} | {wall:.1f} | {lap:.3f} | {ok[0][1].solver.return_status} |")
    lines += ["", "Machine:", "", *machine_lines()]
    update_section("warm_start", "\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
