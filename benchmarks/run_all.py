"""Benchmarks: solve the quick start and the study's C1 and C4 on Catalunya several times and write
BENCHMARKS.md (wall time, build time, IPOPT time split, iterations, NLP size, peak memory,
lap time; medians over the runs; machine and versions).

    python benchmarks/run_all.py [--runs 3] [--only quickstart,c1]

Each run is a fresh process (`aerokit run`), so build times include everything a user waits
for. The machine is shared and noisy: medians, and compare as ratios within one run of this
script. Needs AEROKIT_TRACK_PATH (or ../shared/tracks beside the repository) for Catalunya.
"""

from __future__ import annotations

import argparse
import json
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
CASES = {
    "quickstart": ("configs/quickstart.toml", "quick start: generated 1.2 km circuit, C1 car, 10 m"),
    "c1": ("configs/paper/c1.toml", "C1 (static wings) on Catalunya, 10 m"),
    "c4": ("configs/paper/c4.toml", "C4 (split front wing, tilting rear wing) on Catalunya, 10 m"),
    "c1_constant": ("configs/paper/c1-constant.toml", "C1 on Catalunya, 10 m, piecewise-constant controls (the earlier "
                    "default)"),
    "c1_fast": ("configs/paper/c1-fast.toml", "C1 on Catalunya, 20 m"),
}


def run_once(config: str, tmp: Path, idx: int) -> dict:
    from aerokit import read_result

    out = tmp / f"{Path(config).stem}-{idx}.h5"
    report = tmp / f"{Path(config).stem}-{idx}.json"
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "_child.py"), str(report), "run", config,
                           "-o", str(out), "--overwrite", "-q"], cwd=ROOT, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    rep = json.loads(report.read_text()) if report.exists() else {"exit_code": proc.returncode, "peak_rss_mb": None}
    if not out.exists():
        return {"ok": False, "wall_s": wall, "error": proc.stderr[-2000:]}
    r = read_result(out)
    st = r.solver
    fun = sum(s.function_time for s in st.stages)
    return {"ok": st.success, "wall_s": wall, "run_wall_s": st.wall_time, "build_s": st.build_time,
            "ipopt_s": st.solve_time, "ipopt_functions_s": fun, "ipopt_linear_algebra_s": st.solve_time - fun,
            "iterations": st.iterations, "stages": " + ".join(f"{s.iterations}" for s in st.stages),
            "n_variables": st.n_variables, "n_constraints": st.n_constraints, "peak_rss_mb": rep["peak_rss_mb"],
            "laptime_s": r.laptime, "status": st.return_status,
            "parameters": {p.name: round(p.value, 4) for p in r.parameters}}


def median(rows, key):
    vals = [r[key] for r in rows if r.get(key) is not None]
    return statistics.median(vals) if vals else float("nan")


def write_markdown(results: dict, info: list, runs: int) -> str:
    lines = ["## Solves", "",
             "Written by `python benchmarks/run_all.py`. Each figure is the median of "
             f"{runs} fresh-process runs of `aerokit run`; individual runs are listed below it.", "",
             "Machine:", "", *info, "",
              "| case | wall (s) | build (s) | IPOPT (s) | of which functions (s) | of which linear algebra (s) "
              "| iterations (stages) | variables | constraints | peak RSS (MB) | lap time (s) | status |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, rows in results.items():
        ok = [r for r in rows if "iterations" in r]
        if not ok:
            lines.append(f"| {name} | failed | | | | | | | | | | {rows[0].get('error', '')[:80]} |")
            continue
        lines.append(
            f"| {CASES[name][1]} | {median(ok, 'wall_s'):.1f} | {median(ok, 'build_s'):.1f} | "
            f"{median(ok, 'ipopt_s'):.1f} | {median(ok, 'ipopt_functions_s'):.1f} | "
            f"{median(ok, 'ipopt_linear_algebra_s'):.1f} | {median(ok, 'iterations'):.0f} ({ok[0]['stages']}) | "
            f"{ok[0]['n_variables']} | {ok[0]['n_constraints']} | {median(ok, 'peak_rss_mb'):.0f} | "
            f"{median(ok, 'laptime_s'):.3f} | {ok[0]['status']} |")
    lines += ["", "### Individual runs", ""]
    for name, rows in results.items():
        lines.append(f"- {name}:")
        for r in rows:
            if "iterations" in r:
                lines.append(f"  - wall {r['wall_s']:.1f} s, {r['iterations']} iterations ({r['stages']}), "
                             f"lap {r['laptime_s']:.3f} s, peak {r['peak_rss_mb']:.0f} MB, "
                             f"parameters {r['parameters']}")
            else:
                lines.append(f"  - failed after {r['wall_s']:.1f} s")
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--only", default=",".join(CASES))
    ap.add_argument("--output", default=str(ROOT / "BENCHMARKS.md"))
    args = ap.parse_args()
    os.environ.setdefault("AEROKIT_TRACK_PATH", str(ROOT.parent / "shared" / "tracks"))
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name in args.only.split(","):
            config = CASES[name][0]
            rows = []
            for i in range(args.runs):
                row = run_once(config, Path(tmp), i)
                print(f"{name} run {i + 1}/{args.runs}: {json.dumps(row)}", flush=True)
                rows.append(row)
            results[name] = rows
    update_section("solves", write_markdown(results, machine_lines(), args.runs), Path(args.output))
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
