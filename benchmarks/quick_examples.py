"""Benchmark: the quick examples (configs/quick, one feature each on the 1.2 km quick-start circuit)
and the quick start itself, each solved several times in a fresh process as a user runs it, and
written to BENCHMARKS.md (wall time as the user waits for it, build and IPOPT time, iterations,
NLP size, peak memory, lap time; medians over the runs).

    python benchmarks/quick_examples.py [--runs 3]

Needs no track download. The machine is shared and noisy: medians, and compare as ratios within
one run of this script.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

from run_all import median, run_once

from _md import write_section

ROOT = Path(__file__).resolve().parents[1]
CASES = {
    "quickstart": ("configs/quickstart.toml", "static wings (the quick start)"),
    "energy": ("configs/quick/quickstart-energy.toml", "regeneration and a 1.35 kWh budget"),
    "3d": ("configs/quick/quickstart-3d.toml", "3-D road: crest, dip, banked corners"),
    "adaptive": ("configs/quick/quickstart-adaptive.toml", "adaptive mesh, 2.5 to 20 m, one solve"),
    "active": ("configs/quick/quickstart-active.toml", "C4's devices: split front wing, tilting rear wing"),
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--only", default=",".join(CASES))
    args = ap.parse_args()
    lines = ["## Quick examples", "",
             f"Written by `python benchmarks/quick_examples.py --runs {args.runs}`: each config of `configs/quick` "
             "(and the quick start) solved in a fresh process by `aerokit run -q`; medians of "
             f"{args.runs} runs. Wall is what the user waits for, start-up of the process included.", "",
             "| config | what it shows | wall (s) | build (s) | IPOPT (s) | iterations | variables | peak RSS (MB) "
             "| lap (s) | status |", "|---|---|---|---|---|---|---|---|---|---|"]
    runs = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name in args.only.split(","):
            config, what = CASES[name]
            rows = [run_once(config, Path(tmp), i) for i in range(args.runs)]
            for i, row in enumerate(rows):
                print(f"{name} run {i + 1}/{args.runs}: {json.dumps(row)}", flush=True)
            runs[name] = rows
            ok = [r for r in rows if "iterations" in r]
            if not ok:
                lines.append(f"| `{config}` | {what} | failed | | | | | | | |")
                continue
            lines.append(f"| `{config}` | {what} | {median(ok, 'wall_s'):.1f} | {median(ok, 'build_s'):.1f} | "
                         f"{median(ok, 'ipopt_s'):.1f} | {median(ok, 'iterations'):.0f} | {ok[0]['n_variables']} | "
                         f"{median(ok, 'peak_rss_mb'):.0f} | {median(ok, 'laptime_s'):.3f} | {ok[0]['status']} |")
    lines += ["", "Individual runs (wall s): " + "; ".join(
        f"{n} " + ", ".join(f"{r['wall_s']:.1f}" if "iterations" in r else "failed" for r in rows)
        for n, rows in runs.items())]
    write_section("quick-examples", lines)


if __name__ == "__main__":
    main()
