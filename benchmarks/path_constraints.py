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
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _variants import CASES, compare  # noqa: E402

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
    variants = {v: VARIANTS[v] for v in args.variants.split(",")}
    compare("path_constraints", "Where path constraints are enforced", "python benchmarks/path_constraints.py",
            variants, args.cases.split(","), args.runs)


if __name__ == "__main__":
    main()
