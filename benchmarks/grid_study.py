"""Grid study (the paper's Figure 6) written to BENCHMARKS.md.

    python benchmarks/grid_study.py [CONFIG] [--steps 20,10,5,2.5] [--from-json FILE]

Runs `aerokit convergence CONFIG --steps ... --json` (coarse to fine, each step warm-started
from the previous one) and writes the "grid_study" section; --from-json takes the output of
such a run instead of solving again.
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
from _md import machine_lines, update_section  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("config", nargs="?", default=str(ROOT / "configs" / "quickstart.toml"))
    ap.add_argument("--steps", default="20,10,5,2.5")
    ap.add_argument("--from-json", type=Path)
    args = ap.parse_args()
    os.environ.setdefault("AEROKIT_TRACK_PATH", str(ROOT.parent / "shared" / "tracks"))
    if args.from_json:
        data = json.loads(args.from_json.read_text())
    else:
        with tempfile.TemporaryDirectory() as tmp:
            proc = subprocess.run([sys.executable, "-m", "aerokit", "convergence", args.config, "--steps", args.steps,
                                   "-o", tmp, "--json", "-q"], capture_output=True, text=True, cwd=ROOT)
            data = json.loads(proc.stdout)
    rows = data["rows"]
    name = Path(data["config"]).name
    lines = ["## Grid study", "",
             f"Written by `python benchmarks/grid_study.py` (`aerokit convergence {name} --steps {args.steps}`): "
             "each step solved from the previous one's solution. The finest step is the reference.", "",
             "| step (m) | intervals | variables | iterations | wall (s) | lap time (s) | vs finest (%) | "
             "dynamics defect | status |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if "laptime_s" not in r:
            lines.append(f"| {r['step_m']:g} | | | | | | | | failed: {r.get('error', '')[:80]} |")
            continue
        lines.append(f"| {r['step_m']:g} | {r['intervals']} | {r['variables']} | {r['iterations']} | "
                     f"{r['wall_time_s']:.1f} | {r['laptime_s']:.3f} | {r.get('laptime_diff_percent', 0.0):+.3f} | "
                     f"{r.get('dynamics_defect') or 0:.2g} | {'converged' if r['success'] else 'NOT converged'} |")
    lines += ["", "Machine:", "", *machine_lines()]
    update_section("grid_study", "\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
