"""Where path constraints are enforced: aerokit's default against the selectable variants.

    python benchmarks/path_constraints.py [--runs 3] [--cases quickstart,c1,c4] [--variants ...]

- `slip_guards`: the Pacejka tyre's slip-peak limits, which keep the iterates on the rising side
  of the force curves and are not active at the optimum, held once per interval at its middle
  collocation point (`[tyre] slip_limit_points = "interval"`) instead of at all three. The
  slip limits exist only with the force form of the grip limit, so this variant also sets
  `grip_limit = "forces"` (benchmarks/grip_limit.py compares the two forms).
- `exclusive_mesh`: Eq. (39), Te Tb = 0, on the torques' mesh values U_k
  (`[powertrain] exclusive_at = "mesh"`) instead of on the interpolated torques at every
  collocation point, which forces an interval of coasting at each drive/brake switch.

Each case is solved in a fresh process per variant, the variants interleaved, medians over the
runs. Writes the section "path_constraints" of BENCHMARKS.md.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _variants  # noqa: E402

VARIANTS = {  # name: (TOML table, body)
    "default": ("tyre", ""),
    "slip_guards": ("tyre", 'grip_limit = "forces"\nslip_limit_points = "interval"'),
    "exclusive_mesh": ("powertrain", 'exclusive_at = "mesh"'),
}

if __name__ == "__main__":
    _variants.main(__doc__, "path_constraints", "Where path constraints are enforced", "path_constraints.py", VARIANTS)
