"""How the command line reports: plain progress when stderr is not a terminal, logging with
-v/-q, --json on run and check, check --defaults, sweep -o, Dask as an optional part, --version."""

from __future__ import annotations

import json
import re
import sys

import pytest
from click.testing import CliRunner

from aerokit.cli import cli
from aerokit.core.results.sweep_index import read_index

from ..conftest import CONFIGS

COARSE = f'extends = "{(CONFIGS / "quickstart.toml").as_posix()}"\n[grid]\nstep = 25.0\n'


@pytest.fixture
def coarse(tmp_path):
    path = tmp_path / "q.toml"
    path.write_text(COARSE, encoding="utf-8")
    return path


def test_run_piped_prints_stages_and_every_tenth_iteration(coarse, tmp_path):
    res = CliRunner().invoke(cli, ["run", str(coarse), "-o", str(tmp_path / "q.h5")])  # stderr: not a terminal
    assert res.exit_code == 0, res.output
    for stage in ("building the problem", "initial guess", "solve", "checking the solution"):
        assert re.search(rf"^\[ *\d+\.\d s\] {stage}", res.stderr, re.M), res.stderr
    shown = [int(n) for n in re.findall(r"iteration (\d+), objective", res.stderr)]
    assert shown and shown == list(range(0, shown[-1] + 1, 10))
    assert "lap time" in res.stdout and not re.search(r"iteration \d+, objective", res.stdout)


def test_run_quiet_and_json(coarse, tmp_path):
    out = tmp_path / "q.h5"
    res = CliRunner().invoke(cli, ["run", str(coarse), "-o", str(out), "-q"])
    assert res.exit_code == 0 and res.stderr == "", res.stderr
    res = CliRunner().invoke(cli, ["run", str(coarse), "-o", str(out), "--overwrite", "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert data["result_file"] == str(out) and data["success"] is True
    assert sum(data["sector_times_s"]) == pytest.approx(data["laptime_s"])
    assert res.stderr == ""
    shown = json.loads(CliRunner().invoke(cli, ["show", str(out), "--json"]).stdout)
    assert shown["laptime_s"] == data["laptime_s"]


def test_run_verbose_shows_stages_not_our_iteration_lines(coarse, tmp_path):
    res = CliRunner().invoke(cli, ["run", str(coarse), "-o", str(tmp_path / "q.h5"), "-v", "--max-iter", "5"])
    assert "building the problem" in res.stderr
    assert not re.search(r"iteration \d+, objective", res.stderr)


def test_check_json_and_defaults(tmp_path):
    quick = CONFIGS / "quickstart.toml"
    res = CliRunner().invoke(cli, ["check", str(quick), "--json", "--defaults"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert data["valid"] and data["intervals"] == 121 and data["resolved"]["grid"]["step"] == 10.0
    defaults = {d["key"]: d for d in data["defaults"]}
    assert defaults["solver.max_iter"]["value"] == 3000 and defaults["grid.scheme"]["value"] == "legendre"
    assert defaults["track.smoothing"]["unit"] == "m"
    assert "grid.step" not in defaults and "solver.tol" not in defaults  # the quick start sets them
    assert "devices.rear_wing.height" in defaults  # a plugin's default, by device name
    text = CliRunner().invoke(cli, ["check", str(quick), "--defaults"]).stderr  # stdout: the TOML alone
    assert "defaults filled in" in text and "solver.max_iter" in text and "3000" in text
    assert "defaults filled in" not in CliRunner().invoke(cli, ["check", str(quick)]).output
    bad = tmp_path / "bad.toml"
    bad.write_text(COARSE + "[vehicle]\nmass = -1\n", encoding="utf-8")
    res = CliRunner().invoke(cli, ["check", str(bad), "--json"])
    assert res.exit_code == 2
    assert json.loads(res.stdout) == {"config": str(bad), "valid": False,
                                      "problems": [f"{bad}: vehicle.mass: must be > 0 (got -1)"]}


def _sweep(tmp_path):
    (tmp_path / "base.toml").write_text(COARSE, encoding="utf-8")
    path = tmp_path / "sw.toml"
    path.write_text('config = "base.toml"\noutput = "from-file"\n[parameters]\n"devices.rear_wing.angle" = [6.0, 9.0]\n',
                    encoding="utf-8")
    return path


def test_sweep_without_dask_says_what_to_install_and_serial_with_o_works_without_it(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # as if aerokit[sweep] were not installed
    path = _sweep(tmp_path)
    res = CliRunner().invoke(cli, ["sweep", str(path)])
    assert res.exit_code == 2
    assert "pip install 'aerokit[sweep]'" in res.stderr and "--serial" in res.stderr and "Traceback" not in res.output
    assert not (tmp_path / "from-file").exists()  # refused before anything was written
    res = CliRunner().invoke(cli, ["sweep", str(path), "--serial", "-o", str(tmp_path / "elsewhere")])
    assert res.exit_code == 0, res.output
    rows = read_index(tmp_path / "elsewhere" / "index.csv")
    assert [r["status"] for r in rows] == ["ok", "ok"]
    assert not (tmp_path / "from-file").exists()
    # piped: a line per point instead of a progress bar
    assert len(re.findall(r"point p[0-9a-f]+ \(\d of 2\): ok, lap \d+\.\d{3} s", res.stderr)) == 2, res.stderr


def test_version_names_aerokit_casadi_and_ipopt():
    import casadi

    res = CliRunner().invoke(cli, ["--version"])
    assert res.exit_code == 0
    assert re.fullmatch(rf"aerokit \S+ \(CasADi {re.escape(casadi.__version__)}, IPOPT 3\.\d+\.\d+, Python \S+\)\n",
                        res.output), res.output
