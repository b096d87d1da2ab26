"""The 16-point setup sweep on Catalunya: a fixed rear-wing angle x brake balance on C1, solved by
`aerokit sweep` on a LocalCluster with 2 workers and again with --serial (one after another),
in one run of this script so the two times compare as a ratio.

    python benchmarks/sweep.py [--angles 4,6,8,10] [--balances 0.68,0.70,0.72,0.74] [--keep DIR]

Writes the "sweep" section of BENCHMARKS.md: wall time of each mode, the speed-up, iterations
per point (cold seed, warm points) and the lap-time table. One run of each mode: a full sweep is
about ten minutes here, so this figure is not a median of three.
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

ROOT = Path(__file__).resolve().parents[1]
C1 = ROOT / "configs" / "paper" / "c1.toml"


def sweep(file: Path, extra: list[str]) -> float:
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "aerokit", "sweep", str(file), "-q", *extra], cwd=ROOT,
                          capture_output=True, text=True)
    wall = time.perf_counter() - t0
    print(proc.stdout[-3000:], proc.stderr[-2000:], flush=True)
    return wall


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--angles", default="4,6,8,10")
    ap.add_argument("--balances", default="0.68,0.70,0.72,0.74")
    ap.add_argument("--keep", type=Path, default=None, help="keep the sweep outputs in DIR")
    ap.add_argument("--no-serial", action="store_true", help="skip the one-after-another run")
    args = ap.parse_args()
    os.environ.setdefault("AEROKIT_TRACK_PATH", str(ROOT.parent / "shared" / "tracks"))
    angles = [float(a) for a in args.angles.split(",")]
    balances = [float(b) for b in args.balances.split(",")]
    from aerokit.core.results.sweep_index import read_index

    tmp = Path(tempfile.mkdtemp(prefix="aerokit-sweep-"))
    walls, indexes = {}, {}
    modes = [("LocalCluster, 2 workers", ["--workers", "2"])] + ([] if args.no_serial else [("serial", ["--serial"])])
    for mode, extra in modes:
        out = tmp / mode.split(",")[0].lower()
        file = tmp / f"{out.name}.toml"
        file.write_text(f'config = "{C1.as_posix()}"\noutput = "{out.as_posix()}"\n\n[parameters]\n'
                        f'"devices.rear_wing.angle" = {angles}\n"powertrain.brake_balance" = {balances}\n')
        walls[mode] = sweep(file, extra)
        indexes[mode] = read_index(out / "index.csv")
        print(mode, f"{walls[mode]:.0f} s", flush=True)
    rows = indexes[modes[0][0]]
    n = len(rows)
    ok = [r for r in rows if r["status"] == "ok"]
    seed_it = [r["iterations"] for r in ok if not r["warm_started_from"]]
    warm_it = [r["iterations"] for r in ok if r["warm_started_from"]]
    warm_wall = [r["wall_s"] for r in ok if r["warm_started_from"]]
    builds = [r.get("build_s") for r in ok]
    builds = [b for b in builds if isinstance(b, (int, float))]
    lines = ["## Sweep on a LocalCluster", "",
             f"Written by `python benchmarks/sweep.py`: C1 on Catalunya at 10 m, the rear wing fixed at "
             f"{', '.join(f'{a:g}' for a in angles)} deg x brake balance {', '.join(f'{b:g}' for b in balances)} "
             f"({n} points), `aerokit sweep` in a fresh process per mode, one run each in the same session "
             "(a sweep takes minutes; compare the modes as a ratio). The serial run uses the same warm-start "
             "strategy, one point after another.", "",
             "| mode | wall (s) | points ok | speed-up |", "|---|---|---|---|"]
    base = walls.get("serial")
    for mode, _ in modes:
        ok_m = sum(r["status"] == "ok" for r in indexes[mode])
        sp = f"{base / walls[mode]:.2f}x" if base else "-"
        lines.append(f"| {mode} | {walls[mode]:.0f} | {ok_m}/{n} | {sp} |")
    lines += ["", f"Per point (cluster run): {len(seed_it)} point(s) start cold ({', '.join(map(str, seed_it))} "
              f"iterations); the other {len(warm_it)} start from their nearest solved neighbour (warm_mu_init 1e-4): "
              f"median {statistics.median(warm_it):.0f} "
              f"iterations (range {min(warm_it)}-{max(warm_it)}), median {statistics.median(warm_wall):.0f} s wall "
              "each while both workers run." if warm_it else "",
              "" if not builds else f"Build per point (problem, functions, starting point): {max(builds):.1f} s at "
              f"most, median {statistics.median(builds):.1f} s; a worker reuses the NLP functions of the points it "
              "solved before when only bounds differ (FunctionCache).", "",
              "| rear wing (deg) | " + " | ".join(f"bb {b:g}" for b in balances) + " |",
              "|---|" + "---|" * len(balances)]
    for a in angles:
        cells = []
        for b in balances:
            r = next((r for r in rows if r["devices.rear_wing.angle"] == a and r["powertrain.brake_balance"] == b),
                     None)
            cells.append(f"{r['laptime_s']:.3f}" if r and r["status"] == "ok" else (r["status"] if r else "-"))
        lines.append(f"| {a:g} | " + " | ".join(cells) + " |")
    lines += ["", "Lap times in s. Machine:", "", *machine_lines()]
    update_section("sweep", "\n".join(lines))
    print("\n".join(lines))
    if args.keep:
        shutil.copytree(tmp, args.keep, dirs_exist_ok=True)
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
