"""Energy-limited laps: what the C1 and C4 laps use, and what active aero is worth under a budget.

    python benchmarks/energy.py laps                 # C1 and C4: regeneration off/on, budgets 100-70 %
    python benchmarks/energy.py tracks [--tracks A,B] [--fraction 0.85]   # C1 at 85 % on every track
    python benchmarks/energy.py figure [--track T]   # the figures and the phase split from the saved results
    python benchmarks/energy.py report               # only rewrite the section from the saved rows

Every solve runs `aerokit run` in a fresh process, from aerokit's own initial guess or warm from
an earlier row's result (`--init`). `laps`: C1 and C4 on Catalunya without a budget, regeneration
off (configs/paper/c1.toml, c4.toml) and on; then both with a budget of 100, 90, 80 and 70 % of
the unconstrained C1 lap's net energy with regeneration, each budget warm from the next looser
one (a continuation), and the split of C4's gain into braking, corners and straights. `tracks`:
on each track, C1 with regeneration and no budget, then at `--fraction` of that lap's net
energy. Rows are kept in benchmarks/data/energy.json (a partial run keeps what finished), result
files in results/energy/, the figures of the tightest budget in docs/energy-c1.png (C1 against
its lap without a budget), docs/energy-c4-vs-c1.png (C4 against C1) and docs/energy-c1-noregen.png; the
"energy" section of BENCHMARKS.md is rewritten from the rows.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _md import write_section  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "benchmarks" / "data" / "energy.json"
OUT = ROOT / "results" / "energy"
PAPER = ROOT / "configs" / "paper"
FRACTIONS = (1.0, 0.9, 0.8, 0.7)
REUSE: dict = {}


def _rows() -> dict:
    return json.loads(DATA.read_text()) if DATA.exists() else {"laps": {}, "tracks": {}}


def _save(rows: dict) -> None:
    DATA.parent.mkdir(parents=True, exist_ok=True)
    DATA.write_text(json.dumps(rows, indent=1, sort_keys=True))


def solve(name: str, base: str, extra: str, tmp: Path, max_wall: float, init: str = "") -> dict:
    """Solve ``base`` (a file of configs/paper) with the TOML ``extra`` on top (warm-started from the
    result ``init`` of this script, if given); a row of figures."""
    from aerokit import read_result

    cfg = tmp / f"{name}.toml"
    cfg.write_text(f'extends = ["{(PAPER / base).as_posix()}"]\n{extra}\n')
    OUT.mkdir(parents=True, exist_ok=True)
    out = OUT / f"{name}.h5"
    t0 = time.perf_counter()
    if out.exists() and not REUSE.get("again"):  # a result file of this script's earlier run: read it
        code = 0 if read_result(out).success else 3
        row = {"name": name, "exit_code": code, "wall_s": float("nan"), "reused": True}
    else:
        warm = ["--init", str(OUT / f"{init}.h5")] if init else []
        proc = subprocess.run([sys.executable, "-m", "aerokit", "run", str(cfg), "-o", str(out), "--overwrite",
                               "-q", "--max-wall-time", str(max_wall), *warm], capture_output=True, text=True,
                              cwd=ROOT)
        row = {"name": name, "exit_code": proc.returncode, "wall_s": time.perf_counter() - t0, "init": init}
    if not out.exists() or row["exit_code"] not in (0, 3):
        row.update(status="no result", error=(proc.stderr.strip().splitlines() or [""])[-1][:200])  # noqa: F821
        return row
    r = read_result(out)
    row.update(status=r.solver.return_status, success=r.success, iterations=r.solver.iterations,
               solve_s=r.solver.solve_time, laptime_s=r.laptime, n_variables=r.solver.n_variables,
               **energy_figures(r), **lap_figures(r))
    return row


#: the rows' energy columns, from the lap summaries electric_4wd declares (kWh)
ENERGY_COLUMNS = {"drawn_kWh": "energy_drawn", "recovered_kWh": "energy_recovered", "net_kWh": "energy_net",
                  "losses_kWh": "losses", "motor_work_kWh": "motor_work", "friction_brake_kWh": "friction_brakes"}


def energy_figures(r) -> dict:
    """The lap's battery energy (kWh) as the powertrain declared it, under the rows' column names."""
    declared = r.summaries_of().get("powertrain", {})
    return {col: declared[name]["value"] for col, name in ENERGY_COLUMNS.items() if name in declared}


def lap_figures(r) -> dict:
    """Where a lap spends energy (kWh): aero drag, and the distance spent coasting (no motor torque
    and no friction braking) before braking zones."""
    t, v = r.t, r["vx"]
    drag = float(np.trapezoid(r["F_drag"] * v, t)) / 3.6e6
    roll = float(np.trapezoid(r["F_roll"] * v, t)) / 3.6e6
    coast, before_brake = coasting(r)
    return {"drag_kWh": drag, "rolling_kWh": roll, "coast_m": coast, "coast_before_braking_m": before_brake,
            "top_speed_kmh": float(v.max() * 3.6)}


def coasting(r) -> tuple[float, float]:
    """Distance (m) coasting, and the part of it that runs into a braking zone (lift and coast)."""
    from aerokit.analysis.energy import coasting as stretches

    parts = stretches(r)
    return sum(c.length for c in parts), sum(c.length for c in parts if c.before_braking)


def gain_by_phase(c1, c4) -> dict:
    """Where C4's lap-time gain over C1 is made (s, C1 - C4), the lap split by C1's own lap: braking
    (decelerating harder than 2 m/s^2), in corners (aerokit.analysis's corners, not braking) and on
    straights (the rest); and the battery energy each phase uses (kWh, C4 - C1)."""
    from aerokit.analysis import detect_corners

    lap = c1.track.length
    s = np.asarray(c1.s, float)
    t1 = np.asarray(c1.t, float)
    t4 = np.interp(s, np.asarray(c4.s, float), np.asarray(c4.t, float))
    mid = 0.5 * (s[1:] + s[:-1])
    dt1, dt4 = np.diff(t1), np.diff(t4)
    v1 = np.asarray(c1["vx"], float)
    accel = np.diff(v1) / np.maximum(dt1, 1e-9)
    corner = np.zeros(mid.size, bool)
    for c in detect_corners(c1):
        corner |= c.contains(mid, lap)
    braking = accel < -2.0
    phases = {"braking": braking, "corners": corner & ~braking, "straights": ~corner & ~braking}
    p1 = np.asarray(c1["battery_power"], float)
    p4 = np.interp(s, np.asarray(c4.s, float), np.asarray(c4["battery_power"], float))
    e1 = 0.5 * (p1[1:] + p1[:-1]) * dt1 / 3.6e6
    e4 = 0.5 * (p4[1:] + p4[:-1]) * dt4 / 3.6e6
    out = {}
    for name, m in phases.items():
        out[f"gain_{name}_s"] = float((dt1[m] - dt4[m]).sum())
        out[f"energy_{name}_kWh"] = float((e4[m] - e1[m]).sum())
        out[f"length_{name}_m"] = float(np.diff(s)[m].sum())
    return out


def run_laps(args, rows: dict) -> None:
    key = "laps" if not args.track else f"laps-{args.track}"
    laps = rows.setdefault(key, {})
    head = f'[track]\nname = "{args.track}"\nsectors = []\n' if args.track else ""
    tag = f"{args.track}-" if args.track else ""
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        plan = [("c1-regen-off", "c1.toml", "", ""),
                ("c1-regen-on", "c1.toml", "[powertrain]\nregeneration = true", ""),
                ("c4-regen-off", "c4.toml", "", ""),
                ("c4-regen-on-cold", "c4.toml", "[powertrain]\nregeneration = true", ""),
                # same problem structure as without regeneration (only bounds change): primal and dual warm start
                ("c4-regen-on", "c4.toml", "[powertrain]\nregeneration = true", "c4-regen-off")]
        for name, base, extra, init in plan:
            if name not in laps or args.again:
                laps[name] = solve(tag + name, base, head + extra, tmp, args.max_wall_time, init and tag + init)
                _save(rows)
                print(json.dumps(laps[name]))
        e1 = laps["c1-regen-on"].get("net_kWh")
        if e1 is None:
            raise SystemExit("the unconstrained C1 lap with regeneration has no result: no budgets to solve")
        # a continuation in the budget: 100 % starts (primal) from the same configuration's lap without a
        # budget, each tighter budget (primal and dual: the same structure) from the next looser one
        budgets = []
        for c in ("c1", "c4"):
            start = f"{c}-regen-on"
            for f in FRACTIONS:
                budgets.append((f"{c}-budget-{round(100 * f)}", f"{c}.toml", True, f, start))
                start = budgets[-1][0]
        # without regeneration a budget can only be met by driving less: lift and coast
        budgets.append(("c1-noregen-budget-80", "c1.toml", False, 0.8, "c1-regen-off"))
        for name, base, regen, f, start in budgets:
            if name not in laps or args.again:
                extra = "[powertrain]\n" + ("regeneration = true\n" if regen else "") + f"energy_budget = {f * e1:.6f}"
                laps[name] = {**solve(tag + name, base, head + extra, tmp, args.max_wall_time, tag + start),
                              "budget_kWh": f * e1, "fraction": f}
                _save(rows)
                print(json.dumps(laps[name]))
    phases(laps, tag)
    _save(rows)
    figure(tag)


def phases(laps: dict, tag: str = "") -> None:
    """Where C4's gain is made, for each pair of C1 and C4 laps that both converged (rows gain-*)."""
    from aerokit import read_result

    pairs = [("free", "c1-regen-on", "c4-regen-on")] + [
        (str(round(100 * f)), f"c1-budget-{round(100 * f)}", f"c4-budget-{round(100 * f)}") for f in FRACTIONS]
    for key, a, b in pairs:
        files = OUT / f"{tag}{a}.h5", OUT / f"{tag}{b}.h5"
        if laps.get(a, {}).get("success") and laps.get(b, {}).get("success") and all(f.exists() for f in files):
            laps[f"gain-{key}"] = gain_by_phase(*(read_result(f) for f in files))


def figure(tag: str = "") -> None:
    from aerokit import read_result
    from aerokit.presentation.plots import energy_traces, save_figure

    for tight, free, png in (("c1-budget-70", "c1-regen-on", "energy-c1.png"),
                             ("c1-noregen-budget-80", "c1-regen-off", "energy-c1-noregen.png"),
                             ("c4-budget-70", "c1-budget-70", "energy-c4-vs-c1.png")):
        tight, free, png = tag + tight, tag + free, tag + png
        if (OUT / f"{tight}.h5").exists():
            base = read_result(OUT / f"{free}.h5") if (OUT / f"{free}.h5").exists() else None
            save_figure(energy_traces(read_result(OUT / f"{tight}.h5"), baseline=base), ROOT / "docs" / png)


def run_tracks(args, rows: dict) -> None:
    out = subprocess.run([sys.executable, "-m", "aerokit", "tracks", "--json"], capture_output=True, text=True,
                         check=True, cwd=ROOT).stdout
    names = sorted(t["name"] for t in json.loads(out)["tracks"] if t["source"] == "csv_track")
    if args.tracks:
        names = args.tracks.split(",")
    tr = rows["tracks"]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for track in names:
            key = f"{track}-{round(100 * args.fraction)}"
            if key in tr and not args.again:
                continue
            head = f'[track]\nname = "{track}"\nsectors = []\n'
            free = solve(f"track-{track}-free", "c1.toml", head + "[powertrain]\nregeneration = true", tmp,
                         args.max_wall_time)
            row = {"track": track, "free": free}
            if free.get("net_kWh") is not None:
                budget = args.fraction * free["net_kWh"]
                row["budget"] = solve(f"track-{track}-{round(100 * args.fraction)}", "c1.toml",
                                      head + f"[powertrain]\nregeneration = true\nenergy_budget = {budget:.6f}",
                                      tmp, args.max_wall_time)
                row["budget"]["budget_kWh"] = budget
            tr[key] = row
            _save(rows)
            print(json.dumps(row))


def _f(x, fmt=".3f"):
    return "-" if x is None else format(x + 0.0, fmt).replace("-0.000", "0.000")


def report(rows: dict) -> None:
    lines = []
    for key in sorted(k for k in rows if k.startswith("laps")):
        lines += report_laps(rows[key], key[5:] or "Catalunya")
    lines += report_tracks(rows)
    write_section("energy", lines)


def report_laps(laps: dict, track: str) -> list[str]:
    lines = []
    cmd = "python benchmarks/energy.py laps" + ("" if track == "Catalunya" else f" --track {track}")
    lines += [f"## Energy-limited laps: {track}", "", f"`{cmd}` (one solve per row, each in a fresh process; laps are",
              f"deterministic, solve times are single runs on a shared, loaded machine, not medians). {track},",
              "10 m, efficiency 0.93 (motor and inverter, both directions), no internal resistance. Energies in",
              "kWh at the battery. Start: cold (aerokit's initial guess) or warm from the named row's result",
              "(`aerokit run --init`: primal and dual when the problem structure is the same, else primal",
              "only, the battery state integrated along the lap).", ""]
    note = laps.get("note")
    lines += ([note, ""] if note else []) + ["### Unconstrained laps", "",
              "| lap | regeneration | start | lap time (s) | net | drawn | recovered | losses | friction brakes | "
              "drag | iterations | IPOPT (s) | status |", "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for name in ("c1-regen-off", "c1-regen-on", "c4-regen-off", "c4-regen-on-cold", "c4-regen-on"):
        r = laps.get(name)
        if not r:
            continue
        regen = "on" if "regen-on" in name else "off"
        lines.append(f"| {name[:2].upper()} | {regen} | {r.get('init') or 'cold'} | {_f(r.get('laptime_s'))} | "
                     f"{_f(r.get('net_kWh'))} | {_f(r.get('drawn_kWh'))} | {_f(r.get('recovered_kWh'))} | "
                     f"{_f(r.get('losses_kWh'))} | {_f(r.get('friction_brake_kWh'))} | {_f(r.get('drag_kWh'))} | "
                     f"{r.get('iterations', '-')} | {_f(r.get('solve_s'), '.1f')} | {r.get('status', '-')} |")
    base = {c: laps.get(f"{c}-regen-on", {}) for c in ("c1", "c4")}
    lines += ["", "### Lap time against the energy budget (regeneration on)", "",
              "Budget as a share of the unconstrained C1 lap's net energy. Gain = C1 lap - C4 lap. Coasting: "
              "distance with no motor torque and no friction braking; before braking: the part of it that runs "
              "into a braking zone (lift and coast). The budgets are a continuation: 100 % is warm-started (primal) "
              "from the same configuration's lap without a budget, each tighter budget (primal and dual) from the "
              "next looser one. IPOPT time is given as a ratio to the unconstrained lap's own solve (C1: cold; "
              "C4: warm from the lap without regeneration).", "",
              "| budget | kWh | C1 lap (s) | C4 lap (s) | C4 gain (s) | C1 / C4 drag | C1 / C4 recovered | "
              "C1 / C4 friction brakes | C1 / C4 coasting before braking (m) | C1 / C4 iterations | "
              "C1 / C4 IPOPT time against the unconstrained solve |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for f in FRACTIONS:
        a, b = laps.get(f"c1-budget-{round(100 * f)}", {}), laps.get(f"c4-budget-{round(100 * f)}", {})
        if not a and not b:
            continue
        gain = (a["laptime_s"] - b["laptime_s"]) if a.get("success") and b.get("success") else None

        def ratio(r, c):
            return _f(r["solve_s"] / base[c]["solve_s"], ".2f") if r.get("solve_s") and base[c].get("solve_s") else "-"

        def ok(r, key, fmt=".3f"):
            val = _f(r.get(key), fmt)
            return val if r.get("success", False) else f"{val} ({r.get('status', 'no result')})"

        lines.append(f"| {round(100 * f)} % | {_f(a.get('budget_kWh') or b.get('budget_kWh'))} | {ok(a, 'laptime_s')} | "
                     f"{ok(b, 'laptime_s')} | {_f(gain)} | {_f(a.get('drag_kWh'))} / {_f(b.get('drag_kWh'))} | "
                     f"{_f(a.get('recovered_kWh'))} / {_f(b.get('recovered_kWh'))} | "
                     f"{_f(a.get('friction_brake_kWh'))} / {_f(b.get('friction_brake_kWh'))} | "
                     f"{_f(a.get('coast_before_braking_m'), '.0f')} / {_f(b.get('coast_before_braking_m'), '.0f')} | "
                     f"{a.get('iterations', '-')} / {b.get('iterations', '-')} | {ratio(a, 'c1')} / {ratio(b, 'c4')} |")
    if base["c1"] and base["c4"]:
        g = base["c1"]["laptime_s"] - base["c4"]["laptime_s"]
        lines += ["", f"Unconstrained with regeneration, the C4 gain is {g:.3f} s."]
    gains = [(k[5:], laps[k]) for k in ["gain-free"] + [f"gain-{round(100 * f)}" for f in FRACTIONS] if k in laps]
    if gains:
        first = gains[0][1]
        lines += ["", "### Where C4's gain is made", "",
                  "The lap split by the C1 lap of the same budget: braking (decelerating harder than 2 m/s^2, "
                  f"{first['length_braking_m']:.0f} m), corners (aerokit's detected corners, not braking, "
                  f"{first['length_corners_m']:.0f} m) and straights (the rest, {first['length_straights_m']:.0f} m). "
                  "Time: C1 - C4 in each phase (they sum to the gain); energy: C4 - C1 at the battery in each phase "
                  "(negative: C4 uses less, or recovers more).", "",
                  "| budget | gain braking / corners / straights (s) | battery energy C4 - C1: braking / corners / "
                  "straights (kWh) |", "|---|---|---|"]
        for key, g in gains:
            name = "none" if key == "free" else f"{key} %"
            lines.append(f"| {name} | {g['gain_braking_s']:.3f} / {g['gain_corners_s']:.3f} / "
                         f"{g['gain_straights_s']:.3f} | {g['energy_braking_kWh']:+.3f} / "
                         f"{g['energy_corners_kWh']:+.3f} / {g['energy_straights_kWh']:+.3f} |")
    nr = laps.get("c1-noregen-budget-80")
    if nr:
        lines += ["", f"Without regeneration, C1 at a budget of {_f(nr.get('budget_kWh'))} kWh (80 % of the C1 lap "
                  f"with regeneration): lap {_f(nr.get('laptime_s'))} s ({nr.get('status')}, {nr.get('iterations')} "
                  f"iterations), coasting {_f(nr.get('coast_m'), '.0f')} m of which "
                  f"{_f(nr.get('coast_before_braking_m'), '.0f')} m before braking (docs/energy-c1-noregen.png); "
                  "with regeneration, docs/energy-c1.png (C1 at 70 %); C4 against C1 at 70 %, "
                  "docs/energy-c4-vs-c1.png."]
    return lines + [""]


def report_tracks(rows: dict) -> list[str]:
    lines = []
    tr = rows.get("tracks", {})
    if tr:
        lines += ["", "### C1 at a budget on every track", "",
                  "Regeneration on; the budget is 85 % of the net energy of the same track's unconstrained C1 lap "
                  "(both solves cold, `python benchmarks/energy.py tracks`)." + (
                      f" {rows['tracks_note']}" if rows.get("tracks_note") else ""), "",
                  "| track | unconstrained lap (s) | net (kWh) | iterations | budget (kWh) | lap (s) | status | "
                  "iterations | solve time ratio |", "|---|---|---|---|---|---|---|---|---|"]
        done = 0
        for key in sorted(tr):
            row = tr[key]
            fr, bu = row["free"], row.get("budget", {})
            done += bool(bu.get("success"))
            ratio = _f(bu["solve_s"] / fr["solve_s"], ".2f") if bu.get("solve_s") and fr.get("solve_s") else "-"
            lines.append(f"| {row['track']} | {_f(fr.get('laptime_s'))} | {_f(fr.get('net_kWh'))} | "
                         f"{fr.get('iterations', '-')} | {_f(bu.get('budget_kWh'))} | {_f(bu.get('laptime_s'))} | "
                         f"{bu.get('status', fr.get('status', '-'))} | {bu.get('iterations', '-')} | {ratio} |")
        frees = sorted(r["free"]["solve_s"] for r in tr.values() if r["free"].get("solve_s"))
        ratios = sorted(r["budget"]["solve_s"] / r["free"]["solve_s"] for r in tr.values()
                        if r.get("budget", {}).get("success") and r["free"].get("solve_s"))
        its = sorted(r["budget"]["iterations"] / r["free"]["iterations"] for r in tr.values()
                     if r.get("budget", {}).get("success") and r["free"].get("iterations"))
        lines += ["", f"{done} of {len(tr)} tracks solved at the budget, cold."
                  + (f" IPOPT time at the budget against the unconstrained solve: median {np.median(ratios):.2f}x, "
                     f"from {ratios[0]:.2f}x to {ratios[-1]:.2f}x; iterations: median {np.median(its):.2f}x, from "
                     f"{its[0]:.2f}x to {its[-1]:.2f}x (unconstrained IPOPT time median {np.median(frees):.0f} s)."
                     if ratios else "")]
    return lines


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("what", choices=("laps", "tracks", "report", "figure"))
    ap.add_argument("--tracks", default="")
    ap.add_argument("--track", default="", help="laps: this track instead of Catalunya (e.g. quickstart)")
    ap.add_argument("--fraction", type=float, default=0.85)
    ap.add_argument("--max-wall-time", type=float, default=600.0)
    ap.add_argument("--again", action="store_true", help="solve rows that are already saved again")
    ap.add_argument("--note", default=None,
                    help="a sentence shown in the section (e.g. the commit measured): under the laps' heading, or "
                         "with `tracks` under the tracks' table heading")
    args = ap.parse_args()
    os.environ.setdefault("AEROKIT_TRACK_PATH", str(ROOT.parent / "shared" / "tracks"))
    rows = _rows()
    REUSE["again"] = args.again
    if args.note is not None and args.what == "tracks":
        rows["tracks_note"] = args.note
        _save(rows)
    elif args.note is not None:
        rows.setdefault("laps" if not args.track else f"laps-{args.track}", {})["note"] = args.note
        _save(rows)
    if args.what == "laps":
        run_laps(args, rows)
    elif args.what == "tracks":
        run_tracks(args, rows)
    elif args.what == "figure":
        tag = f"{args.track}-" if args.track else ""
        key = "laps" if not args.track else f"laps-{args.track}"
        phases(rows.setdefault(key, {}), tag)
        _save(rows)
        figure(tag)
    report(_rows())


if __name__ == "__main__":
    main()
