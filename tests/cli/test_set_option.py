"""``--set KEY=VALUE`` on run, check, study, sweep and convergence, and ``aerokit check`` writing
the resolved configuration as a TOML file that runs the same problem."""

from __future__ import annotations

import os
import subprocess
import sys
import tomllib

import click
import pytest
from click.testing import CliRunner

from aerokit.cli import cli
from aerokit.cli.common import _parse_sets
from aerokit.core.config.load import load_config
from aerokit.core.results.hdf5 import read_result

from ..conftest import CONFIGS

QUICK = str(CONFIGS / "quickstart.toml")
AEROKIT = [sys.executable, "-c", "from aerokit.cli import main; main()"]
MAP = CONFIGS / "aero" / "drivaer-hpf-table4.toml"


def _relative(path, folder) -> str:
    return os.path.relpath(os.path.realpath(path), os.path.realpath(folder)).replace(os.sep, "/")


@pytest.mark.parametrize("text, value", [("6", 6), ("6.0", 6.0), ("true", True), ('"x"', "x"), ("[1, 2]", [1, 2]),
                                         ("quickstart-3d", "quickstart-3d"), ("abc", "abc"), ("1e3", 1000.0),
                                         ("{ optimise = false, value = 4.0 }", {"optimise": False, "value": 4.0}),
                                         ("1\ny = 2", "1\ny = 2"), ("", "")])
def test_values_are_toml_values_else_strings(text, value):
    assert _parse_sets(None, None, (f"devices.rear_wing.angle={text}",)) == {"devices.rear_wing.angle": value}


@pytest.mark.parametrize("item", ["grid.step", "=3", "grid=3", "grid..step=3", "extends.x=1", ".step=2"])
def test_an_item_that_is_not_key_equals_value_is_a_usage_error(item):
    with pytest.raises(click.BadParameter):
        _parse_sets(None, None, (item,))


def _sweep(tmp_path):
    path = tmp_path / "sw.toml"
    path.write_text(f'config = "{CONFIGS.as_posix()}/quickstart.toml"\noutput = "out"\n[parameters]\n'
                    '"devices.rear_wing.angle" = [6.0, 9.0]\n', encoding="utf-8")
    return str(path)


@pytest.mark.parametrize("command", ["run", "check", "study", "sweep", "convergence"])
@pytest.mark.parametrize("item, fragments", [
    ("grid.stepp=3", ["--set: grid.stepp: unknown key; allowed keys here:", "step"]),
    ("devices.nope.angle=3", ["--set: devices.nope.angle: no device named 'nope'", "its devices: front_wing"]),
    ("grid.step=abc", ["--set: grid.step: must be a number", "'abc'"]),
    ("grid.step", ["Invalid value for --set", "KEY=VALUE"]),
])
def test_errors_name_set_and_the_key_and_exit_2(tmp_path, command, item, fragments):
    target = {"sweep": [_sweep(tmp_path), "--serial"], "study": [QUICK, "-o", str(tmp_path)],
              "run": [QUICK, "-o", str(tmp_path / "r.h5")], "convergence": [QUICK, "-o", str(tmp_path)]}
    res = CliRunner().invoke(cli, [command, *target.get(command, [QUICK]), "--set", item])
    assert res.exit_code == 2, res.output
    for frag in fragments:
        assert frag in res.output, (frag, res.output)
    assert "Traceback" not in res.output
    assert not list(tmp_path.glob("*.h5"))


def test_check_to_a_file_writes_the_resolved_toml_that_runs_the_same_lap(tmp_path, session_plugins):
    """check > sub/r.toml from another folder: stdout holds only the TOML, its paths relative to
    sub/; it loads as the same configuration and solves to the same lap."""
    sets = ["--set", "grid.step=40", "--set", "devices.rear_wing.angle=6.0"]
    (tmp_path / "sub").mkdir()
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    with open(tmp_path / "sub" / "r.toml", "w", encoding="utf-8") as f:
        proc = subprocess.run([*AEROKIT, "check", QUICK, *sets], stdout=f, stderr=subprocess.PIPE, text=True,
                              cwd=tmp_path, env=env, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr.startswith("ok: 30 intervals"), proc.stderr
    text = (tmp_path / "sub" / "r.toml").read_text(encoding="utf-8")
    data = tomllib.loads(text)
    assert data["aero"]["map"] == _relative(MAP, tmp_path / "sub")
    assert data["grid"]["step"] == 40 and "extends" not in data
    reg = session_plugins.registry
    original = load_config(QUICK, reg).with_values({"grid.step": 40, "devices.rear_wing.angle": 6.0})
    resolved = load_config(tmp_path / "sub" / "r.toml", reg)
    assert resolved.data == original.data and resolved.text == original.text
    # -o: the same TOML, paths relative to its own folder; stdout stays empty
    res = CliRunner().invoke(cli, ["check", QUICK, *sets, "-o", str(tmp_path / "o.toml")])
    assert res.exit_code == 0 and res.stdout == "", res.output
    assert load_config(tmp_path / "o.toml", reg).data == original.data
    assert tomllib.loads((tmp_path / "o.toml").read_text())["aero"]["map"] == _relative(MAP, tmp_path)
    assert CliRunner().invoke(cli, ["check", QUICK, "-o", str(tmp_path / "o.toml")]).exit_code == 2  # exists
    # a pipe or CliRunner: the TOML alone on stdout, the outcome on stderr
    res = CliRunner().invoke(cli, ["check", QUICK, *sets, "--defaults"])
    assert res.exit_code == 0
    assert tomllib.loads(res.stdout)["grid"]["step"] == 40
    assert "defaults filled in" in res.stderr and "ok: 30 intervals" in res.stderr
    # the same lap: the original with --set and the resolved file
    laps = []
    for args in (["run", QUICK, *sets], ["run", str(tmp_path / "sub" / "r.toml")]):
        out = tmp_path / f"lap{len(laps)}.h5"
        res = CliRunner().invoke(cli, [*args, "-o", str(out), "-q"])
        assert res.exit_code == 0, res.output
        laps.append(read_result(out))
    assert laps[0].laptime == pytest.approx(laps[1].laptime, rel=1e-9, abs=1e-9)
    assert laps[0].solver.n_variables == laps[1].solver.n_variables
    # the result file records the configuration with the values set
    stored = tomllib.loads(laps[0].config_text)
    assert stored["grid"]["step"] == 40
    assert next(d for d in stored["devices"] if d["name"] == "rear_wing")["angle"] == 6.0
    shown = CliRunner().invoke(cli, ["show", str(tmp_path / "lap0.h5")]).stdout
    assert "rear_wing.angle" in shown and "fixed" in shown


def test_study_sets_each_configuration(tmp_path):
    res = CliRunner().invoke(cli, ["study", QUICK, "-o", str(tmp_path), "--set", "grid.step=40", "-q",
                                   "--set", "powertrain.brake_balance=0.7"])
    assert res.exit_code == 0, res.output
    stored = tomllib.loads(read_result(tmp_path / "quickstart.h5").config_text)
    assert stored["grid"]["step"] == 40 and stored["powertrain"]["brake_balance"] == 0.7


def test_sweep_sets_the_base_configuration_and_the_points_know_it(tmp_path, session_plugins):
    from aerokit.core.studies.sweep.spec import expand, load_sweep

    path = _sweep(tmp_path)
    plain = expand(load_sweep(path), session_plugins.registry, write=False)
    spec = load_sweep(path, overrides={"grid.step": 40, "devices.rear_wing.angle": 1.0}, origin="--set")
    points = expand(spec, session_plugins.registry, write=False)
    assert {p.id for p in points}.isdisjoint({p.id for p in plain})  # another base: other points
    for p in points:
        data = tomllib.loads(p.text)
        assert data["grid"]["step"] == 40
        rear = next(d for d in data["devices"] if d["name"] == "rear_wing")
        assert rear["angle"] in (6.0, 9.0)  # the swept value wins over the one set in the base
        assert "# set in the base: grid.step = 40" in p.text
