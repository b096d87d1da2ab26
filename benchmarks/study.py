"""The four-configuration study on Catalunya (paper Tables 6 and 7), timed, and the sensitivity of
the C4-C1 lap-time gain to the modelling choices the paper leaves open.

    python benchmarks/study.py study [--runs 3] [--modes warm,cold]
    python benchmarks/study.py sensitivity [--variants rolling_0015,steer_rate_02,...]
    python benchmarks/study.py table RESULT_DIR...   # Tables 6/7 from finished studies

`study` runs `aerokit study configs/paper/c1..c4.toml` in fresh processes, with the default warm
start (each configuration from the fastest finished one) and with --no-warm-start, and writes
the whole-study wall time (median), Tables 6 and 7 beside the paper's to BENCHMARKS.md.
`sensitivity` solves C1 and C4 (C4 warm-started from C1, as in the study) once per variant: each
variant extends the paper configs with one changed setting. Needs AEROKIT_TRACK_PATH (or
../shared/tracks beside the repository).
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
from _md import write_section  # noqa: E402

from aerokit.core.results.sign import difference, percent_difference  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = [ROOT / "configs" / "paper" / f"c{i}.toml" for i in range(1, 5)]
PAPER6 = {"C1": (120.196, [32.953, 45.085, 42.158]), "C2": (119.502, [32.721, 44.795, 41.986]),
          "C3": (119.452, [32.701, 44.772, 41.979]), "C4": (119.281, [32.649, 44.703, 41.928])}
PAPER7 = {"C1": (0.677, 0.727, 0.462), "C2": (0.667, 0.739, 0.470), "C3": (0.666, 0.741, 0.472),
          "C4": (0.665, 0.740, 0.475)}
SETUP = ("brake_balance", "torque_split", "roll_stiffness_split")

# name -> (what changes, TOML appended to both c1 and c4)
VARIANTS = {
    "default": ("as shipped (C_f 0.012, 0.1 rad/s, Table 5 weights, margin 0, 10 m, linear controls, moment balance)",
                ""),
    "controls_constant": ("piecewise-constant controls (the earlier default)", "[grid]\ncontrols = \"constant\"\n"),
    "rolling_0015": ("rolling resistance C_f 0.015", "[vehicle]\nrolling_resistance = 0.015\n"),
    "steer_rate_02": ("steering-rate limit 0.2 rad/s", "[vehicle.steering]\nrate_limit = 0.2\n"),
    "steer_reg_0": ("no steering regularisation (r1 = r2 = 0)",
                    "[vehicle.steering]\nregularisation = [0.0, 0.0, 0.0]\n"),
    "margin_05": ("track margin 0.5 m beyond half the car's width", "[vehicle]\nedge_margin = 0.5\n"),
    "grid_20": ("grid step 20 m", "[grid]\nstep = 20.0\n"),
    "lt_paper": ("load transfer Eqs. (20)-(21) as printed", "[vehicle.load_transfer]\nmodel = \"paper\"\n"),
    "no_slip_limit": ("tyre slips not limited to the force peaks", "[tyre]\nlimit_slip_to_peak = false\n"),
}


def aerokit_study(configs, out: Path, warm: bool) -> tuple[float, dict | None, str]:
    cmd = [sys.executable, "-m", "aerokit", "study", *map(str, configs), "-o", str(out), "--overwrite", "--json"]
    if not warm:
        cmd.append("--no-warm-start")
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    try:
        return wall, json.loads(proc.stdout), proc.stderr[-1500:]
    except json.JSONDecodeError:
        return wall, None, proc.stderr[-1500:]


def tables(data: dict) -> list[str]:
    lines = ["| config | sector 1 (s) | sector 2 (s) | sector 3 (s) | lap (s) | Δ (s) | Δ (%) | paper lap (s) "
             "| paper Δ (s) | iterations | solve wall (s) | status |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    base_paper = PAPER6["C1"][0]
    for i, row in enumerate(data["table6"]):
        key = f"C{i + 1}"
        plap = PAPER6.get(key, (float("nan"),))[0]
        sec = row["sector_times_s"] + [float("nan")] * (3 - len(row["sector_times_s"]))
        lines.append(f"| {row['configuration']} | {sec[0]:.3f} | {sec[1]:.3f} | {sec[2]:.3f} | {row['laptime_s']:.3f} "
                     f"| {row['delta_s']:.3f} | {row['delta_percent']:.2f} | {plap:.3f} | {difference(plap, base_paper):.3f} "
                     f"| {row.get('iterations', '')} | {row.get('wall_time_s', float('nan')):.0f} "
                     f"| {row.get('status', '')} |")
    lines += ["", "| config | brake balance | paper | torque split | paper | roll-stiffness split | paper "
              "| devices |", "|---|---|---|---|---|---|---|---|"]
    for i, row in enumerate(data["table7"]):
        p = PAPER7.get(f"C{i + 1}", (float("nan"),) * 3)
        vals = [row.get(k) for k in SETUP]
        devices = "; ".join(f"{k}: {v}" for k, v in data["table6"][i]["devices"].items())
        lines.append(f"| {row['configuration']} | " + " | ".join(
            f"{v:.3f} | {q:.3f}" if v is not None else f"- | {q:.3f}" for v, q in zip(vals, p)) + f" | {devices} |")
    return lines


def cmd_study(args):
    modes = args.modes.split(",")
    walls = {m: [] for m in modes}
    last = {}
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(args.out) if args.out else Path(tmp)
        for i in range(args.runs):
            for mode in modes:
                wall, data, err = aerokit_study(CONFIGS, base / f"{mode}{i}", mode == "warm")
                ok = data is not None and all(r["success"] for r in data["table6"])
                print(f"{mode} run {i + 1}: {wall:.0f} s, ok={ok}", flush=True)
                if data is None:
                    print(err, file=sys.stderr)
                walls[mode].append((wall, ok))
                if data is not None:
                    last[mode] = data
    lines = ["## Four-configuration study (Tables 6 and 7)", "",
             f"Written by `python benchmarks/study.py study --runs {args.runs}`: `aerokit study "
             "configs/paper/c1.toml ... c4.toml` on Catalunya at 10 m, each run a fresh process.", "",
             "| mode | study wall time, median (s) | runs (s) | all converged |", "|---|---|---|---|"]
    for mode, rows in walls.items():
        label = "warm start (default)" if mode == "warm" else "no warm start (--no-warm-start)"
        lines.append(f"| {label} | {statistics.median(w for w, _ in rows):.0f} | "
                     f"{', '.join(f'{w:.0f}' for w, _ in rows)} | {all(ok for _, ok in rows)} |")
    for mode, data in last.items():
        lines += ["", f"### Tables 6 and 7, {mode} start (last run)", "", *tables(data)]
    write_section("study", lines)


def cmd_sensitivity(args):
    names = args.variants.split(",") if args.variants else list(VARIANTS)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            desc, extra = VARIANTS[name]
            controls = "constant" if 'controls = "constant"' in extra else "linear"
            d = (Path(args.out) if args.out else Path(tmp)) / name
            d.mkdir(parents=True, exist_ok=True)
            cfgs = []
            for c in (CONFIGS[0], CONFIGS[3]):
                f = d / c.name
                f.write_text(f'extends = ["{c.as_posix()}"]\n\n{extra}')
                cfgs.append(f)
            wall, data, err = aerokit_study(cfgs, d / "out", True)
            if data is None:
                print(f"{name}: failed\n{err}", flush=True)
                rows.append((name, desc, None, wall, controls))
                continue
            c1, c4 = data["table6"]
            rows.append((name, desc, (c1, c4), wall, controls))
            print(f"{name}: C1 {c1['laptime_s']:.3f} C4 {c4['laptime_s']:.3f} Δ {c4['delta_s']:.3f} ({wall:.0f} s)",
                  flush=True)
    # keep the rows of earlier invocations (one variant can be re-run alone): benchmarks/data/
    store = ROOT / "benchmarks" / "data" / "sensitivity.json"
    store.parent.mkdir(parents=True, exist_ok=True)
    kept = json.loads(store.read_text()) if store.exists() else []
    ran = {name for name, *_ in rows}
    merged = [r for r in kept if r[0] not in ran] + [list(r) for r in rows]
    merged.sort(key=lambda r: list(VARIANTS).index(r[0]) if r[0] in VARIANTS else len(VARIANTS))
    store.write_text(json.dumps(merged, indent=1))
    # rows stored before linear controls became the default (4 fields) were solved with constant ones
    rows = [tuple(r) if len(r) == 5 else (*r, "constant") for r in merged]
    lines = ["## Sensitivity of the C4 gain to open modelling choices", "",
             f"Written by `python benchmarks/study.py sensitivity`: C1 and C4 on Catalunya (C4 warm-started from C1, "
             "as `aerokit study` does), one setting changed per row; Δ is C4 − C1 (negative: C4 faster). Paper: Δ = −0.915 s (−0.76 %). `controls` is the "
             "control parametrisation the row was solved with: rows measured before linear controls became the default "
             "changed one setting from the piecewise-constant default (compare them with `controls_constant`).", "",
             "| variant | change | controls | C1 lap (s) | C4 lap (s) | Δ C4 vs C1 (s) | Δ (%) | iterations C1 / C4 | "
             "converged | wall (s) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for name, desc, pair, wall, controls in rows:
        if pair is None:
            lines.append(f"| {name} | {desc} | {controls} | failed | | | | | no | {wall:.0f} |")
            continue
        c1, c4 = pair
        lines.append(f"| {name} | {desc} | {controls} | {c1['laptime_s']:.3f} | {c4['laptime_s']:.3f} | "
                     f"{difference(c4['laptime_s'], c1['laptime_s']):.3f} | "
                     f"{percent_difference(c4['laptime_s'], c1['laptime_s']):.2f} | {c1.get('iterations')} / {c4.get('iterations')} | "
                     f"{c1['success'] and c4['success']} | {wall:.0f} |")
    write_section("sensitivity", lines)


def cmd_table(args):
    for d in args.dirs:
        files = [f for f in (Path(d) / f"c{i}.h5" for i in range(1, 5)) if f.exists()]
        proc = subprocess.run([sys.executable, "-m", "aerokit", "compare", *map(str, files), "--json"],
                              cwd=ROOT, capture_output=True, text=True, check=True)
        print("\n".join(tables(json.loads(proc.stdout))))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("study")
    s.add_argument("--runs", type=int, default=3)
    s.add_argument("--modes", default="warm,cold")
    s.add_argument("--out", default="", help="keep the result files in this folder (default: a temporary one)")
    s.set_defaults(fn=cmd_study)
    v = sub.add_parser("sensitivity")
    v.add_argument("--variants", default="")
    v.add_argument("--out", default="", help="keep the result files in this folder (default: a temporary one)")
    v.set_defaults(fn=cmd_sensitivity)
    t = sub.add_parser("table")
    t.add_argument("dirs", nargs="+")
    t.set_defaults(fn=cmd_table)
    args = ap.parse_args()
    os.environ.setdefault("AEROKIT_TRACK_PATH", str(ROOT.parent / "shared" / "tracks"))
    args.fn(args)


if __name__ == "__main__":
    main()
