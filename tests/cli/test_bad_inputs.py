"""Every bad input gets a message naming the file, the field and what is allowed, and exit code 2.

The tables below are also the list of bad inputs documented in docs/bad-inputs.md: each case is
one config (extending the study's car unless it replaces the whole file) or one track file,
checked through `aerokit check` exactly as a user would meet it. RUN_CASES are met only by
solving: each is a small `aerokit run` (about a second), with its exit code and message.
"""

import math

import numpy as np
import pytest
from click.testing import CliRunner

from aerokit.cli import cli
from tests.conftest import CAR, wings

QUICK = '[track]\nname = "quickstart"\n'
HEAVY = "[vehicle]\nmass = 15650.0\nsprung_mass = 15460.0\n"  # ten times the study's car (sprung 15,460 kg)
CIRCLE = '[track]\nname = "circle-60"\n[grid]\nstep = 30.0\n'  # a solve of about a second


def _circle_csv(n=200, radius=100.0, width=6.0, *, close=True, mutate=None):
    a = np.linspace(0, 2 * math.pi, n, endpoint=False)
    if not close:
        a = a * 0.8
    rows = [[radius * math.cos(t), radius * math.sin(t), width, width] for t in a]
    if mutate:
        mutate(rows)
    return "# x_m,y_m,w_tr_right_m,w_tr_left_m\n" + "\n".join(",".join(f"{v}" for v in r) for r in rows) + "\n"


def _stadium_csv(radius, width, straight=200.0, spacing=1.0):
    """Two straights joined by half circles of ``radius`` (m), ``width`` (m) each side."""
    pts = []
    for x in np.arange(0.0, straight, spacing):
        pts.append((x, -radius))
    for a in np.arange(-math.pi / 2, math.pi / 2, spacing / radius):
        pts.append((straight + radius * math.cos(a), radius * math.sin(a)))
    for x in np.arange(straight, 0.0, -spacing):
        pts.append((x, radius))
    for a in np.arange(math.pi / 2, 3 * math.pi / 2, spacing / radius):
        pts.append((radius * math.cos(a), radius * math.sin(a)))
    return "# x_m,y_m,w_tr_right_m,w_tr_left_m\n" + "\n".join(f"{x},{y},{width},{width}" for x, y in pts) + "\n"


def _set(i, j, value):
    def f(rows):
        rows[i][j] = value
    return f


def _eight(rows):  # a figure-eight: the centre line crosses itself
    n = len(rows)
    for i in range(n):
        t = 2 * math.pi * i / n
        rows[i][0], rows[i][1] = 300 * math.sin(t), 150 * math.sin(2 * t)


CONFIG_CASES = [
    # (id, config body after `extends = car`, or None to write `raw` as the whole file; expected fragments)
    ("negative mass", "[vehicle]\nmass = -100\n" + QUICK + wings(), ["vehicle.mass", "> 0"]),
    ("torque split outside 0-1", "[powertrain]\ntorque_split = 1.5\n" + QUICK + wings(),
     ["powertrain.torque_split", "1.5"]),
    ("wing bounds inverted", QUICK + wings("{ optimise = true, min = 10.0, max = 0.0, value = 5.0 }"),
     ["devices[0]", "angle", "min"]),
    ("rate limit zero", "[vehicle.steering]\nrate_limit = 0.0\n" + QUICK + wings(),
     ["vehicle.steering.rate_limit", "> 0"]),
    ("unknown key", "[vehicle]\nmasss = 1500\n" + QUICK + wings(), ["vehicle.masss", "unknown key"]),
    ("wrong type", "[vehicle]\nmass = \"heavy\"\n" + QUICK + wings(), ["vehicle.mass", "number"]),
    ("unknown plugin", QUICK + '[[devices]]\nname = "x"\nplugin = "jet_engine"\n', ["jet_engine", "static_wing"]),
    ("unknown tyre plugin", '[tyre]\nplugin = "slick9000"\n' + QUICK + wings(), ["slick9000", "pacejka96"]),
    ("step over a tenth of the track", '[track]\nname = "circle-50"\n[grid]\nstep = 40.0\n' + wings(), ["grid.step", "tenth"]),
    ("missing track", '[track]\nname = "Atlantis"\n' + wings(), ["Atlantis", "Looked in"]),
    ("no track", wings(), ["track"]),
    ("unknown aero coefficient", "[aero]\nnominal = { CX = 0.3 }\n" + QUICK + wings(), ["aero.nominal.CX", "CD"]),
    ("sensitivity to a value not set", "[sensitivities]\nvalues = [\"vehicle.downforce\"]\n" + QUICK + wings(),
     ["sensitivities.values", "vehicle.downforce", "not set"]),
    ("sensitivity to a design parameter", "[sensitivities]\nvalues = [\"powertrain.brake_balance\"]\n" + QUICK
     + wings(), ["powertrain.brake_balance", "design parameter"]),
    ("sensitivity that breaks the config", "[sensitivities]\nvalues = [\"vehicle.mass\"]\n" + QUICK + wings(),
     ["changing vehicle.mass", "vehicle.mass+vehicle.sprung_mass"]),
    ("solver option that loads a library", '[solver]\nlinear_solver = "ma27"\noptions = { hsllib = "/tmp/evil.so" }\n'
     + QUICK + wings(), ["solver.options.hsllib", "shared library", "--hsl-library", "AEROKIT_HSL_LIBRARY"]),
    ("solver option that writes a file", '[solver.options]\noutput_file = "/etc/cron.d/x"\n' + QUICK + wings(),
     ["solver.options.output_file", "writes a file", "--ipopt-log"]),
    ("solver option that reads an option file", '[solver.options]\noption_file_name = "my.opt"\n' + QUICK + wings(),
     ["solver.options.option_file_name", "never reads"]),
    ("unknown solver option", "[solver.options]\nacceptabel_tol = 1e-4\n" + QUICK + wings(),
     ["solver.options.acceptabel_tol", "did you mean acceptable_tol", "docs/security.md"]),
    ("solver option out of range", "[solver.options]\nbound_frac = 0.7\n" + QUICK + wings(),
     ["solver.options.bound_frac", "<= 0.5", "0.7"]),
    ("car ten times as heavy", HEAVY + QUICK + wings(),
     ["vehicle.mass", "static wheel loads", "valid load range", "8.22 kN", "not positive"]),
]
RAW_CASES = [
    ("empty file", "", ["empty"]),
    ("not TOML", "this is = = not toml [", ["not valid TOML"]),
    ("extends a missing file", 'extends = "nowhere.toml"\n', ["nowhere.toml"]),
]
TRACK_CASES = [
    ("open centre line", _circle_csv(close=False), ["not closed"]),
    ("NaN row", _circle_csv(mutate=_set(17, 0, "nan")), ["row", "19"]),
    ("negative width", _circle_csv(mutate=_set(40, 2, -1.0)), ["width", "42"]),
    ("zero width", _circle_csv(mutate=_set(41, 3, 0.0)), ["width", "43"]),
    ("wrong columns", "x,y\n1,2\n3,4\n", ["4 columns"]),
    ("too coarse", _circle_csv(n=12), ["apart", "resample"]),
    ("self-intersecting", _circle_csv(n=400, mutate=_eight), ["crosses itself"]),
    ("tighter than the car can turn", _stadium_csv(radius=3.0, width=1.5), ["tightest turn", "max_angle"]),
    ("inner edge folds over", _stadium_csv(radius=4.0, width=6.0), ["folds over", "s = "]),
]


RUN_CASES = [
    # (id, config body after `extends = car`, extra `aerokit run` arguments, files written in the
    # working directory first, exit code, expected fragments)
    ("loads beyond the tyre's range in the solution", "[vehicle]\nmass = 2817.0\nsprung_mass = 2627.0\n" + CIRCLE
     + wings(), [], {}, 3, ["converged", "not physically valid", "above the tyre's valid load range", "8.2 kN"]),
    ("HSL solver without a usable library", '[solver]\nlinear_solver = "ma27"\n' + CIRCLE + wings(),
     ["--hsl-library", "not-a-library.so"], {"not-a-library.so": "text, not a shared library\n"}, 2,
     ["before its first iteration", "Invalid_Option", "'ma27' needs the HSL library", "not-a-library.so"]),
    ("an ipopt.opt in the working directory", CIRCLE + wings(), [],
     {"ipopt.opt": "output_file written-by-ipopt.txt\nacceptable_iter 0\n"}, 0, ["converged (Solve_Succeeded)"]),
]


def _refused(path, expected, names):
    """`aerokit check` exits 2 with every expected fragment, a file name, and no traceback."""
    res = CliRunner().invoke(cli, ["check", str(path)])
    assert res.exit_code == 2, res.output
    assert "Traceback" not in res.output
    assert any(n in res.output for n in names), res.output
    for frag in expected:
        assert frag in res.output, (frag, res.output)


@pytest.mark.parametrize("case, body, expected", CONFIG_CASES, ids=[c[0] for c in CONFIG_CASES])
def test_bad_config(tmp_path, case, body, expected):
    path = tmp_path / "bad.toml"
    path.write_text(f'extends = "{CAR.as_posix()}"\n' + body)
    _refused(path, expected, ["bad.toml", "Atlantis"])


@pytest.mark.parametrize("case, text, expected", RAW_CASES, ids=[c[0] for c in RAW_CASES])
def test_bad_file(tmp_path, case, text, expected):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    _refused(path, expected, ["bad.toml"])


@pytest.mark.parametrize("case, csv, expected", TRACK_CASES, ids=[c[0] for c in TRACK_CASES])
def test_bad_track(tmp_path, case, csv, expected):
    track = tmp_path / "track.csv"
    track.write_text(csv)
    path = tmp_path / "run.toml"
    path.write_text(f'extends = "{CAR.as_posix()}"\n[track]\npath = "track.csv"\n[grid]\nstep = 5.0\n' + wings())
    _refused(path, expected, ["track.csv"])


REPAIRABLE = [c for c in TRACK_CASES if c[0] in ("NaN row", "negative width", "zero width")]


@pytest.mark.parametrize("case, csv, expected", REPAIRABLE, ids=[c[0] for c in REPAIRABLE])
def test_repair_fixes_a_few_bad_rows_and_says_what_changed(tmp_path, case, csv, expected):
    (tmp_path / "track.csv").write_text(csv)
    path = tmp_path / "run.toml"
    path.write_text(f'extends = "{CAR.as_posix()}"\n[track]\npath = "track.csv"\n[grid]\nstep = 5.0\n' + wings())
    refused = CliRunner().invoke(cli, ["check", str(path)])
    assert refused.exit_code == 2 and "--repair" in refused.output
    res = CliRunner().invoke(cli, ["check", str(path), "--repair"])
    assert res.exit_code == 0, res.output
    assert "repaired" in res.output and "track.csv" in res.output


def test_repair_does_not_close_an_open_line(tmp_path):
    (tmp_path / "track.csv").write_text(_circle_csv(close=False))
    path = tmp_path / "run.toml"
    path.write_text(f'extends = "{CAR.as_posix()}"\n[track]\npath = "track.csv"\n' + wings())
    res = CliRunner().invoke(cli, ["check", str(path), "--repair"])
    assert res.exit_code == 2 and "not closed" in res.output


def run_case(tmp_path, body, args, files):
    """`aerokit run -q` of a config extending the car, in ``tmp_path`` with ``files`` written there first."""
    import os

    for name, text in files.items():
        (tmp_path / name).write_text(text)
    path = tmp_path / "run.toml"
    path.write_text(f'extends = "{CAR.as_posix()}"\n' + body)
    out = tmp_path / "run.h5"
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        res = CliRunner().invoke(cli, ["run", str(path), "-o", str(out), "-q", *args])
    finally:
        os.chdir(cwd)
    return res, out


@pytest.mark.parametrize("case, body, args, files, code, expected", RUN_CASES, ids=[c[0] for c in RUN_CASES])
def test_bad_run(tmp_path, case, body, args, files, code, expected):
    from aerokit import read_result

    res, out = run_case(tmp_path, body, args, files)
    assert res.exit_code == code, res.output
    assert "Traceback" not in res.output
    for frag in expected:
        assert frag in res.output, (frag, res.output)
    if code == 2:  # nothing was solved: nothing is written
        assert not out.exists()
        return
    r = read_result(out)
    assert r.success == (code == 0) and r.solver.success
    if code == 3:  # converged, but the file says why the lap is not one
        assert not r.valid and "valid load range" in r.invalid_reason
        assert r.checks["max_wheel_load_N"] > r.checks["tyre_load_max_N"]
    else:  # the ipopt.opt asked IPOPT to write a file: it was not read
        assert not (tmp_path / "written-by-ipopt.txt").exists()
        assert all(st.options["option_file_name"] == "" for st in r.solver.stages)
