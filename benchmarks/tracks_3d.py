"""3-D circuits against the same circuits flattened (slope and banking set to zero).

    python benchmarks/tracks_3d.py [--repeats 3] [--out results/tracks3d] [--report-only]

Needs the 3-D track files on the search path (AEROKIT_TRACK_PATH, or ../shared/tracks-3d beside
the repository). Each run is `aerokit run` of a config in configs/tracks3d/ in a fresh process
(benchmarks/_child.py, for its peak memory), one at a time:

- C1 on catalunya_3d, 3-D and flat, ``--repeats`` times each, alternating: the solve-time ratio
  3-D / flat as medians;
- C4 on catalunya_3d, 3-D and flat, once each (laps are deterministic; C4 from aerokit's own
  initial guess, not warm-started from C1 as a study does);
- C1 on laguna_seca_3d and mugello_3d, 3-D and flat, once each.

The section "tracks_3d" of BENCHMARKS.md gets the laps, iterations, solve times, NLP sizes and
peak memory, the C4 gain on the 3-D and the flat track, and a corner table of Catalunya (corners
of aerokit.analysis.corners): where the 3-D lap gains or loses against the flat one, with the
slope and the banking there. Rows are kept in benchmarks/data/tracks_3d.json; ``--report-only``
rewrites the section from them and the kept result files.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _md import write_section  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ROOT / "configs" / "tracks3d"
STORE = ROOT / "benchmarks" / "data" / "tracks_3d.json"


def solve(config: str, out_dir: Path, tag: str) -> dict:
    from aerokit import read_result

    out = out_dir / f"{config}.h5"
    report = out_dir / f"{config}-{tag}.json"
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "_child.py"), str(report), "run",
                           str(CONFIGS / f"{config}.toml"), "-o", str(out), "--overwrite", "-q"],
                          capture_output=True, text=True, cwd=ROOT)
    wall = time.perf_counter() - t0
    row = {"config": config, "run": tag, "process_wall_s": wall}
    child = json.loads(report.read_text()) if report.exists() else {"exit_code": proc.returncode}
    row.update(child)
    if not out.exists() or child.get("exit_code"):
        row["status"] = "failed: " + (proc.stderr.strip().splitlines()[-1][:160] if proc.stderr.strip() else "?")
        return row
    r = read_result(out)
    st = r.solver
    row.update(status=st.return_status, success=st.success, valid=r.valid, iterations=st.iterations,
               laptime_s=r.laptime, solve_s=st.solve_time, build_s=st.build_time, wall_s=st.wall_time,
               n_variables=st.n_variables, n_constraints=st.n_constraints, length_m=float(r.track.length))
    return row


PLAN_C1 = ("c1-catalunya-3d", "c1-catalunya-flat")
PLAN_ONCE = ("c4-catalunya-3d", "c4-catalunya-flat", "c1-laguna-seca-3d", "c1-laguna-seca-flat",
             "c1-mugello-3d", "c1-mugello-flat")


def _median(rows, config, key):
    vals = [r[key] for r in rows if r["config"] == config and key in r]
    return statistics.median(vals) if vals else math.nan


def _one(rows, config):
    rs = [r for r in rows if r["config"] == config and "laptime_s" in r]
    return rs[-1] if rs else None


def corner_rows(res3d, flat, c4_3d=None, c4_flat=None) -> list[dict]:
    """Corners of the 3-D lap against the flat one, with the road's slope and banking over each."""
    from aerokit.analysis.corners import corner_table, segments, detect_corners

    corners = detect_corners(flat)
    rows = corner_table(res3d, flat, corners=corners)
    c4 = corner_table(c4_3d, c4_flat, corners=corners) if c4_3d is not None and c4_flat is not None else None
    tr = res3d.track
    L = tr.length
    for i, (row, (a, b)) in enumerate(zip(rows, segments(corners, L))):
        ss = np.linspace(row["start_m"], row["start_m"] + row["length_m"], 40) % L
        slope = np.degrees(np.interp(ss, tr.s, tr.slope, period=L))
        bank = np.degrees(np.interp(ss, tr.s, tr.banking, period=L))
        into = 1.0 if row["direction"] == "left" else -1.0
        row["slope_mean_deg"] = float(np.mean(slope))
        row["banking_into_deg"] = float(np.mean(-into * bank))  # left turn: right edge higher is banking into it
        sc = np.linspace(a, b, 80) % L
        row["segment_slope_deg"] = float(np.mean(np.degrees(np.interp(sc, tr.s, tr.slope, period=L))))
        if "normal_load_factor" in res3d.trajectory:
            row["load_factor_min"] = float(np.min(np.interp(ss, res3d.s, res3d["normal_load_factor"], period=L)))
            row["load_factor_mean"] = float(np.mean(np.interp(ss, res3d.s, res3d["normal_load_factor"], period=L)))
        if c4 is not None:
            row["c4_dt_segment_s"] = c4[i]["dt_segment_s"]
    return rows


def report(rows: list[dict], out_dir: Path, repeats: int) -> list[str]:
    from aerokit import read_result

    lines = ["## 3-D circuits against the same circuits flattened", "",
             f"Written by `python benchmarks/tracks_3d.py --repeats {repeats}`: configs/tracks3d/, each run "
             "`aerokit run` in a fresh process, one at a time, the 3-D track files of fastest-lap's database "
             "(../shared/tracks-3d) at the paper's 10 m grid; *flat* is the same file with slope and banking set "
             "to zero (`track.flat = true`: the same distances, widths and heading). C1 on Catalunya ran "
             f"{repeats} times each way, alternating (solve times: medians); every other run once (laps and "
             "iterations are deterministic). C4 starts from aerokit's own initial guess, not from C1 as a "
             "study does. Other work shared the machine's 2 cores: compare times as ratios within this table.",
             "", "| config | track | lap (s) | iterations | solve (s) | build (s) | variables | peak RSS (MB) | status |",
             "|---|---|---|---|---|---|---|---|---|"]
    for config in PLAN_C1 + PLAN_ONCE:
        rs = [r for r in rows if r["config"] == config and "laptime_s" in r]
        if not rs:
            failed = [r for r in rows if r["config"] == config]
            if failed:
                lines.append(f"| {config} | | | | | | | | {failed[-1].get('status', '?')} |")
            continue
        n = len(rs)
        solve = statistics.median(r["solve_s"] for r in rs)
        build = statistics.median(r["build_s"] for r in rs)
        its = sorted({r["iterations"] for r in rs})
        peak = max(r.get("peak_rss_mb", math.nan) for r in rs)
        label = f"median of {n}" if n > 1 else ""
        lines.append(f"| {config} | {rs[-1]['config'].split('-', 1)[1]} | {rs[-1]['laptime_s']:.3f} | "
                     f"{'/'.join(map(str, its))} | {solve:.1f}{' (' + label + ')' if label else ''} | {build:.1f} | "
                     f"{rs[-1]['n_variables']} | {peak:.0f} | {rs[-1]['status']}{'' if rs[-1]['valid'] else ' (not valid)'} |")
    # the ratio and the C4 gains
    t3, tf = _median(rows, "c1-catalunya-3d", "solve_s"), _median(rows, "c1-catalunya-flat", "solve_s")
    i3, i_f = _median(rows, "c1-catalunya-3d", "iterations"), _median(rows, "c1-catalunya-flat", "iterations")
    lines += ["", f"Solve time of the 3-D model against the flat one, C1 on Catalunya: {t3:.1f} s / {tf:.1f} s = "
              f"**{t3 / tf:.2f}** (medians of {repeats}); iterations {i3:.0f} / {i_f:.0f} = {i3 / i_f:.2f}, so the "
              f"time per iteration is {t3 / i3 / (tf / i_f):.2f} of the flat one's."]
    c13, c1f, c43, c4f = (_one(rows, c) for c in ("c1-catalunya-3d", "c1-catalunya-flat", "c4-catalunya-3d",
                                                  "c4-catalunya-flat"))
    lines += ["", "| Catalunya | C1 lap (s) | C4 lap (s) | C4 gain (s) | C4 gain (%) |", "|---|---|---|---|---|"]
    for label, a, b in (("3-D", c13, c43), ("flat", c1f, c4f)):
        if a and b:
            gain = a["laptime_s"] - b["laptime_s"]
            lines.append(f"| {label} | {a['laptime_s']:.3f} | {b['laptime_s']:.3f} | {gain:.3f} | "
                         f"{100 * gain / a['laptime_s']:.2f} |")
    if c13 and c1f:
        lines += ["", f"The 3-D C1 lap is {c13['laptime_s'] - c1f['laptime_s']:+.3f} s against the flat one "
                  f"({100 * (c13['laptime_s'] - c1f['laptime_s']) / c1f['laptime_s']:+.2f} %)."]
    for track in ("laguna-seca", "mugello"):
        a, b = _one(rows, f"c1-{track}-3d"), _one(rows, f"c1-{track}-flat")
        if a and b:
            lines.append(f"C1 on {track}: 3-D {a['laptime_s']:.3f} s in {a['iterations']} iterations and "
                         f"{a['solve_s']:.1f} s, flat {b['laptime_s']:.3f} s in {b['iterations']} iterations and "
                         f"{b['solve_s']:.1f} s: the 3-D lap {a['laptime_s'] - b['laptime_s']:+.3f} s, solve time "
                         f"ratio {a['solve_s'] / b['solve_s']:.2f}.")
    files = {c: out_dir / f"{c}.h5" for c in ("c1-catalunya-3d", "c1-catalunya-flat", "c4-catalunya-3d",
                                              "c4-catalunya-flat")}
    if files["c1-catalunya-3d"].exists() and files["c1-catalunya-flat"].exists():
        r3, rf = read_result(files["c1-catalunya-3d"]), read_result(files["c1-catalunya-flat"])
        c4 = [read_result(files[c]) if files[c].exists() else None for c in ("c4-catalunya-3d", "c4-catalunya-flat")]
        crows = corner_rows(r3, rf, *c4)
        lines += ["", "Where the 3-D C1 lap gains or loses against the flat one on Catalunya, corner by corner "
                  "(corners found on the flat lap; *dt* is the 3-D time minus the flat time over the corner's "
                  "segment, from half-way along the straight before it to half-way along the one after, so "
                  "the rows sum to the lap difference; negative: the 3-D lap is faster. Slope and banking are "
                  "means over the corner itself, banking positive when the road leans into the turn; the normal "
                  "load factor is (g cos(slope) cos(banking) + normal acceleration) / g, Eq. 3D-4, over the "
                  "corner; *C4 dt* is the same difference for C4).", "",
                  "| corner | dir | from (m) | class | slope (deg) | segment slope (deg) | banking into (deg) | "
                  "load factor mean / min | dv mean (km/h) | dt C1 (s) | dt C4 (s) |",
                  "|---|---|---|---|---|---|---|---|---|---|---|"]
        for row in crows:
            lines.append(f"| {row['corner']} | {row['direction']} | {row['start_m']:.0f} | {row['class']} | "
                         f"{row['slope_mean_deg']:+.1f} | {row['segment_slope_deg']:+.1f} | "
                         f"{row['banking_into_deg']:+.1f} | {row.get('load_factor_mean', math.nan):.3f} / "
                         f"{row.get('load_factor_min', math.nan):.3f} | {3.6 * row['dv_mean_ms']:+.1f} | "
                         f"{row['dt_segment_s']:+.3f} | {row.get('c4_dt_segment_s', math.nan):+.3f} |")
        total = sum(r["dt_segment_s"] for r in crows)
        lines += ["", f"Sum of the C1 rows: {total:+.3f} s."]
    return lines


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "tracks3d")
    ap.add_argument("--only", default="", help="comma-separated configs to (re)run; the others are kept")
    ap.add_argument("--report-only", action="store_true")
    args = ap.parse_args()
    shared = ROOT.parent / "shared"
    os.environ.setdefault("AEROKIT_TRACK_PATH", os.pathsep.join(str(shared / d) for d in ("tracks", "tracks-3d")))
    args.out.mkdir(parents=True, exist_ok=True)
    rows = json.loads(STORE.read_text()) if STORE.exists() else []
    if not args.report_only:
        only = set(args.only.split(",")) if args.only else None
        plan = [(c, f"r{k}") for k in range(args.repeats) for c in PLAN_C1]
        plan += [(c, "r0") for c in PLAN_ONCE]
        plan = [p for p in plan if only is None or p[0] in only]
        redo = {c for c, _ in plan}
        rows = [r for r in rows if r["config"] not in redo]
        for config, tag in plan:
            row = solve(config, args.out, tag)
            rows.append(row)
            print(json.dumps(row), flush=True)
            STORE.parent.mkdir(parents=True, exist_ok=True)
            STORE.write_text(json.dumps(rows, indent=1))
    write_section("tracks_3d", report(rows, args.out, args.repeats))


if __name__ == "__main__":
    main()
