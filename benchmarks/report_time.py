"""Time `aerokit report` for one result (median of 3 fresh processes) and print the figure.

    python benchmarks/report_time.py RESULT.h5 [--baseline B.h5] [--runs 3]

Each run is a new `aerokit report` process writing into a temporary folder, so the time is what a
user waits for: start-up, reading the files, the analysis, every figure and the HTML. Target:
under 10 s for one Catalunya result against a baseline. Prints the result; it does not write
BENCHMARKS.md.
"""

from __future__ import annotations

import argparse
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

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
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, Python "
          f"{platform.python_version()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
