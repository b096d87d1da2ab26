"""The command line as a user types it: exit codes, messages, files."""

import json

import pytest
from click.testing import CliRunner

from aerokit.cli import cli
from tests.conftest import CONFIGS, wings, write_config


@pytest.fixture
def runner():
    return CliRunner()


def test_help_explains(runner):
    res = runner.invoke(cli, ["--help"])
    assert res.exit_code == 0
    assert "aerokit run configs/quickstart.toml" in res.output
    res = runner.invoke(cli, ["run", "--help"])
    assert res.exit_code == 0 and "--overwrite" in res.output and "exit code is 3" in res.output


def test_plugins_json_lists_builtins_with_distribution(runner):
    res = runner.invoke(cli, ["plugins", "--json"])
    assert res.exit_code == 0
    data = json.loads(res.output)
    comps = {(c["kind"], c["name"]): c for c in data["components"]}
    for key in [("device", "static_wing"), ("tyre", "pacejka96"), ("powertrain", "electric_4wd"),
                ("track", "csv_track"), ("track", "generated")]:
        assert comps[key]["distribution"] == "aerokit"
        assert comps[key]["version"]
    hooks = {p["name"]: p["hooks"] for p in data["plugins"]}
    assert hooks["static_wing"] == ["aerokit_register_devices"]
    assert hooks["pacejka96"] == ["aerokit_register_tyres"]


def test_plugins_table(runner):
    res = runner.invoke(cli, ["plugins"])
    assert res.exit_code == 0 and "pacejka96" in res.output


def test_plugins_name_lists_its_options(runner):
    res = runner.invoke(cli, ["plugins", "static_wing", "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.output)
    assert (data["kind"], data["name"], data["distribution"]) == ("device", "static_wing", "aerokit")
    opts = {o["key"]: o for o in data["options"]}
    assert list(opts) == ["elements", "angle", "map", "height"]
    assert opts["angle"] == {"key": "angle", "type": "number, or {value, optimise, min, max}", "required": True,
                             "default": None, "range": "", "unit": "deg",
                             "description": "wing angle: a number (fixed) or {optimise = true, min, max, value}"}
    assert (opts["height"]["range"], opts["height"]["unit"], opts["height"]["default"]) == ("> 0", "m", None)
    power = {o["key"]: o for o in json.loads(runner.invoke(cli, ["plugins", "--json", "electric_4wd"]).output)["options"]}
    assert power["torque_split"]["range"] == "0 to 1" and power["exclusive_at"]["range"] == "one of 'mesh', 'all'"
    assert power["drive_rate_limit"]["default"] == 2e4 and power["max_power"]["required"]
    table = runner.invoke(cli, ["plugins", "pacejka96"], env={"COLUMNS": "160"})
    assert table.exit_code == 0 and "keys of the [tyre] table" in table.output
    assert "slip_limit_points" in table.output and "one of 'interval', 'all'" in table.output
    unknown = runner.invoke(cli, ["plugins", "statik_wing"])
    assert unknown.exit_code == 2 and "no installed plugin or component is called 'statik_wing'" in unknown.output


def test_one_spelling_of_the_disable_option_on_every_command_that_loads_plugins(runner):
    for command in (["plugins"], ["tracks"], ["check", "x.toml"], ["run", "x.toml"], ["study", "x.toml"],
                    ["sweep", "x.toml"], ["convergence", "x.toml"]):
        helped = runner.invoke(cli, [*command[:1], "--help"])
        assert "--disable-plugin NAME" in helped.output, command
        old = runner.invoke(cli, [*command, "--disable", "static_wing"])
        assert old.exit_code == 2 and "No such option '--disable'. Did you mean '--disable-plugin'?" in old.output, command
    res = runner.invoke(cli, ["tracks", "--json", "--disable-plugin", "generated_tracks"])
    assert res.exit_code == 0 and "quickstart" not in {t["name"] for t in json.loads(res.output)["tracks"]}


def test_tracks_lists_generated(runner):
    res = runner.invoke(cli, ["tracks", "--json"])
    assert res.exit_code == 0
    names = {t["name"] for t in json.loads(res.output)["tracks"]}
    assert "quickstart" in names


def test_config_error_exit_2_names_file_and_key(runner, tmp_path):
    path = write_config(tmp_path, '[vehicle]\nmass = -3\n[track]\nname = "quickstart"\n' + wings())
    out = tmp_path / "out.h5"
    res = runner.invoke(cli, ["run", str(path), "-o", str(out)])
    assert res.exit_code == 2
    assert "vehicle.mass: must be > 0 (got -3" in res.output
    assert "Traceback" not in res.output
    assert not out.exists()


def test_missing_track_says_where_it_looked(runner, tmp_path, monkeypatch):
    monkeypatch.setenv("AEROKIT_TRACK_PATH", str(tmp_path))
    path = write_config(tmp_path, '[track]\nname = "Atlantis"\n' + wings())
    res = runner.invoke(cli, ["run", str(path), "-o", str(tmp_path / "o.h5")])
    assert res.exit_code == 2
    assert "track 'Atlantis' not found" in res.output and str(tmp_path) in res.output
    assert "AEROKIT_TRACK_PATH" in res.output


def test_check_prints_problem_size(runner):
    res = runner.invoke(cli, ["check", str(CONFIGS / "quickstart.toml")])
    assert res.exit_code == 0, res.output
    assert "intervals" in res.output and "variables" in res.output


def test_run_show_and_refuse_overwrite(runner, tmp_path):
    path = write_config(tmp_path, '[track]\nname = "quickstart"\n[grid]\nstep = 25.0\n' + wings())
    out = tmp_path / "q.h5"
    res = runner.invoke(cli, ["run", str(path), "-o", str(out), "-q"])
    assert res.exit_code == 0, res.output
    assert "lap time" in res.output and out.exists()
    res = runner.invoke(cli, ["show", str(out), "--json"])
    assert res.exit_code == 0
    data = json.loads(res.output)
    assert data["success"] and 20 < data["laptime_s"] < 60
    res = runner.invoke(cli, ["run", str(path), "-o", str(out), "-q"])
    assert res.exit_code == 2 and "already exists" in res.output


def test_show_bad_file(runner, tmp_path):
    bad = tmp_path / "bad.h5"
    bad.write_bytes(b"not hdf5")
    res = runner.invoke(cli, ["show", str(bad)])
    assert res.exit_code == 2 and "not a readable HDF5 file" in res.output


def test_solver_failure_exit_3_still_writes_the_marked_result(runner, tmp_path):
    path = write_config(tmp_path, '[track]\nname = "quickstart"\n[grid]\nstep = 25.0\n' + wings())
    out = tmp_path / "fail.h5"
    res = runner.invoke(cli, ["run", str(path), "-o", str(out), "-q", "--max-iter", "3"])
    assert res.exit_code == 3
    assert "did not converge" in res.output and "Maximum_Iterations_Exceeded" in res.output
    import aerokit

    r = aerokit.read_result(out)
    assert not r.success and r.solver.return_status == "Maximum_Iterations_Exceeded"
    res = runner.invoke(cli, ["show", str(out)])
    assert "NOT converged" in res.output and "not a valid lap time" in res.output


def test_ipopt_log_is_written_only_where_the_command_line_says(runner, tmp_path):
    path = write_config(tmp_path, '[track]\nname = "circle-60"\n[grid]\nstep = 30.0\n' + wings())
    log = tmp_path / "ipopt.log"
    log.write_text("an older log\n")
    res = runner.invoke(cli, ["run", str(path), "-o", str(tmp_path / "r.h5"), "-q", "--ipopt-log", str(log)])
    assert res.exit_code == 0, res.output
    text = log.read_text()
    assert "older" not in text and text.count("EXIT: Optimal Solution Found") == 1
    import aerokit

    (stage,) = aerokit.read_result(tmp_path / "r.h5").solver.stages
    assert f"Number of Iterations....: {stage.iterations}" in text  # the result's count is IPOPT's
    res = runner.invoke(cli, ["run", str(path), "-o", str(tmp_path / "s.h5"), "-q", "--ipopt-log",
                              str(tmp_path / "no" / "ipopt.log")])
    assert res.exit_code == 2 and "does not exist" in res.output and not (tmp_path / "s.h5").exists()
