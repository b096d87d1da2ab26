"""Where path constraints are enforced: aerokit's default against the selectable variants.

    python benchmarks/path_constraints.py [--runs 3] [--cases quickstart,c1,c4] [--variants ...]

- `slip_guards`: the Pacejka tyre's slip-peak limits, which keep the iterates on the rising side
  of the force curves and are not active at the optimum, held once per interval at its middle
  collocation point (`[tyre] slip_limit_points = "interval"`) instead of at all three.
- `exclusive_mesh`: Eq. (39), Te Tb = 0, on the torques' mesh values U_k
  (`[powertrain] exclusive_at = "mesh"`) instead of on the interpolated torques at every
  collocation point, which forces an interval of coasting at each drive/brake switch.

Each case is solved in a fresh process per variant, the variants interleaved, medians over the
runs. Writes the section "path_constraints" of BENCHMARKS.md.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _md import write_section  # noqa: E402
from ipopt_options import run_variant  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CASES = {"quickstart": ROOT / "configs" / "quickstart.toml", "c1": ROOT / "configs" / "paper" / "c1.toml",
         "c4": ROOT / "configs" / "paper" / "c4.toml"}
VARIANTS = {  # name: (TOML table, body)
    "default": ("tyre", ""),
    "slip_guards": ("tyre", 'slip_limit_points = "interval"'),
    "exclusive_mesh": ("powertrain", 'exclusive_at = "mesh"'),
}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--cases", default=",".join(CASES))
    ap.add_argument("--variants", default=",".join(VARIANTS))
    args = ap.parse_args()
    os.environ.setdefault("AEROKIT_TRACK_PATH", str(ROOT.parent / "shared" / "tracks"))
    cases, variants = args.cases.split(","), args.variants.split(",")
    rows = {(c, v): [] for c in cases for v in variants}
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.runs):
            for c in cases:
                for v in variants:
                    table, body = VARIANTS[v]
                    res = run_variant(CASES[c], body, Path(tmp), f"{c}-{v}-{i}", table=table)
                    rows[(c, v)].append(res)
                    print(c, v, i, res, flush=True)
    lines = ["## Where path constraints are enforced", "",
             f"Written by `python benchmarks/path_constraints.py --runs {args.runs}`: aerokit's default against "
             "each selectable variant (the script's docstring says what each changes), each a fresh `aerokit run`, "
             "the variants interleaved; medians.", "",
             "| case | variant | TOML | constraints | iterations | IPOPT (s) | per iteration (s) | wall (s) | "
             "vs default | lap time (s) | converged |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for c in cases:
        med = {}
        for v in variants:
            ok = [r for r in rows[(c, v)] if r and r["ok"]]
            if ok:
                med[v] = {k: statistics.median(r[k] for r in ok) for k in ("iterations", "ipopt_s", "per_it",
                                                                          "wall_s", "lap", "n_g")}
        for v in variants:
            toml = f"`[{VARIANTS[v][0]}] {VARIANTS[v][1]}`" if VARIANTS[v][1] else "-"
            if v not in med:
                lines.append(f"| {c} | {v} | {toml} | | failed | | | | | | 0/{args.runs} |")
                continue
            m = med[v]
            ratio = f"{m['wall_s'] / med['default']['wall_s']:.2f}x" if "default" in med else ""
            n_ok = sum(bool(r and r["ok"]) for r in rows[(c, v)])
            lines.append(f"| {c} | {v} | {toml} | {m['n_g']:.0f} | {m['iterations']:.0f} | {m['ipopt_s']:.1f} | "
                         f"{m['per_it']:.3f} | {m['wall_s']:.1f} | {ratio} | {m['lap']:.3f} | {n_ok}/{args.runs} |")
    write_section("path_constraints", lines)


if __name__ == "__main__":
    main()
