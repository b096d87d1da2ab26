"""Time `aerokit report` for one result (median of 3 fresh processes) and print the figure.

    python benchmarks/report_time.py RESULT.h5 [--baseline B.h5] [--runs 3]

Each run is a new `aerokit report` process writing into a temporary folder, so the time is what a
user waits for: start-up, reading the files, the analysis, every figure and the HTML. Target:
under 10 s for one Catalunya result against a baseline. Prints the result and writes the
"report" section of BENCHMARKS.md.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _md import machine_lines, update_section  # noqa: E402

TARGET_S = 10.0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("result", type=Path)
    ap.add_argument("--baseline", type=Path)
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()
    exe = shutil.which("aerokit") or "aerokit"
    times = []
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.runs):
            out = Path(tmp) / f"report-{i}.html"
            cmd = [exe, "report", str(args.result), "-o", str(out)]
            if args.baseline:
                cmd += ["--baseline", str(args.baseline)]
            t0 = time.perf_counter()
            proc = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, "OMP_NUM_THREADS": "1"})
            dt = time.perf_counter() - t0
            if proc.returncode != 0:
                print(proc.stdout + proc.stderr, file=sys.stderr)
                return proc.returncode
            times.append(dt)
            size = out.stat().st_size
            print(f"run {i + 1}: {dt:.2f} s ({size / 1e6:.2f} MB)")
    med = statistics.median(times)
    what = args.result.name + (f" against {args.baseline.name}" if args.baseline else "")
    print(f"aerokit report {what}: median {med:.2f} s over {len(times)} runs "
          f"(min {min(times):.2f}, max {max(times):.2f}); target < {TARGET_S:.0f} s: "
          f"{'met' if med < TARGET_S else 'NOT met'}")
    update_section("report", "\n".join([
        "## HTML report", "",
        f"Written by `python benchmarks/report_time.py`: `aerokit report {what}` (the tables and the interactive figures, "
        f"one self-contained HTML file of {size / 1e6:.1f} MB), each run a fresh process.", "",
        "| runs | median (s) | min (s) | max (s) | target |", "|---|---|---|---|---|",
        f"| {len(times)} | {med:.2f} | {min(times):.2f} | {max(times):.2f} | < {TARGET_S:.0f} s: "
        f"{'met' if med < TARGET_S else 'NOT met'} |", "", "Machine:", "", *machine_lines()]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
