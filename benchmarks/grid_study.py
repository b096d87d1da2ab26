"""Grid study (the paper's Figure 6) written to BENCHMARKS.md, for each control parametrisation.

    python benchmarks/grid_study.py [CONFIG] [--steps 20,10,5,2.5] [--controls constant,linear] [--reuse]

For each parametrisation runs `aerokit convergence` on CONFIG with `[grid] controls = ...`
(coarse to fine, each step warm-started from the previous one), keeps the JSON rows in
benchmarks/data/grid_<config>_<controls>.json, and writes the section "grid_study" (quick start)
or "grid_study_<config>". --reuse takes the stored JSON instead of solving again. The finest
step of each parametrisation is its reference; the last column compares with the finest linear run.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _md import write_section  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "benchmarks" / "data"


def solve(config: Path, controls: str, steps: str) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        cfg = Path(tmp) / f"{config.stem}.toml"
        cfg.write_text(f'extends = "{config.resolve().as_posix()}"\n[grid]\ncontrols = "{controls}"\n')
        proc = subprocess.run([sys.executable, "-m", "aerokit", "convergence", str(cfg), "--steps", steps,
                               "-o", tmp, "--json", "-q"], capture_output=True, text=True, cwd=ROOT)
        if not proc.stdout.strip():
            raise SystemExit(f"aerokit convergence failed:\n{proc.stderr[-3000:]}")
        return json.loads(proc.stdout)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("config", nargs="?", default=str(ROOT / "configs" / "quickstart.toml"))
    ap.add_argument("--steps", default="20,10,5,2.5")
    ap.add_argument("--controls", default="constant,linear")
    ap.add_argument("--reuse", action="store_true", help="use the stored JSON rows, do not solve")
    ap.add_argument("--note", default="", help="a sentence on how the runs were made (e.g. what shared the machine)")
    args = ap.parse_args()
    os.environ.setdefault("AEROKIT_TRACK_PATH", str(ROOT.parent / "shared" / "tracks"))
    config = Path(args.config)
    DATA.mkdir(exist_ok=True)
    runs = {}
    for controls in args.controls.split(","):
        store = DATA / f"grid_{config.stem}_{controls}.json"
        if args.reuse:
            runs[controls] = json.loads(store.read_text())
        else:
            runs[controls] = solve(config, controls, args.steps)
            store.write_text(json.dumps(runs[controls], indent=1))
        print(controls, "done", flush=True)
    ref = None
    if "linear" in runs:
        ok = [r for r in runs["linear"]["rows"] if r.get("success")]
        ref = min(ok, key=lambda r: r["step_m"])["laptime_s"] if ok else None
    section = "grid_study" if config.stem == "quickstart" else f"grid_study_{config.stem}"
    lines = [f"## Grid study: {config.name}", "",
             f"Written by `python benchmarks/grid_study.py {config.relative_to(ROOT) if config.is_absolute() else config} "
             f"--steps {args.steps} --controls {args.controls}` (`aerokit convergence`, each step solved from the "
             "previous one's solution; wall times are single runs). `vs finest` compares with the finest step of the "
             "same control parametrisation; `vs best` with the finest linear-control solution. Eq. (43) is weighted "
             "per metre (`grid.reg_reference_step`), so every step solves the same problem. " + args.note, "",
             "| controls | step (m) | intervals | variables | iterations | wall (s) | lap time (s) | vs finest (%) | "
             "vs best (%) | dynamics defect | status |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for controls, data in runs.items():
        for r in data["rows"]:
            if "laptime_s" not in r:
                lines.append(f"| {controls} | {r['step_m']:g} | | | | | | | | | failed: {r.get('error', '')[:80]} |")
                continue
            best = f"{100 * (r['laptime_s'] - ref) / ref:+.3f}" if ref else ""
            lines.append(f"| {controls} | {r['step_m']:g} | {r['intervals']} | {r['variables']} | {r['iterations']} | "
                         f"{r['wall_time_s']:.1f} | {r['laptime_s']:.3f} | {r.get('laptime_diff_percent', 0.0):+.3f} | "
                         f"{best} | {r.get('dynamics_defect') or 0:.2g} | "
                         f"{'converged' if r['success'] else 'NOT converged'} |")
    write_section(section, lines)


if __name__ == "__main__":
    main()
