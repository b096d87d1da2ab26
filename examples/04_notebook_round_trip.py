"""A notebook's round trip: solve two quick-start variants, save them, write the HTML report,
compare them as pandas frames, export one as CSV and Parquet and read each export back with
plain pandas, checking the numbers, the index and the units.

Run it from the repository's folder; everything goes to results/examples/ (existing files are
replaced, as a notebook re-run would):

    python examples/04_notebook_round_trip.py
"""

import json
import os
from pathlib import Path

import numpy as np
import pandas as pd

import aerokit
from aerokit.analysis import corners_frame, sectors_frame

STEP = float(os.environ.get("AEROKIT_EXAMPLE_STEP", "10"))  # m; the tests run the examples coarser
out = Path("results/examples")

session = aerokit.Session()
base = session.solve("configs/quickstart.toml", {"grid.step": STEP})
flat = session.solve("configs/quickstart.toml", {"grid.step": STEP, "devices.rear_wing.angle": 0.0})

# save: the same result file `aerokit run` writes, read back unchanged
base_file = base.save(out / "round_trip_base.h5", overwrite=True)
flat_file = flat.save(out / "round_trip_flat.h5", overwrite=True)
again = aerokit.read_result(base_file)
assert again.laptime == base.laptime and np.array_equal(again["vx"], base["vx"])

# the HTML report, from a Result and a file; named pairs name the runs
report = aerokit.report([("flat rear wing", flat_file)], baseline=("optimised", base), path=out / "round_trip.html",
                        title="rear wing flat against optimised", overwrite=True)
assert report.read_text(encoding="utf-8").lstrip().lower().startswith("<!doctype html")
print(f"report written to {report}")

# Tables 6 and 7 as frames, the baseline first; every delta is run minus baseline
cmp = aerokit.compare(("optimised", base), ("flat", flat))
print(cmp.laps[["laptime_s", "delta_s"]].to_string())
print(cmp.setup.T.to_string())
assert cmp.laps.loc["optimised", "delta_s"] == 0.0
assert np.isclose(cmp.laps.loc["flat", "delta_s"], flat.laptime - base.laptime)
assert cmp.setup.loc["flat", "rear_wing.angle"] == 0.0
corners = corners_frame(flat, baseline=base)  # one row per corner, time gained per corner
sectors = sectors_frame(flat, baseline=base)
assert np.isclose(sectors["time_s"].sum(), flat.laptime)
print(f"{len(corners)} corners; flat loses {corners['dt_segment_s'].sum():+.3f} s over their segments")

# CSV: plain numbers, the units beside it in round_trip.units.json
df = base.to_pandas()  # index s, angles in rad, dimensionless 1
csv = out / "round_trip.csv"
base.export(csv, overwrite=True)
back = pd.read_csv(csv, index_col="s")
units = json.loads((out / "round_trip.units.json").read_text(encoding="utf-8"))
assert all(pd.api.types.is_float_dtype(back[c]) for c in back.columns)  # numbers, no unit row
assert np.array_equal(back.index.to_numpy(), df.index.to_numpy()) and np.array_equal(back["vx"], df["vx"])
assert units["units"]["s"] == "m" and units["units"]["g_lat"] == "1" and units["units"]["delta"] == "rad"
assert units["angle_unit"] == "rad" and units["laptime_s"] == base.laptime
print(f"CSV: {len(back)} rows, {len(back.columns)} columns; units of "
      + ", ".join(f"{c} [{units['units'][c]}]" for c in ("speed", "kappa_path", "g_lat", "delta")))

# Parquet: s is the index again, units in attrs and in each field
pq = out / "round_trip.parquet"
base.export(pq, overwrite=True)
back = pd.read_parquet(pq)
assert back.index.name == "s" and np.array_equal(back.index.to_numpy(), df.index.to_numpy())
assert np.array_equal(back["speed"], df["speed"]) and back.attrs["units"]["ay"] == "m/s^2"
print(f"Parquet: index {back.index.name!r}, top speed {back['speed'].max() * 3.6:.1f} km/h, "
      f"peak lateral {back['g_lat'].abs().max():.2f} g")
print(f"lap: optimised {base.laptime:.3f} s, flat {flat.laptime:.3f} s")
