"""One solve from Python: the quick-start car on aerokit's generated 1.2 km circuit, then its
lap, optimised setup and traces as a pandas table.

Run it from the repository's folder (the paths are relative to it), or paste it into a notebook
started there:

    python examples/01_solve.py
"""

import os

import aerokit

# the grid step in metres (configs/quickstart.toml has 10); the tests run the examples coarser
STEP = float(os.environ.get("AEROKIT_EXAMPLE_STEP", "10"))

result = aerokit.solve("configs/quickstart.toml", **{"grid.step": STEP})
print(result)

print("\noptimised setup:")
for p in result.parameters:
    unit = "" if p.unit == "-" else p.unit
    print(f"  {p.name:22s} {p.value:8.3f} {unit:4s} in [{p.lower:g}, {p.upper:g}],"
          f" d lap / d value {p.sensitivity:+.2e} s per {unit or 'unit'}")

df = result.to_pandas()  # one row per collocation point, indexed by the distance s (m)
print(f"\n{len(df)} points, {len(df.columns)} columns; units: "
      + ", ".join(f"{c} [{df.attrs['units'][c]}]" for c in ("t", "vx", "ay", "delta")))
print(df[["t", "vx", "ay", "delta"]].describe().round(3))
print(f"top speed {df['vx'].max() * 3.6:.1f} km/h at s = {df['vx'].idxmax():.0f} m")
