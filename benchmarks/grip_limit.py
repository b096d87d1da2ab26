"""How the grip limit of Eq. (40) is written: on the forces (aerokit's default) or on the angles.

    python benchmarks/grip_limit.py [--runs 3] [--cases quickstart,c1,c4] [--variants ...]

- `default`: the shipped car, `[tyre] grip_limit = "angles"`: |phi_x| + |phi_y| <= pi/2 on the
  magic formula's angles (two rows per wheel; the same set while the slips stay below their
  peaks, which the rows also enforce, so the slip-peak limits are not added).
- `forces`: `[tyre] grip_limit = "forces"`, (Fx^2 + Fy^2 - (mu Fz)^2) / Fz0^2 <= 0 on every
  wheel at every collocation point with the slip-peak limits beside it (aerokit 0.1.0). At a
  pure-slip force peak this row's gradient with respect to the slip vanishes; the angle form's
  does not (benchmarks/experiments/iteration_tail.py finds the iteration tail there).

Each case is solved in a fresh process per variant, the variants interleaved, medians over the
runs. Writes the section "grip_limit" of BENCHMARKS.md.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _variants  # noqa: E402

VARIANTS = {  # name: (TOML table, body)
    "default": ("tyre", ""),
    "forces": ("tyre", 'grip_limit = "forces"'),
}

if __name__ == "__main__":
    _variants.main(__doc__, "grip_limit", "Grip limit on the forces or on the angles", "grip_limit.py", VARIANTS)
