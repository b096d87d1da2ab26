"""The scripts of examples/ run as a user runs them (a fresh Python in a folder that has the
repository's configs), on a coarse grid, and print what they promise."""

from __future__ import annotations

import os
import re
import subprocess
import sys

import pytest

from ..conftest import ROOT

EXAMPLES = sorted((ROOT / "examples").glob("*.py"))


def test_there_are_examples():
    assert [p.name for p in EXAMPLES] == ["01_solve.py", "02_wing_sweep.py", "03_compare_plot.py",
                                         "04_notebook_round_trip.py"]


@pytest.mark.parametrize("script", EXAMPLES, ids=lambda p: p.stem)
def test_example_runs(script, tmp_path):
    (tmp_path / "configs").symlink_to(ROOT / "configs")  # the scripts' paths are relative to the repository
    env = {**os.environ, "AEROKIT_EXAMPLE_STEP": "25", "MPLBACKEND": "Agg"}
    done = subprocess.run([sys.executable, str(script)], cwd=tmp_path, env=env, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    out = done.stdout
    if script.stem == "01_solve":
        assert re.search(r"<Result quickstart: lap \d+\.\d{3} s, success", out)
        assert "vx [m/s]" in out and "top speed" in out
    elif script.stem == "02_wing_sweep":
        builds = [float(b) for b in re.findall(r"build (\d+\.\d+) s", out)]
        assert len(builds) == 3
        assert "2 reused, 1 built" in out  # the loop built the functions once
        assert re.search(r"fastest of these: rear wing at (4|8|12) deg", out)
    elif script.stem == "04_notebook_round_trip":
        folder = tmp_path / "results" / "examples"
        for name in ("round_trip_base.h5", "round_trip_flat.h5", "round_trip.html", "round_trip.csv",
                     "round_trip.units.json", "round_trip.parquet"):
            assert (folder / name).is_file(), name
        assert re.search(r"CSV: \d+ rows, \d+ columns; units of speed \[m/s\], kappa_path \[1/m\], g_lat \[1\], "
                         r"delta \[rad\]", out)
        assert "Parquet: index 's'" in out and re.search(r"flat\s+\d+\.\d+\s+\d+\.\d+", out)
        assert not [p.name for p in folder.iterdir() if p.name.endswith(".tmp")]  # nothing half written
    else:
        png = tmp_path / "results" / "examples" / "compare.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20_000
        lap = re.search(r"optimised (\d+\.\d+) s, flat (\d+\.\d+) s", out)
        assert float(lap[2]) > float(lap[1])  # a fixed flat rear wing is not faster than the optimised one
