"""Where the last IPOPT iterations of a solve go (experiment, issue of the iteration tail).

    python benchmarks/experiments/iteration_tail.py [--cases quickstart,c1]

Solves each case with aerokit's formulation and with one suspect changed at a time: the relaxation of
Te*Tb = 0 (Eq. 39) ten times looser, the slip limits off, and the grip limit of Eq. (40) written on the
magic formula's angles. For each it records the iterations, the first iteration from which the objective
stays within 0.1 ms of its final value, the largest dual infeasibility after it, and, on the solution of
the default, how many collocation points have a wheel at a pure-slip force peak (slip within 1 % of its
peak while the grip usage is above 0.99), where the force form of Eq. (40) has a vanishing gradient.
Writes the section "iteration_tail" of BENCHMARKS.md. Iteration counts are deterministic: one run each.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks"))
from _md import write_section  # noqa: E402

CASES = {"quickstart": ROOT / "configs" / "quickstart.toml", "c1": ROOT / "configs" / "paper" / "c1.toml",
         "c4": ROOT / "configs" / "paper" / "c4.toml"}
VARIANTS = {
    "default": ("aerokit's formulation", {}),
    "loose_exclusivity": ("Eq. (39) relaxed 10x more (complementarity 1e-2)", {"powertrain.complementarity": 1e-2}),
    "no_slip_limits": ("slip limits off", {"tyre.limit_slip_to_peak": False}),
    "grip_angles": ("Eq. (40) on the magic formula's angles", {"tyre.grip_limit": "angles"}),
}


def tail(history: dict, final: float, tol: float = 1e-4) -> tuple[int, float]:
    """First iteration from which the objective stays within ``tol`` of ``final``; max inf_du after it."""
    obj = np.asarray(history.get("obj", []), float)
    du = np.asarray(history.get("inf_du", []), float)
    if obj.size == 0:
        return -1, float("nan")
    far = np.nonzero(np.abs(obj - final) > tol)[0]
    k = int(far[-1] + 1) if far.size else 0
    return k, float(du[k:].max()) if k < du.size else float("nan")


def peak_points(r, peaks: dict[str, float]) -> int:
    """Collocation points where some wheel sits at a pure-slip peak with the grip fully used."""
    import aerokit

    hits = np.zeros(len(r.s), bool)
    for w in aerokit.WHEELS:
        g = r[f"grip_usage_{w}"]
        for kind in ("ratio", "angle"):
            x = np.abs(r[f"slip_{kind}_{w}"])
            hits |= (g > 0.99) & (np.abs(x - peaks[kind]) < 0.01 * peaks[kind])
    return int(hits.sum())


def tyre_peaks(config) -> dict[str, float]:
    import aerokit

    t = config.data["tyre"]
    return {"ratio": aerokit.magic_formula_peak(t["Bx"], t["Cx"], t["Ex"]),
            "angle": aerokit.magic_formula_peak(t["By"], t["Cy"], t["Ey"])}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cases", default="quickstart,c1")
    args = ap.parse_args()
    os.environ.setdefault("AEROKIT_TRACK_PATH", str(ROOT.parent / "shared" / "tracks"))
    import aerokit

    session = aerokit.Session()
    lines = ["## Iteration tail (experiment)", "",
             "Written by `python benchmarks/experiments/iteration_tail.py --cases " + args.cases + "`: one suspect "
             "changed at a time; 'settled at' is the first iteration from which the objective stays within 0.1 ms "
             "of its final value, 'tail max inf_du' the largest dual infeasibility after it. 'points at a peak' "
             "counts collocation points of the solution where a wheel's slip is within 1 % of its pure-slip "
             "peak with the grip usage above 0.99. One run each (iteration counts are deterministic).", "",
             "| case | variant | iterations | settled at | tail | tail max inf_du | lap (s) | points at a peak |",
             "|---|---|---:|---:|---:|---:|---:|---:|"]
    for case in args.cases.split(","):
        peaks = tyre_peaks(aerokit.load_config(CASES[case]))
        for name, (label, overrides) in VARIANTS.items():
            r = session.solve(CASES[case], overrides)
            k, du = tail(r.solver.history, r.solver.objective)
            n = r.solver.iterations
            lines.append(f"| {case} | {label} | {n} | {k} | {n - k} | {du:.2g} | {r.laptime:.4f} | {peak_points(r, peaks)} |")
            print(lines[-1], flush=True)
    write_section("iteration_tail", lines)


if __name__ == "__main__":
    main()
