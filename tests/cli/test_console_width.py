"""Output that is not a terminal (a pipe, a file, a log) is never cut to a width: no cell is cut
short with '…', every table row is one line, and no NaN is printed raw."""

from __future__ import annotations

import io
import json
import math
import os
import subprocess
import sys

import pytest
from click.testing import CliRunner

from aerokit.cli import cli
from aerokit.cli.common import UNBOUNDED_WIDTH, console
from aerokit.core.results.hdf5 import write_result

from ..conftest import CONFIGS

AEROKIT = [sys.executable, "-c", "from aerokit.cli import main; main()"]


def _line_with(text: str, *needles: str) -> str:
    """The one line of ``text`` that holds the first needle, asserted to hold all of them."""
    lines = [ln for ln in text.splitlines() if needles[0] in ln]
    assert lines, (needles[0], text)
    assert all(n in lines[0] for n in needles), (needles, lines[0])
    return lines[0]


def test_run_into_a_pipe_is_not_cut_and_prints_every_cell_whole(tmp_path):
    out = tmp_path / "quick.h5"
    env = {**os.environ, "COLUMNS": "80", "OMP_NUM_THREADS": "1"}
    proc = subprocess.run([*AEROKIT, "run", str(CONFIGS / "quickstart.toml"), "-o", str(out), "-q"],
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path, env=env,
                          timeout=600)
    assert proc.returncode == 0, proc.stderr
    text = proc.stdout
    assert "…" not in text and "nan" not in text.replace("Solve_Succeeded", "")
    assert max(map(len, text.splitlines())) > 80  # not wrapped at the width of a terminal
    data = json.loads(CliRunner().invoke(cli, ["show", str(out), "--json"]).stdout)
    assert data["parameters"]
    for name, p in data["parameters"].items():  # one line per parameter, every cell whole
        line = _line_with(text, f"│ {name} ", f" {p['value']:.3f} ", f" {p['unit']} ", "optimised in [")
        assert "]" in line.split("optimised in [")[1] and ("(of the" in line or "(optimum inside the bounds)" in line)
    _line_with(text, "checks", "grip usage", "lowest wheel load", "lowest friction coefficient")
    _line_with(text, "GG:", "envelope area", "accelerating")
    # the headings of every table are one line each
    _line_with(text, "┃ parameter", "value", "unit", "how it was set", "d lap / d value")
    _line_with(text, "┃ corner", "dir", "class", "min radius (m)", "mean speed (km/h)", "time (s)")


def test_piped_tables_of_every_command_are_whole(quick_result, tmp_path):
    a, b = tmp_path / "a.h5", tmp_path / "b.h5"
    write_result(quick_result, a)
    write_result(quick_result, b)
    samples = tmp_path / "rw.csv"
    samples.write_text("angle,CD,CL_rear\n" + "\n".join(f"{x},{2.9e-3 * x},{-2.2e-2 * x + 1e-5 * x ** 3}"
                                                         for x in range(0, 31, 3)))
    runner = CliRunner()  # stdout is not a terminal
    commands = [["show", str(a)], ["compare", str(a), str(b)], ["check", str(CONFIGS / "quickstart.toml"), "--defaults"],
                ["plugins"], ["plugins", "static_wing"], ["plugins", "electric_4wd"], ["tracks"],
                ["aero", "fit", str(samples), "--order", "3"]]
    for args in commands:
        res = runner.invoke(cli, args)
        assert res.exit_code == 0, (args, res.output)
        assert "…" not in res.output, (args, res.output)
        assert "nan" not in res.output.lower().replace("nan)", "").replace("nani", ""), args
    text = runner.invoke(cli, ["plugins", "electric_4wd"]).stdout
    _line_with(text, "energy_budget", "kWh")  # a row of the key table on one line
    text = runner.invoke(cli, ["check", str(CONFIGS / "quickstart.toml"), "--defaults"]).stderr
    _line_with(text, "solver.max_iter", "3000")
    text = runner.invoke(cli, ["plugins"]).stdout
    assert max(map(len, text.splitlines())) < 1000  # as wide as the cells, not the unbounded console


def test_the_console_of_a_pipe_is_unbounded_and_sweep_headings_whole():
    from aerokit.presentation.console import sweep_table

    buf = io.StringIO()
    out = console(buf)
    assert not out.is_terminal and out.width == UNBOUNDED_WIDTH
    rows = [{"point": f"p{i}", "config": "c.toml", "track": "quickstart", "powertrain.brake_balance": 0.6 + i / 10,
             "devices.rear_wing.angle": 4.0 + i, "vehicle.roll_stiffness_split": 0.5, "status": "ok",
             "laptime_s": 32.0 + i, "iterations": 40, "wall_s": 3.0} for i in range(3)]
    out.print(sweep_table(rows))
    text = buf.getvalue()
    assert "…" not in text
    _line_with(text, "point", "powertrain brake balance", "rear wing angle", "vehicle roll stiffness split",
               "lap (s)", "vs best (s)", "status")


def test_missing_values_say_why_instead_of_nan(quick_result):
    from aerokit.presentation import analysis_tables, listings, run_tables
    from aerokit.presentation.render import to_rich

    row = {"configuration": "a", "sectors_measured": 60, "sectors": 72,
           **{k: 1.0 for k in ("area", "pure_lateral", "pure_braking", "combined_acceleration", "max_lateral",
                               "max_braking", "max_acceleration")}, "combined_braking": math.nan}
    rows = [{**row, "change_percent": {}}, {**row, "configuration": "b",
                                         "change_percent": {k: (math.nan if k == "combined_braking" else 0.0)
                                                            for k in row}}]
    buf = io.StringIO()
    console(buf).print(to_rich(analysis_tables.gg_envelopes(rows)))
    text = buf.getvalue()
    assert "nan" not in text and "n/a" in text and "never brakes while turning" in text
    assert run_tables._figure(math.nan) == "–"
    buf = io.StringIO()
    console(buf).print(listings.convergence_view([{"step_m": 10.0, "intervals": 3, "variables": 9, "iterations": 1,
                                                   "wall_time_s": 1.0, "laptime_s": 30.0, "success": True}], "t"))
    assert "nan" not in buf.getvalue() and "–" in buf.getvalue()


def test_value_sensitivities_are_per_unit_of_the_value(quick_result):
    import attrs

    from aerokit.core.results.record import ValueSensitivity
    from aerokit.presentation import analysis_tables
    from aerokit.presentation.render import json_rows

    res = attrs.evolve(quick_result, value_sensitivities=(
        ValueSensitivity(key="powertrain.energy_budget", value=5.0, sensitivity=-0.4, step=1e-3),
        ValueSensitivity(key="tyre.mu0", value=1.4, sensitivity=-6.0, step=1e-3)))
    table = analysis_tables.value_sensitivities([("", res)], {"powertrain.energy_budget": "kWh", "tyre.mu0": "-"})
    assert [r["unit"] for r in json_rows(table)] == ["s/kWh", "s per unit"]


@pytest.mark.parametrize("key, unit", [("powertrain.energy_budget", "kWh"), ("vehicle.mass", "kg"),
                                       ("vehicle.mass+vehicle.sprung_mass", "kg"), ("devices.rear_wing.angle", "deg"),
                                       ("aero.nominal.CD", "-"), ("grid.step", "m")])
def test_the_unit_of_a_config_value(session_plugins, key, unit):
    from aerokit.core.config.defaults import value_unit
    from aerokit.core.config.load import load_config

    assert value_unit(load_config(CONFIGS / "quickstart.toml", session_plugins.registry), key) == unit
