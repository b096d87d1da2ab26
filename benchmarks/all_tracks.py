"""Every track on the search path, solved from aerokit's own initial guess with no per-track tuning.

    python benchmarks/all_tracks.py [--configs c1,c4] [--jobs 2] [--tracks Austin,Sepang] [--step 10]
                                    [--controls linear|constant]
    python benchmarks/all_tracks.py --configs c1,c1-adaptive [--adaptive-step 20]   # uniform 10 m and adaptive

A configuration named <config>-adaptive (configs/paper/c1-adaptive.toml) is also compared, track
by track, with the uniform rows of <config> (wall time and lap time).

For each track and configuration, a config is written that extends configs/paper/<config>.toml
with only the track changed (and its sectors dropped), and `aerokit run` solves it in a fresh
process. The table (track, length, lap time, iterations, wall time, status, path taken: the
solve stages, including any fallback) goes to the "all_tracks" section of BENCHMARKS.md.
Needs AEROKIT_TRACK_PATH (or ../shared/tracks beside the repository).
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
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _md import write_section  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def csv_tracks() -> list[str]:
    out = subprocess.run([sys.executable, "-m", "aerokit", "tracks", "--json"], capture_output=True, text=True,
                         check=True, cwd=ROOT).stdout
    return sorted(t["name"] for t in json.loads(out)["tracks"] if t["source"] == "csv_track")


def solve(track: str, config: str, tmp: Path, step: float, max_wall: float, controls: str = "linear") -> dict:
    from aerokit import read_result

    cfg = tmp / f"{config}-{controls}-{track}.toml"
    cfg.write_text(f'extends = ["{(ROOT / "configs" / "paper" / f"{config}.toml").as_posix()}"]\n\n'
                   f'[track]\nname = "{track}"\nsectors = []\n\n[grid]\nstep = {step}\ncontrols = "{controls}"\n')
    label = config if controls == "constant" else f"{config}+{controls}"
    out = tmp / f"{config}-{controls}-{track}.h5"
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "aerokit", "run", str(cfg), "-o", str(out), "--overwrite", "-q",
                           "--max-wall-time", str(max_wall)], capture_output=True, text=True, cwd=ROOT)
    wall = time.perf_counter() - t0
    row = {"track": track, "config": label, "wall_s": wall, "exit_code": proc.returncode, "step": step}
    if not out.exists():
        row.update(status="no result", error=proc.stderr.strip().splitlines()[-1][:160] if proc.stderr else "")
        return row
    r = read_result(out)
    st = r.solver
    row.update(status=st.return_status, success=st.success, iterations=st.iterations, laptime_s=r.laptime,
               length_m=float(r.track.length), path=" > ".join(f"{s.name}({s.iterations})" for s in st.stages),
               n_variables=st.n_variables, intervals=int(r.grid.get("intervals", 0)),
               mesh=r.grid.get("mesh", "uniform"))
    return row


def mesh_comparison(rows: list[dict]) -> list[str]:
    """Each adaptive-mesh configuration (``<config>-adaptive``) against the uniform rows of its base
    configuration on the same tracks: wall time and lap time."""
    lines = []
    for ada in sorted({r["config"] for r in rows if "-adaptive" in r["config"]}):
        base = ada.replace("-adaptive", "")
        uni = {r["track"]: r for r in rows if r["config"] == base and r.get("success")}
        pairs = [(r, uni[r["track"]]) for r in rows if r["config"] == ada and r["track"] in uni]
        if not pairs:
            continue
        ok = [(a, u) for a, u in pairs if a.get("success")]
        ratios = sorted(a["wall_s"] / u["wall_s"] for a, u in ok)
        laps = [100 * (a["laptime_s"] - u["laptime_s"]) / u["laptime_s"] for a, u in ok]
        worst = max(ok, key=lambda p: p[0]["wall_s"] / p[1]["wall_s"])[0]["track"] if ok else "-"
        lines += ["", f"### {ada} against {base}", "",
                  f"{len(ok)} of {len(pairs)} tracks converged on the adaptive mesh (configs/paper/{ada.split('+')[0]}"
                  f".toml at an initial step of {pairs[0][0].get('step', '-')} m; the uniform rows at "
                  f"{pairs[0][1].get('step', '-')} m; solved in one invocation, a track's two solves follow each "
                  "other, or run side by side with --jobs 2)."
                  + (f" Wall time against the uniform mesh: median {statistics.median(ratios):.2f}x, worst "
                     f"{ratios[-1]:.2f}x ({worst}); lap time against it: median {statistics.median(laps):+.3f} %, "
                     f"from {min(laps):+.3f} to {max(laps):+.3f} %." if ok else ""), "",
                  "| track | intervals (adaptive / uniform) | lap adaptive (s) | lap uniform (s) | difference (%) | "
                  "wall adaptive / uniform (s) | ratio | status |", "|---|---|---|---|---|---|---|---|"]
        for a, u in pairs:
            if a.get("success"):
                lines.append(f"| {a['track']} | {a.get('intervals', '-')} / {u.get('intervals', '-')} | "
                             f"{a['laptime_s']:.3f} | {u['laptime_s']:.3f} | "
                             f"{100 * (a['laptime_s'] - u['laptime_s']) / u['laptime_s']:+.3f} | "
                             f"{a['wall_s']:.0f} / {u['wall_s']:.0f} | {a['wall_s'] / u['wall_s']:.2f}x | "
                             f"{a['status']} |")
            else:
                lines.append(f"| {a['track']} | | | {u['laptime_s']:.3f} | | {a['wall_s']:.0f} / {u['wall_s']:.0f} | "
                             f"| {a.get('status')} |")
    return lines


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--configs", default="c1,c4")
    ap.add_argument("--tracks", default="", help="comma-separated names (default: every CSV track)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--step", type=float, default=10.0)
    ap.add_argument("--adaptive-step", type=float, default=20.0,
                    help="grid.step (the initial step in a 100 m radius corner) of the <config>-adaptive configurations")
    ap.add_argument("--max-wall-time", type=float, default=1200.0)
    ap.add_argument("--controls", default="linear", choices=("constant", "linear"),
                    help="grid.controls (default linear, aerokit's default); rows are labelled <config>+linear for "
                         "linear controls and <config> for constant ones (the earlier default)")
    ap.add_argument("--report", action="store_true", help="solve nothing: rewrite the section from the stored rows")
    ap.add_argument("--note", default=None, help="a sentence shown under the section's heading (kept in the rows)")
    args = ap.parse_args()
    os.environ.setdefault("AEROKIT_TRACK_PATH", str(ROOT.parent / "shared" / "tracks"))
    tracks = [] if args.report else args.tracks.split(",") if args.tracks else csv_tracks()
    # track by track: a track's configurations run side by side, so their wall-time ratio is of one moment
    jobs = [(t, c) for t in tracks for c in args.configs.split(",")]
    rows = []
    with tempfile.TemporaryDirectory() as tmp, ThreadPoolExecutor(args.jobs) as pool:
        futures = [pool.submit(solve, t, c, Path(tmp), args.adaptive_step if "-adaptive" in c else args.step,
                               args.max_wall_time, args.controls) for t, c in jobs]
        for fut in futures:
            row = fut.result()
            rows.append(row)
            print(json.dumps(row), flush=True)
    # rows of earlier invocations (e.g. C1 one day, C4 the next) are kept: one table for all
    store = ROOT / "benchmarks" / "data" / "all_tracks.json"
    store.parent.mkdir(parents=True, exist_ok=True)
    kept = json.loads(store.read_text()) if store.exists() else []
    if isinstance(kept, list):  # the older form: the rows alone
        kept = {"rows": kept}
    if args.note is not None:
        kept["note"] = args.note
    done = {(r["track"], r["config"]) for r in rows}
    rows = [r for r in kept["rows"] if (r["track"], r["config"]) not in done] + rows
    rows.sort(key=lambda r: (r["config"], r["track"]))
    store.write_text(json.dumps({**kept, "rows": rows}, indent=1))
    configs = sorted({r["config"] for r in rows})
    lines = ["## Every track (from aerokit's own initial guess)", "",
             "Written by `python benchmarks/all_tracks.py --configs c1,c4` (rows kept in "
             "benchmarks/data/all_tracks.json across invocations): each track of the search path at "
             "`--step` (10 m; for `-adaptive` rows `--adaptive-step`, the initial step), the paper configuration "
             "with only the track changed, from aerokit's own initial "
             "guess; `+linear` rows use `grid.controls = \"linear\"` (aerokit's default), rows without it "
             "`grid.controls = \"constant\"` (`--controls constant`, the earlier default). Other solves shared the "
             "machine's 2 cores, so wall times include contention.", ""] + (
                [kept["note"], ""] if kept.get("note") else []) + [
             "| config | tracks | converged | iterations median / worst | wall median / worst (s) |",
             "|---|---|---|---|---|"]
    for c in configs:
        rs = [r for r in rows if r["config"] == c]
        ok = [r for r in rs if r.get("success")]
        its = [r["iterations"] for r in rs if "iterations" in r]
        walls = [r["wall_s"] for r in rs]
        lines.append(f"| {c} | {len(rs)} | {len(ok)} | {statistics.median(its) if its else '-'} / "
                     f"{max(its) if its else '-'} | {statistics.median(walls):.0f} / {max(walls):.0f} |")
    lines += ["", "| track | config | length (m) | lap time (s) | iterations | wall (s) | status | path (stages) |",
              "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if "iterations" in r:
            lines.append(f"| {r['track']} | {r['config']} | {r['length_m']:.0f} | {r['laptime_s']:.3f} | "
                         f"{r['iterations']} | {r['wall_s']:.0f} | {r['status']} | {r['path']} |")
        else:
            lines.append(f"| {r['track']} | {r['config']} | | | | {r['wall_s']:.0f} | {r['status']} | "
                         f"{r.get('error', '')} |")
    lines += mesh_comparison(rows)
    write_section("all_tracks", lines)


if __name__ == "__main__":
    main()
