"""Energy-limited laps solved cold: iterations against the same lap without regeneration.

    python benchmarks/energy_cold.py [--only C1,C4] [--rows NAME,...] [--max-wall-time 1200]

Every row is one `aerokit run` in a fresh process from aerokit's own initial guess (no --init).
Catalunya at 10 m, efficiency 0.93. Rows: C1 and C4 without and with regeneration (no budget);
configs/paper/c1-energy.toml and c4-energy.toml; C1 and C4 at 100, 90 and 70 % of the net
energy of the C1 lap with regeneration (80 % is the energy configs' 5.27 kWh). Iteration counts
are deterministic; times are single runs. Rows are kept in benchmarks/data/energy_cold.json;
`--rows C1-0.9,C4-1` solves only the named rows again (the others are read from there). Writes
the "energy_cold" section of BENCHMARKS.md.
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

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _md import write_section  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "configs" / "paper"
REGEN = "[powertrain]\nregeneration = true\nefficiency = 0.93\n"
DATA = ROOT / "benchmarks" / "data" / "energy_cold.json"
SAVED: dict = json.loads(DATA.read_text()) if DATA.exists() else {}
ONLY: set = set()


def solve(tmp: Path, name: str, base: str, extra: str, max_wall: float) -> dict:
    if ONLY and name not in ONLY and name in SAVED:  # not asked for again: the row of an earlier run
        return SAVED[name]
    row = _solve(tmp, name, base, extra, max_wall)
    SAVED[name] = row
    DATA.parent.mkdir(parents=True, exist_ok=True)
    DATA.write_text(json.dumps(SAVED, indent=1, sort_keys=True))
    return row


def _solve(tmp: Path, name: str, base: str, extra: str, max_wall: float) -> dict:
    from aerokit import read_result

    cfg = tmp / f"{name}.toml"
    cfg.write_text(f'extends = ["{(PAPER / base).as_posix()}"]\n{extra}\n')
    out = tmp / f"{name}.h5"
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "aerokit", "run", str(cfg), "-o", str(out), "--overwrite", "-q",
                           "--max-wall-time", str(max_wall)], capture_output=True, text=True, cwd=ROOT)
    row = {"name": name, "wall": time.perf_counter() - t0}
    if not out.exists():
        row.update(status="no result: " + ((proc.stderr.strip().splitlines() or [""])[-1])[:120])
        return row
    r = read_result(out)
    s = r.solver
    net = r.summaries_of().get("powertrain", {}).get("energy_net", {}).get("value")
    row.update(status=s.return_status, iterations=s.iterations, ipopt=s.solve_time, lap=r.laptime, net=net,
               stages=", ".join(f"{st.name} {st.iterations}" for st in s.stages))
    print(row, flush=True)
    return row


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--only", default="C1,C4")
    ap.add_argument("--rows", default="", help="solve only these rows again (names as C1-0.9, C4-regen)")
    ap.add_argument("--max-wall-time", type=float, default=1200.0)
    args = ap.parse_args()
    ONLY.update(r for r in args.rows.split(",") if r)
    os.environ.setdefault("AEROKIT_TRACK_PATH", str(ROOT.parent / "shared" / "tracks"))
    cars = [c.strip() for c in args.only.split(",")]
    rows: dict[str, dict] = {}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for car in cars:
            base = f"{car.lower()}.toml"
            rows[f"{car} no regeneration"] = solve(tmp, f"{car}-plain", base, "", args.max_wall_time)
            rows[f"{car} regeneration, no budget"] = solve(tmp, f"{car}-regen", base, REGEN, args.max_wall_time)
            rows[f"{car} configs/paper/{car.lower()}-energy.toml"] = solve(tmp, f"{car}-energy",
                                                                          f"{car.lower()}-energy.toml", "",
                                                                          args.max_wall_time)
        reference = rows.get("C1 regeneration, no budget", {}).get("net")
        for fraction in (1.0, 0.9, 0.7):
            for car in cars:
                if reference is None:
                    continue
                budget = fraction * reference
                rows[f"{car} at {100 * fraction:.0f} % ({budget:.3f} kWh)"] = solve(
                    tmp, f"{car}-{fraction:g}", f"{car.lower()}.toml", REGEN + f"energy_budget = {budget:.6f}\n",
                    args.max_wall_time)
    lines = ["## Energy-limited laps solved cold", "",
             "Written by `python benchmarks/energy_cold.py`: every row one `aerokit run` in a fresh process from "
             "aerokit's own initial guess, Catalunya at 10 m, efficiency 0.93; budgets as a share of the net energy "
             "of the C1 lap with regeneration (80 % is the energy configs' 5.27 kWh). With regeneration a cold start "
             "solves the lap without Eq. (39) first (stage 'relaxed', to the looser tolerance RELAXED_TOL), then with "
             "it. Iterations are deterministic; times are single runs, rows of different runs (benchmarks/data/"
             "energy_cold.json), so compare iterations, not times.", "",
             "| lap | iterations | against the lap without regeneration | stages | IPOPT (s) | lap (s) | net (kWh) | "
             "status |", "|---|---|---|---|---|---|---|---|"]
    for label, row in rows.items():
        car = label.split()[0]
        plain = rows.get(f"{car} no regeneration", {}).get("iterations")
        its = row.get("iterations")
        ratio = f"{its / plain:.2f}" if its and plain else ""
        net = f"{row['net']:.3f}" if row.get("net") is not None else ""
        lines.append(f"| {label} | {its if its is not None else ''} | {ratio} | {row.get('stages', '')} | "
                     f"{row.get('ipopt', float('nan')):.1f} | {row.get('lap', float('nan')):.3f} | {net} | "
                     f"{row['status']} |")
    write_section("energy_cold", lines)


if __name__ == "__main__":
    main()
