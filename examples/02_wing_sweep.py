"""A rear-wing sweep in a plain loop: the wing fixed at three angles, one solve each.

All solves run in the process's session (aerokit.default_session()): the first builds the NLP
functions, the others differ from it only in a bound (the fixed angle) and reuse them, so their
build time is a fraction of the first one's. Run it from the repository's folder:

    python examples/02_wing_sweep.py
"""

import os
import time

import pandas as pd

import aerokit

STEP = float(os.environ.get("AEROKIT_EXAMPLE_STEP", "10"))  # m; the tests run the examples coarser

rows = []
for angle in (4.0, 8.0, 12.0):  # deg
    t0 = time.perf_counter()
    r = aerokit.solve("configs/quickstart.toml", overrides={"grid.step": STEP, "devices.rear_wing.angle": angle})
    rows.append({"rear_wing_deg": angle, "laptime_s": r.laptime, "iterations": r.solver.iterations,
                 "build_s": r.solver.build_time, "wall_s": time.perf_counter() - t0,
                 "front_wing_deg": r.parameter("front_wing.angle").value})
    print(f"rear wing {angle:4.1f} deg: lap {r.laptime:.3f} s, {r.solver.iterations} iterations, "
          f"build {r.solver.build_time:.2f} s, {rows[-1]['wall_s']:.1f} s in all")

table = pd.DataFrame(rows).set_index("rear_wing_deg")
print(table.round(3))
print(f"fastest of these: rear wing at {table['laptime_s'].idxmin():g} deg")
print(aerokit.default_session())
