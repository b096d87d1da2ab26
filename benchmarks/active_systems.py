"""Active aero among the other active systems (docs/active-systems.md): C1 and C4, each alone and
with each active chassis system, and C4 with all of them, on one circuit.

    python benchmarks/active_systems.py [--track Catalunya] [--step 10] [--out DIR]

Every configuration of configs/systems (and configs/paper/c1.toml, c4.toml) is solved cold, in
this process, one after the other. Written to the section "active-systems" of BENCHMARKS.md:
lap, gain over C1, iterations, wall time and NLP size of each; whether the gains add up (each
combined run against the sum of the single gains of its parts, aerokit.analysis.additivity);
and where each system gains over its base car, by phase of the base car's lap (braking: ax <
-2 m/s^2; traction: ax > 1 m/s^2 with |ay| > 4 m/s^2; apex: |ay| > 4 m/s^2 otherwise; the rest:
straights) and its three corners of largest gain.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _md import write_section  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SYSTEMS = ("brake-balance", "torque-split", "roll-split", "rear-steer", "torque-vectoring")
PHASES = ("braking", "apex", "traction", "straight")


def configs() -> list[tuple[str, Path]]:
    paper, sy = ROOT / "configs" / "paper", ROOT / "configs" / "systems"
    out = [("C1", paper / "c1.toml")] + [(f"C1 + {s}", sy / f"c1-{s}.toml") for s in SYSTEMS]
    out += [("C4", paper / "c4.toml")] + [(f"C4 + {s}", sy / f"c4-{s}.toml") for s in SYSTEMS]
    return out + [("C4 + all", sy / "c4-all.toml")]


def phase_gains(run, base) -> dict[str, float]:
    """The time ``run`` gains on ``base`` (s, > 0 faster) in each phase of ``base``'s lap."""
    from aerokit.analysis.lap import time_at

    s = np.asarray(base.s, float)
    edges = np.concatenate([[0.0], 0.5 * (s[1:] + s[:-1]), [base.track.length]])
    dt_base, dt_run = np.diff(time_at(base, edges)), np.diff(time_at(run, edges))
    ax, ay = np.asarray(base["ax"]), np.abs(np.asarray(base["ay"]))
    kind = np.where(ax < -2.0, "braking", np.where(ay > 4.0, np.where(ax > 1.0, "traction", "apex"), "straight"))
    return {p: float(np.sum((dt_base - dt_run)[kind == p])) for p in PHASES}


def corner_gains(run, base, n: int = 3) -> list[tuple[int, float]]:
    """The ``n`` corners (number, gain in s) where ``run`` gains most on ``base``."""
    from aerokit.analysis.corners import detect_corners, segments, span_time

    corners = detect_corners(base)
    spans = segments(corners, base.track.length)
    gains = [(c.number, span_time(base, a, b) - span_time(run, a, b)) for c, (a, b) in zip(corners, spans)]
    return sorted(gains, key=lambda x: -x[1])[:n]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--track", default="Catalunya")
    ap.add_argument("--step", type=float, default=10.0)
    ap.add_argument("--out", default=str(ROOT / "results" / "active-systems"))
    ap.add_argument("--section", default="active-systems")
    args = ap.parse_args()
    os.environ.setdefault("AEROKIT_TRACK_PATH", str(ROOT.parent / "shared" / "tracks"))
    import aerokit
    from aerokit.analysis.additivity import additivity

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    base = {"grid.step": args.step, "track.name": args.track}
    if args.track != "Catalunya":
        base["track.sectors"] = []
    t0 = time.perf_counter()
    runs = []
    for name, path in configs():
        r = aerokit.solve(path, base, raise_on_failure=False)
        r.save(out / f"{path.stem}.h5", overwrite=True)
        runs.append((name, r))
        print(json.dumps({"config": name, "lap_s": r.laptime, "iterations": r.solver.iterations,
                          "wall_s": r.solver.wall_time, "status": r.solver.return_status}), flush=True)
    laps = dict(runs)
    c1 = laps["C1"]
    lines = ["## Active aero among the other active systems", "",
             f"Written by `python benchmarks/active_systems.py --track {args.track} --step {args.step:g}` (every "
             f"configuration solved cold, one run each, in one process; {time.perf_counter() - t0:.0f} s in all). "
             "The configurations are configs/paper/c1.toml and c4.toml and configs/systems/*.toml: each active "
             "chassis system with its defaults (docs/active-systems.md), torque vectoring with a motor per wheel "
             "of a quarter of the car's motor.", "",
             "| configuration | lap (s) | gain over C1 (s) | iterations | wall (s) | variables | status |",
             "|---|---|---|---|---|---|---|"]
    for name, r in runs:
        gain = "" if name == "C1" else f"{c1.laptime - r.laptime:.3f}"
        lines.append(f"| {name} | {r.laptime:.3f} | {gain} | {r.solver.iterations} | {r.solver.wall_time:.1f} | "
                     f"{r.solver.n_variables} | {r.solver.return_status} |")
    rows = additivity(runs)
    lines += ["", "Do the gains add up? Each combined configuration against the sum of the gains over C1 of the "
              "runs it is made of (aerokit.analysis.additivity; `aerokit study` prints the same table):", "",
              "| configuration | made of | sum of single gains (s) | combined gain (s) | combined - sum (s) |",
              "|---|---|---|---|---|"]
    for x in rows:
        lines.append(f"| {x['configuration']} | {'; '.join(x['parts'])} | {x['sum_s']:.3f} | {x['combined_s']:.3f} | "
                     f"{x['interaction_s']:+.3f} |")
    lines += ["", "Where each system gains over its base car (C1 or C4), by phase of the base car's lap "
              "(braking: ax < -2 m/s^2; traction: ax > 1 m/s^2 with |ay| > 4 m/s^2; apex: |ay| > 4 m/s^2 "
              "otherwise; straight: the rest), and its three corners of largest gain:", "",
              "| system | on | braking (s) | apex (s) | traction (s) | straight (s) | corners (gain, s) |",
              "|---|---|---|---|---|---|---|"]
    where = []
    for name, r in runs:
        if " + " not in name or not r.success:
            continue
        car, system = name.split(" + ", 1)
        ref = laps[car]
        ph = phase_gains(r, ref)
        top = corner_gains(r, ref)
        where.append({"system": system, "car": car, **ph, "corners": top})
        lines.append(f"| {system} | {car} | " + " | ".join(f"{ph[p]:+.3f}" for p in PHASES) + " | "
                     + ", ".join(f"T{n} {g:+.3f}" for n, g in top) + " |")
    (out / "rows.json").write_text(json.dumps({"where": where, "additivity": rows,
                                               "laps": {n: r.laptime for n, r in runs}}, indent=2, default=str))
    write_section(args.section, lines)


if __name__ == "__main__":
    main()
