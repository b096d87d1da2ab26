"""Every bad input gets a message naming the file, the field and what is allowed, and exit code 2.

The tables below are also the list of bad inputs documented in docs/bad-inputs.md: each case is
one config (extending the study's car unless it replaces the whole file) or one track file,
checked through `aerokit check` exactly as a user would meet it. RUN_CASES are met only by
solving: each is a small `aerokit run` (about a second), with its exit code and message. The
output cases go through the commands that solve and then write, and must be refused before
anything is solved.
"""

import contextlib
import io
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from rich.console import Console

from aerokit.cli import cli
from aerokit.core.results.atomic import claim_output
from aerokit.core.results.checks import Checks
from aerokit.presentation.console import summary
from tests.conftest import CAR, CONFIGS, ROOT, wings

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


def _fold(rows):  # two points out of order: the centre line folds back and crosses itself (not a bridge)
    rows[200], rows[203] = rows[203], rows[200]


def _device(name, elements, plugin="static_wing"):
    return f'[[devices]]\nname = "{name}"\nplugin = "{plugin}"\nelements = {elements!r}\nangle = 8.0\n'.replace("'", '"')


CONFIG_CASES = [
    # (id, config body after `extends = car`, or None to write `raw` as the whole file; expected fragments)
    ("negative mass", "[vehicle]\nmass = -100\n" + QUICK + wings(), ["vehicle.mass", "> 0"]),
    ("torque split outside 0-1", "[powertrain]\ntorque_split = 1.5\n" + QUICK + wings(),
     ["powertrain.torque_split", "1.5"]),
    ("wing bounds inverted", QUICK + wings("{ optimise = true, min = 10.0, max = 0.0, value = 5.0 }"),
     ["devices.front_wing", "angle", "min"]),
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
    ("mass that does not add up, set in the run file", "[vehicle]\nmass = 1600.0\n" + QUICK + wings(),
     ["bad.toml: vehicle: mass (1600 kg)", "mass set in", "sprung_mass, unsprung_mass_front, unsprung_mass_rear set in",
      "drivaer-hpf.toml"]),
    ("one aero element in two devices", QUICK + wings() + _device("extra_wing", ["RW"]),
     ["bad.toml: devices.extra_wing", "element 'RW'", "devices.rear_wing (in", "counted twice"]),
    ("one aero element twice in a device", QUICK + _device("rear_wing", ["RW", "RW"]),
     ["bad.toml: devices.rear_wing", "element 'RW' twice"]),
    ("unknown aero element", QUICK + _device("rear_wing", ["RX"]),
     ["bad.toml: devices.rear_wing.elements", "no element 'RX'", "FW_L, FW_R, RW, TW"]),
    ("grid given as text", 'grid = "coarse"\n' + QUICK + wings(), ["bad.toml: grid: must be a table", "step"]),
    ("unknown mesh kind", '[grid]\nmesh = "fine"\n' + QUICK + wings(),
     ["bad.toml: grid.mesh", "'uniform', 'adaptive'"]),
    ("adaptive mesh with min_step above max_step", '[grid]\nmesh = "adaptive"\nmin_step = 30.0\nmax_step = 10.0\n'
     + QUICK + wings(), ["bad.toml: grid", "min_step (30 m) must be shorter than max_step (10 m)"]),
    ("adaptive tolerance out of range", '[grid]\nmesh = "adaptive"\ntolerance = 0.5\n' + QUICK + wings(),
     ["bad.toml: grid.tolerance", "0.05"]),
    ("solver given as a number", "solver = 5\n" + QUICK + wings(), ["bad.toml: solver: must be a table", "tol"]),
    ("sensitivities given as text", 'sensitivities = "x"\n' + QUICK + wings(),
     ["bad.toml: sensitivities: must be a table", "values, step"]),
    ("aero given as a number", "aero = 5\n" + QUICK + wings(), ["bad.toml: aero: must be a table", "map, nominal"]),
    ("steering given as a number", "[vehicle]\nsteering = 5\n" + QUICK + wings(),
     ["bad.toml: vehicle.steering: must be a table of max_angle, rate_limit"]),
    ("solver options given as a number", "[solver]\noptions = 5\n" + QUICK + wings(),
     ["bad.toml: solver.options: must be a table"]),
    ("devices given as one table", QUICK + '[devices]\nname = "rear_wing"\nplugin = "static_wing"\n',
     ["bad.toml: devices: must be an array of tables", "[[devices]]"]),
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
     ["vehicle.mass", "static wheel loads", "valid load range", "9.81 kN", "not positive"]),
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
    ("only text", "name,kind,colour,owner\nmonza,fast,red,aci\nimola,hilly,red,aci\n",
     ["no numeric rows", "rows of text", "x_m, y_m, w_tr_right_m, w_tr_left_m"]),
    ("too coarse", _circle_csv(n=12), ["apart", "resample"]),
    ("self-intersecting", _circle_csv(n=400, mutate=_fold), ["crosses itself", "simple closed loop"]),
    ("tighter than the car can turn", _stadium_csv(radius=3.0, width=1.5), ["tightest turn", "max_angle"]),
    ("inner edge folds over", _stadium_csv(radius=4.0, width=6.0), ["folds over", "s = "]),
]


RUN_CASES = [
    # (id, config body after `extends = car`, extra `aerokit run` arguments, files written in the
    # working directory first, exit code, expected fragments)
    ("loads beyond the tyre's range in the solution (a warning)", "[vehicle]\nmass = 2817.0\nsprung_mass = 2627.0\n"
     + CIRCLE + wings(), [], {}, 0, ["WARNING", "a wheel load reaches", "extrapolated"]),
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


# --- plugins: fake distributions (a *.dist-info with entry_points.txt on sys.path) -------------

WING = """from aerokit import hookimpl
from aerokit.plugins.static_wing import StaticWing


@hookimpl
def aerokit_register_devices(registry):
    registry.add_device({name!r}, StaticWing)
"""
COMMANDS = """import click
from aerokit import hookimpl


@hookimpl
def aerokit_add_commands(cli):
    {body}
"""
# a distribution that sorts before aerokit and declares the entry point static_wing (the case)
SHADOW = {"aerodyne-wings": {"static_wing": ("aerodyne_wings", WING.format(name="aerodyne_wing"))}}
TWIN = {"aerodyne-twin": {"aerodyne_twin": ("aerodyne_twin", WING.format(name="static_wing"))}}
PLUGIN_CASES = [
    # (id, fake distributions, environment, extra options of `aerokit check`, exit code, expected fragments)
    ("a distribution declaring a built-in's entry-point name", SHADOW, {}, [], 2,
     ["two distributions declare the aerokit plugin (entry point) 'static_wing'", "aerodyne-wings 1.0",
      "aerokit 0.", "AEROKIT_PLUGIN_PREFER=aerokit", "--disable-plugin aerodyne-wings:static_wing"]),
    ("... settled by preferring aerokit", SHADOW, {"AEROKIT_PLUGIN_PREFER": "aerokit"}, [], 0, ["ok"]),
    ("... settled by disabling the other as DIST:NAME", SHADOW, {}, ["--disable-plugin", "aerodyne-wings:static_wing"],
     0, ["ok"]),
    ("... settled by preferring the other distribution", SHADOW, {"AEROKIT_PLUGIN_PREFER": "aerodyne-wings"}, [], 2,
     ["device plugin 'static_wing' is disabled (AEROKIT_PLUGIN_PREFER=aerodyne-wings chose aerodyne-wings's)"]),
    ("a component name two distributions register", TWIN, {}, [], 2,
     ["two plugins claim the device name 'static_wing'", "aerodyne-twin 1.0", "'static_wing' from aerokit",
      "AEROKIT_PLUGIN_PREFER=aerokit"]),
    ("a disabled plugin asked for", {}, {}, ["--disable-plugin", "static_wing"], 2,
     ["device plugin 'static_wing' is disabled (--disable-plugin static_wing)"]),
    ("a plugin disabled by the environment asked for", {}, {"AEROKIT_DISABLE_PLUGINS": "pacejka96"}, [], 2,
     ["tyre plugin 'pacejka96' is disabled (AEROKIT_DISABLE_PLUGINS=pacejka96)"]),
    ("an unknown name in the disable list", {}, {}, ["--disable-plugin", "statik_wing"], 0,
     ["warning: 'statik_wing' is disabled", "no installed plugin is called that", "static_wing, tilt_rear_wing"]),
]
COMMAND_CASES = [
    # (id, fake distributions; `aerokit --help` runs in a fresh process, as a user starts it)
    ("aerokit_add_commands raises", {"aerodyne-cli": {"aerodyne_cli": ("aerodyne_cli", COMMANDS.format(
        body="raise RuntimeError('no commands today')"))}},
     ["warning: plugin aerodyne_cli from aerodyne-cli 1.0: aerokit_add_commands failed: RuntimeError: "
      "no commands today (at ", "aerodyne_cli.py:7); its commands are not available"]),
    ("aerokit_add_commands replaces a built-in command", {"aerodyne-cli": {"aerodyne_cli": ("aerodyne_cli", COMMANDS.format(
        body="cli.add_command(click.Command('run', help='not the real run'))"))}},
     ["aerokit_add_commands replaced the command run", "Solve the minimum-lap-time problem"]),
]


def write_distributions(folder: Path, dists: dict) -> None:
    """Installed-looking distributions in ``folder``: {name: {entry point: (module, source)}}."""
    for dist, eps in dists.items():
        info = folder / f"{dist.replace('-', '_')}-1.0.dist-info"
        info.mkdir(parents=True)
        (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: 1.0\n")
        (info / "entry_points.txt").write_text("[aerokit]\n" + "".join(f"{ep} = {mod}\n" for ep, (mod, _) in eps.items()))
        for mod, text in eps.values():
            (folder / f"{mod}.py").write_text(text)


@contextlib.contextmanager
def installed(folder: Path, dists: dict):
    """``dists`` importable and found by importlib.metadata while inside."""
    write_distributions(folder, dists)
    sys.path.insert(0, str(folder))
    try:
        yield
    finally:
        sys.path.remove(str(folder))
        for eps in dists.values():
            for mod, _ in eps.values():
                sys.modules.pop(mod, None)


def check_with_plugins(folder: Path, dists: dict, env: dict, options: list):
    with installed(folder, dists):
        return CliRunner().invoke(cli, ["check", str(CONFIGS / "quickstart.toml"), *options],
                                  env={"AEROKIT_PLUGIN_PREFER": None, "AEROKIT_DISABLE_PLUGINS": None, **env})


def help_with_plugins(folder: Path, dists: dict) -> subprocess.CompletedProcess:
    write_distributions(folder, dists)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(folder), str(ROOT)])}
    return subprocess.run([sys.executable, "-m", "aerokit", "run", "--help"], capture_output=True, text=True,
                          env=env, timeout=120)


@pytest.mark.parametrize("case, dists, env, options, code, expected", PLUGIN_CASES, ids=[c[0] for c in PLUGIN_CASES])
def test_plugin_names(tmp_path, case, dists, env, options, code, expected):
    res = check_with_plugins(tmp_path, dists, env, options)
    assert res.exit_code == code, res.output
    assert "Traceback" not in res.output
    for frag in expected:
        assert frag in res.output, (frag, res.output)


@pytest.mark.parametrize("case, dists, expected", COMMAND_CASES, ids=[c[0] for c in COMMAND_CASES])
def test_plugin_commands(tmp_path, case, dists, expected):
    res = help_with_plugins(tmp_path, dists)
    assert res.returncode == 0, res.stderr
    out = res.stdout + res.stderr
    assert "Traceback" not in out
    for frag in expected:
        assert frag in " ".join(out.split()), (frag, out)


# --- strings from files: rich markup and control characters are printed literally --------------

HOSTILE = "[/oops] [bold]x\x1b[31mred\x07\u202eevil"
SHOWN = "[/oops] [bold]x\\x1b[31mred\\x07\\u202eevil"  # how it must appear


def hostile_result(result):
    """``result`` with the hostile string as its track name and its return status."""
    import attrs

    solver = attrs.evolve(result.solver, return_status=HOSTILE)
    return attrs.evolve(result, track=attrs.evolve(result.track, name=HOSTILE), solver=solver)


def _literal(output: str) -> str:
    assert not any(c in output for c in "\x1b\x07\x00\u202e"), repr(output)
    return " ".join(output.split())


def test_show_prints_a_result_files_strings_literally(tmp_path, quick_result):
    from aerokit.core.results.hdf5 import write_result

    path = tmp_path / "hostile.h5"
    write_result(hostile_result(quick_result), path)
    res = CliRunner().invoke(cli, ["show", str(path)], env={"COLUMNS": "200"})
    assert res.exit_code == 0, res.output
    text = _literal(res.output)
    assert f"track {SHOWN} (" in text and f"status converged ({SHOWN})" in text
    console = Console(file=io.StringIO(), width=200)
    console.print(summary(hostile_result(quick_result)))  # as `aerokit run` prints it, titled by the track
    assert f"aerokit result: {SHOWN}" in _literal(console.file.getvalue())


def test_check_prints_a_configs_strings_literally(tmp_path):
    (tmp_path / "[bold]oops.csv").write_text(_circle_csv(n=400))
    path = tmp_path / "run.toml"
    path.write_text(f'extends = "{CAR.as_posix()}"\n[vehicle]\nname = "car\\u001b[31m\\u0000\\u0007\\r"\n'
                    '[track]\npath = "[bold]oops.csv"\n[grid]\nstep = 20.0\n' + wings())
    res = CliRunner().invoke(cli, ["check", str(path)], env={"COLUMNS": "200"})
    assert res.exit_code == 0, res.output
    text = _literal(res.output)
    assert 'name = "car\\u001B[31m\\u0000\\u0007\\r"' in text and "on [bold]oops (628 m)" in text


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
    if r.checks["max_wheel_load_N"] > r.checks["tyre_load_max_N"]:  # valid, with a warning the file keeps
        assert r.valid and not r.invalid_reason
        assert any("extrapolated" in w for w in Checks.from_dict(r.checks).warnings())
    else:  # the ipopt.opt asked IPOPT to write a file: it was not read
        assert not (tmp_path / "written-by-ipopt.txt").exists()
        assert all(st.options["option_file_name"] == "" for st in r.solver.stages)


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

    import aerokit.core.studies.convergence
    import aerokit.core.studies.run
    import aerokit.core.studies.study  # imported before the patch, so that it is undone everywhere
    import aerokit.core.studies.sweep.runner

    for module in (aerokit.core.studies.run, aerokit.core.studies.study, aerokit.core.studies.convergence,
                   aerokit.core.studies.sweep.runner):
        monkeypatch.setattr(module, "run", no_solve)
    code, output = output_case(tmp_path, setup)
    assert code == 2, output
    assert "Traceback" not in output and "solve started" not in output
    for frag in expected:
        assert frag in output, (frag, output)
    assert not [p for p in tmp_path.rglob("*") if p.name.endswith((".tmp", ".aerokit-lock")) and not p.is_symlink()]
