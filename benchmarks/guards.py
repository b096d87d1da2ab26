"""Slip limits as guards (once per interval) against at every collocation point.

    python benchmarks/guards.py [--runs 3] [--cases quickstart,c1,c4]

The Pacejka tyre's slip-peak limits keep the iterates on the rising side of the force curves
and are not active at the optimum; `[tyre] slip_limit_points = "interval"` (aerokit's default)
enforces them at each interval's middle collocation point, `"all"` at all three. Each case is
solved in a fresh process per variant, the variants interleaved, medians over the runs.
Writes the section "guards" of BENCHMARKS.md.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _md import machine_lines, update_section  # noqa: E402
from ipopt_options import run_variant  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CASES = {"quickstart": ROOT / "configs" / "quickstart.toml", "c1": ROOT / "configs" / "paper" / "c1.toml",
         "c4": ROOT / "configs" / "paper" / "c4.toml"}
VARIANTS = ("interval", "all")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--cases", default=",".join(CASES))
    args = ap.parse_args()
    os.environ.setdefault("AEROKIT_TRACK_PATH", str(ROOT.parent / "shared" / "tracks"))
    cases = args.cases.split(",")
    rows = {(c, v): [] for c in cases for v in VARIANTS}
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.runs):
            for c in cases:
                for v in VARIANTS:
                    res = run_variant(CASES[c], f'slip_limit_points = "{v}"', Path(tmp), f"{c}-{v}-{i}", table="tyre")
                    rows[(c, v)].append(res)
                    print(c, v, i, res, flush=True)
    lines = ["## Slip limits: guards once per interval against every collocation point", "",
             f"Written by `python benchmarks/guards.py --runs {args.runs}`: `[tyre] slip_limit_points` "
             "`\"interval\"` (default) against `\"all\"`, each a fresh `aerokit run`, the variants interleaved; "
             "medians.", "",
             "| case | slip limits | constraints | iterations | IPOPT (s) | per iteration (s) | wall (s) | "
             "vs all | lap time (s) | converged |", "|---|---|---|---|---|---|---|---|---|---|"]
    for c in cases:
        med = {}
        for v in VARIANTS:
            ok = [r for r in rows[(c, v)] if r and r["ok"]]
            if ok:
                med[v] = {k: statistics.median(r[k] for r in ok) for k in ("iterations", "ipopt_s", "per_it",
                                                                          "wall_s", "lap", "n_g")}
        for v in VARIANTS:
            if v not in med:
                lines.append(f"| {c} | {v} | | failed | | | | | | 0/{args.runs} |")
                continue
            m = med[v]
            ratio = f"{m['wall_s'] / med['all']['wall_s']:.2f}x" if "all" in med else ""
            n_ok = sum(bool(r and r["ok"]) for r in rows[(c, v)])
            lines.append(f"| {c} | {v} | {m['n_g']:.0f} | {m['iterations']:.0f} | {m['ipopt_s']:.1f} | "
                         f"{m['per_it']:.3f} | {m['wall_s']:.1f} | {ratio} | {m['lap']:.3f} | {n_ok}/{args.runs} |")
    lines += ["", "Machine:", "", *machine_lines()]
    update_section("guards", "\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
