"""`aerokit convergence`: coarse to fine, each step warm-started, table against the finest."""

import json

import pytest
from click.testing import CliRunner

from aerokit.cli import cli
from tests.conftest import wings, write_config


@pytest.mark.slow
def test_grid_study_on_the_quick_start(tmp_path):
    cfg = write_config(tmp_path, '[track]\nname = "quickstart"\n' + wings())
    res = CliRunner().invoke(cli, ["convergence", str(cfg), "--steps", "40,20", "-o", str(tmp_path / "out"), "--json",
                                   "-q"])
    assert res.exit_code == 0, res.output
    rows = json.loads(res.output)["rows"]
    assert [r["step_m"] for r in rows] == [40.0, 20.0]  # coarse first
    assert all(r["success"] for r in rows)
    assert rows[1]["laptime_diff_percent"] == 0.0 and rows[0]["intervals"] < rows[1]["intervals"]
    assert (tmp_path / "out" / "run-40m.h5").exists() and (tmp_path / "out" / "run-20m.h5").exists()
    again = CliRunner().invoke(cli, ["convergence", str(cfg), "--steps", "40", "-o", str(tmp_path / "out"), "-q"])
    assert again.exit_code == 2 and "already exist" in again.output
    bad = CliRunner().invoke(cli, ["convergence", str(cfg), "--steps", "ten", "-o", str(tmp_path / "o2")])
    assert bad.exit_code == 2 and "--steps" in bad.output
