"""Every bad input gets a message naming the file, the field and what is allowed, and exit code 2.

The table below is also the list of bad inputs documented in docs/bad-inputs.md: each case is
one config (extending the study's car unless it replaces the whole file) or one track file,
checked through `aerokit check` exactly as a user would meet it. The output cases go through the
commands that solve and then write, and must be refused before anything is solved.
"""

import contextlib
import math

import numpy as np
import pytest
from click.testing import CliRunner

from aerokit.cli import cli
from aerokit.core.atomic import claim_output
from tests.conftest import CAR, wings

QUICK = '[track]\nname = "quickstart"\n'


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


def _file(tmp, name="afile"):
    (tmp / name).write_text("a file, not a folder\n")
    return tmp / name


def _held(path):
    """The output claimed by another writer (held while the command runs)."""
    return claim_output(path, overwrite=True)


def _link_lock(tmp):
    (tmp / ".out.h5.aerokit-lock").symlink_to(_file(tmp, "victim.txt"))
    return tmp / "out.h5"


def _sweep_file(tmp, cfg, output):
    p = tmp / "sw.toml"
    p.write_text(f'config = "{cfg.name}"\noutput = "{output}"\n[parameters]\n"vehicle.mass" = [1565.0, 1600.0]\n')
    return p


OUTPUT_CASES = [
    # (id, setup(tmp, config) -> (command line, context held while it runs), expected fragments)
    ("run: output folder is a file",
     lambda t, c: (["run", str(c), "-o", str(_file(t) / "out.h5")], None), ["afile", "exists and is not a folder"]),
    ("run: output folder under a file",
     lambda t, c: (["run", str(c), "-o", str(_file(t) / "sub" / "out.h5")], None),
     ["sub", "a part of its path is a file"]),
    ("run: output exists", lambda t, c: (["run", str(c), "-o", str(_file(t, "out.h5"))], None),
     ["out.h5 already exists", "--overwrite"]),
    ("run: output being written by another run",
     lambda t, c: (["run", str(c), "-o", str(t / "out.h5"), "--overwrite"], _held(t / "out.h5")),
     ["out.h5 is being written by another aerokit process", ".out.h5.aerokit-lock"]),
    ("run: lock file planted as a link", lambda t, c: (["run", str(c), "-o", str(_link_lock(t))], None),
     ["cannot lock", "is a symbolic link"]),
    ("study: output folder under a file", lambda t, c: (["study", str(c), "-o", str(_file(t) / "sub")], None),
     ["afile/sub", "a part of its path is a file"]),
    ("convergence: an output being written by another run",
     lambda t, c: (["convergence", str(c), "--steps", "40,20", "-o", str(t / "conv")],
                   _held(t / "conv" / "run-20m.h5")),
     ["run-20m.h5 is being written by another aerokit process"]),
    ("sweep: output folder is a file",
     lambda t, c: (["sweep", str(_sweep_file(t, c, _file(t).name)), "--serial"], None),
     ["afile", "exists and is not a folder"]),
    ("sweep: the same sweep running already",
     lambda t, c: (["sweep", str(_sweep_file(t, c, "out")), "--serial"], _held(t / "out" / "index.csv")),
     ["index.csv is being written by another aerokit process"]),
]


def output_case(tmp, setup):
    """Run one output case in ``tmp``: (exit code, output). Fails the test if a solve starts."""
    cfg = tmp / "run.toml"
    cfg.write_text(f'extends = "{CAR.as_posix()}"\n' + QUICK + "[grid]\nstep = 20.0\n" + wings())
    args, held = setup(tmp, cfg)
    with held or contextlib.nullcontext():
        res = CliRunner().invoke(cli, args)
    return res.exit_code, res.output


@pytest.mark.parametrize("case, setup, expected", OUTPUT_CASES, ids=[c[0] for c in OUTPUT_CASES])
def test_output_refused_before_the_solve(tmp_path, monkeypatch, case, setup, expected):
    def no_solve(*a, **k):
        raise AssertionError("the solve started before the output was checked")

    import aerokit.core.convergence
    import aerokit.core.run
    import aerokit.core.study  # imported before the patch, so that it is undone everywhere

    for module in (aerokit.core.run, aerokit.core.study, aerokit.core.convergence):
        monkeypatch.setattr(module, "run", no_solve)
    code, output = output_case(tmp_path, setup)
    assert code == 2, output
    assert "Traceback" not in output and "solve started" not in output
    for frag in expected:
        assert frag in output, (frag, output)
    assert not [p for p in tmp_path.rglob("*") if p.name.endswith((".tmp", ".aerokit-lock")) and not p.is_symlink()]
