"""Two cars compared in one figure: the quick start with its wings optimised against the same
car with the rear wing fixed flat (0 deg), speed and time difference over the lap.

Every difference is the run minus the baseline (negative time: the run is ahead). Run it from
the repository's folder; the figure goes to results/examples/compare.png (in a notebook it is
also shown below the cell):

    python examples/03_compare_plot.py
"""

import os
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import aerokit
from aerokit.analysis import difference

STEP = float(os.environ.get("AEROKIT_EXAMPLE_STEP", "10"))  # m; the tests run the examples coarser

session = aerokit.Session()  # a session of its own: nothing shared with other work in this process
base = session.solve("configs/quickstart.toml", {"grid.step": STEP})
flat = session.solve("configs/quickstart.toml", {"grid.step": STEP, "devices.rear_wing.angle": 0.0})
a, b = flat.to_pandas(), base.to_pandas()

s = b.index.to_numpy()
dtime = difference(np.interp(s, a.index, a["t"]), b["t"].to_numpy())  # flat − optimised, s
fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(9, 5.5), layout="constrained")
ax1.plot(b.index, b["vx"] * 3.6, label=f"wings optimised ({base.laptime:.3f} s)")
ax1.plot(a.index, a["vx"] * 3.6, label=f"rear wing flat ({flat.laptime:.3f} s)")
ax1.set_ylabel("speed (km/h)")
ax1.legend()
ax2.plot(s, dtime, color="k")
ax2.axhline(0.0, color="0.6", lw=0.8)
ax2.set_ylabel("Δtime (s): flat − optimised")
ax2.set_xlabel(f"distance s ({b.attrs['units']['s']})")
fig.suptitle(f"rear wing flat against optimised on {base.track.name}")

out = Path("results/examples")
out.mkdir(parents=True, exist_ok=True)
fig.savefig(out / "compare.png", dpi=120)
print(f"lap: optimised {base.laptime:.3f} s, flat {flat.laptime:.3f} s, "
      f"Δ {difference(flat.laptime, base.laptime):+.3f} s (flat − optimised)")
print(f"figure written to {out / 'compare.png'}")
