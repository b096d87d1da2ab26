"""`aerokit plugins new` writes a package whose component passes aerokit's contract checks, in this
process and, built into a wheel, from a plain install beside a non-editable aerokit."""

import importlib
import json
import os
import shutil
import subprocess
import sys
import venv
from pathlib import Path

import pytest
from click.testing import CliRunner

from aerokit.cli import cli
from aerokit.scaffold import KINDS
from aerokit.testing import check_device, check_powertrain, check_track_source, check_tyre
from tests.conftest import ROOT

CHECKS = {"device": lambda cls: check_device(cls, symmetric=True), "tyre": check_tyre,
          "powertrain": check_powertrain, "track": lambda cls: check_track_source(cls(), "lap_track")}
NAMES = {"device": "gurney_flap", "tyre": "lin_tyre", "powertrain": "rear_motor", "track": "lap_track"}


def _new(folder: Path, kind: str, name: str, *options: str) -> Path:
    res = CliRunner().invoke(cli, ["plugins", "new", kind, name, "-d", str(folder), *options])
    assert res.exit_code == 0, res.output
    return folder / ("aerokit-" + name.replace("_", "-"))


@pytest.mark.parametrize("kind", KINDS)
def test_skeleton_passes_its_contract(tmp_path, monkeypatch, kind):
    name = NAMES[kind]
    root = _new(tmp_path, kind, name)
    pyproject = (root / "pyproject.toml").read_text()
    assert f'{name} = "aerokit_{name}"' in pyproject and "[project.entry-points.aerokit]" in pyproject
    monkeypatch.syspath_prepend(str(root / "src"))
    mod = importlib.import_module(f"aerokit_{name}")
    try:
        cls = getattr(mod, "".join(p.capitalize() for p in name.split("_")))
        CHECKS[kind](cls)
        source = (root / "src" / f"aerokit_{name}" / f"{kind}.py").read_text()
        assert "aerokit.core" not in source  # the public API only
    finally:
        for m in [m for m in sys.modules if m.startswith(f"aerokit_{name}")]:
            del sys.modules[m]


def test_device_skeleton_has_a_static_mode_a_design_parameter_and_an_output(tmp_path, monkeypatch):
    from aerokit.testing import build

    root = _new(tmp_path, "device", "flap")
    monkeypatch.syspath_prepend(str(root / "src"))
    try:
        from aerokit_flap import Flap

        active = build(Flap)
        static = build(Flap, {"mode": "static", "static_deploy": {"optimise": True, "min": 0.0, "max": 1.0}})
        assert [c.name for c in active.controls()] == ["deploy"] and active.parameters() == ()
        assert static.controls() == () and [(p.name, p.optimise) for p in static.parameters()] == [("deploy", True)]
        (out,) = active.outputs({"deploy": 1.0}, _point(vx=50.0))
        assert out.name == "downforce" and out.unit == "N"
    finally:
        for m in [m for m in sys.modules if m.startswith("aerokit_flap")]:
            del sys.modules[m]


def test_device_skeleton_with_a_state_and_a_summary(tmp_path, monkeypatch):
    root = _new(tmp_path, "device", "warm_flap", "--state", "--summary", "a flap whose actuator heats")
    monkeypatch.syspath_prepend(str(root / "src"))
    try:
        from aerokit_warm_flap import WarmFlap

        dev = check_device(WarmFlap, symmetric=True)
        assert [x.name for x in dev.states()] == ["temperature"] and dev.summary == "a flap whose actuator heats"
        assert [s.name for s in dev.summaries()] == ["peak_temperature"]
        assert 'description = "a flap whose actuator heats"' in (root / "pyproject.toml").read_text()
        assert "AEROKIT_PLUGIN_API = 2" in (root / "src" / "aerokit_warm_flap" / "__init__.py").read_text()
    finally:
        for m in [m for m in sys.modules if m.startswith("aerokit_warm_flap")]:
            del sys.modules[m]
    bad = CliRunner().invoke(cli, ["plugins", "new", "tyre", "t", "--state", "-d", str(tmp_path)])
    assert bad.exit_code == 2 and "only the device skeleton has a state option" in bad.output


def _point(vx):
    from aerokit import PointState

    return PointState(s=0.0, kappa=0.0, vx=vx, vy=0.0, yaw_rate=0.0, ax=0.0, ay=0.0)


def test_existing_folder_and_bad_name_are_refused(tmp_path):
    runner = CliRunner()
    assert runner.invoke(cli, ["plugins", "new", "device", "flap", "-d", str(tmp_path)]).exit_code == 0
    again = runner.invoke(cli, ["plugins", "new", "device", "flap", "-d", str(tmp_path)])
    assert again.exit_code == 2 and "already exists" in again.output
    bad = runner.invoke(cli, ["plugins", "new", "device", "Bad-Name", "-d", str(tmp_path)])
    assert bad.exit_code == 2 and "lower-case" in bad.output
    kind = runner.invoke(cli, ["plugins", "new", "fan", "x", "-d", str(tmp_path)])
    assert kind.exit_code == 2


# --- the kit from a plain install: wheels in a fresh virtual environment ---------------------------

def _run(args, **kw) -> subprocess.CompletedProcess:
    res = subprocess.run([str(a) for a in args], capture_output=True, text=True, timeout=900, **kw)
    assert res.returncode == 0, f"{' '.join(map(str, args))}\n{res.stdout[-3000:]}\n{res.stderr[-3000:]}"
    return res


@pytest.mark.slow
def test_skeletons_pass_their_own_tests_from_wheel_installs(tmp_path):
    # aerokit from a copy of the checkout (its data folder links into configs/: copied as links)
    src = tmp_path / "aerokit-src"
    src.mkdir()
    for part in ("aerokit", "configs"):
        shutil.copytree(ROOT / part, src / part, symlinks=True, ignore=shutil.ignore_patterns("__pycache__"))
    for part in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy(ROOT / part, src / part)
    env_dir = tmp_path / "venv"
    venv.create(env_dir, with_pip=True)
    py = env_dir / "bin" / "python"
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV", "PYTHONHOME")}
    env["PATH"] = f"{env_dir / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    pip = [py, "-m", "pip", "-q"]
    _run([*pip, "install", "setuptools>=77", "pytest>=7.4"], env=env)
    wheels = tmp_path / "wheels"
    _run([*pip, "wheel", "--no-deps", "--no-build-isolation", "-w", wheels, src], env=env)
    (aerokit_wheel,) = wheels.glob("aerokit-*.whl")
    _run([*pip, "install", aerokit_wheel], env=env)
    roots = {kind: _new(tmp_path / "skeletons", kind, NAMES[kind]) for kind in KINDS}
    roots["device with a state"] = _new(tmp_path / "skeletons", "device", "hot_flap", "--state",
                                        "--summary", "a flap whose actuator heats")
    for root in roots.values():
        _run([*pip, "wheel", "--no-deps", "--no-build-isolation", "-w", wheels, root], env=env)
    _run([*pip, "install", "--no-deps", *[w for w in wheels.glob("*.whl") if w != aerokit_wheel]], env=env)
    # the installed aerokit is the wheel's, not this checkout
    where = _run([py, "-c", "import aerokit; print(aerokit.__file__)"], env=env, cwd=tmp_path).stdout.strip()
    assert Path(where).is_relative_to(env_dir), where
    for kind, root in roots.items():
        res = _run([py, "-m", "pytest", "-q", "-p", "no:cacheprovider", "tests"], env=env, cwd=root)
        assert " passed" in res.stdout and "failed" not in res.stdout and "skipped" not in res.stdout, res.stdout
    listed = _run([env_dir / "bin" / "aerokit", "plugins", "gurney_flap", "--json"], env=env, cwd=tmp_path).stdout
    assert '"distribution": "aerokit-gurney-flap"' in listed and '"key": "static_deploy"' in listed
    # aerokit.testing of the installed wheel catches every state mistake of docs/plugins.md's table
    cases = tmp_path / "state-mistakes.json"
    cases.write_text(json.dumps(_state_mistakes()))
    script = tmp_path / "check_mistakes.py"
    script.write_text(_CHECK_MISTAKES)
    res = _run([py, script, cases], env=env, cwd=tmp_path)
    assert res.stdout.strip() == f"{len(json.loads(cases.read_text()))} caught", res.stdout


def _state_mistakes() -> list[dict]:
    """The state mistakes of tests/plugins/test_plugin_mistakes.py as plain data: the module, the
    kind and table of its component, and what aerokit.testing must say."""
    import tomllib

    from tests.conftest import CAR
    from tests.plugins.test_plugin_mistakes import IDENTITY, STATE_MISTAKES

    out = []
    for case, source, config, expected in STATE_MISTAKES:
        data = tomllib.loads(config.replace(f'extends = "{CAR.as_posix()}"\n', ""))
        kind = "device" if "devices" in data else "powertrain"
        table = data["devices"][0] if kind == "device" else data["powertrain"]
        out.append({"case": case, "source": source, "kind": kind,
                    "table": {k: v for k, v in table.items() if k not in ("name", "plugin")},
                    "expected": [f for f in expected if f not in IDENTITY]})
    return out


_CHECK_MISTAKES = """
import importlib.util, json, sys, tempfile
from pathlib import Path
from aerokit.testing import ContractError, check_device, check_powertrain

class Recorder:
    def __init__(self):
        self.added = {}
    def __getattr__(self, name):
        return lambda key, obj: self.added.setdefault(name, obj)

caught = 0
for i, c in enumerate(json.loads(Path(sys.argv[1]).read_text())):
    path = Path(tempfile.mkdtemp()) / "bad_plugin.py"
    path.write_text(c["source"])
    spec = importlib.util.spec_from_file_location(f"bad_{i}", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    rec = Recorder()
    getattr(mod, "aerokit_register_" + ("devices" if c["kind"] == "device" else "powertrains"))(rec)
    (cls,) = rec.added.values()
    try:
        (check_device if c["kind"] == "device" else check_powertrain)(cls, c["table"])
    except ContractError as exc:
        text = " ".join(str(exc).split())
        missing = [f for f in c["expected"] if f not in text]
        if missing:
            sys.exit(f"{c['case']}: said {text!r}, not {missing!r}")
        caught += 1
    else:
        sys.exit(f"{c['case']}: not caught")
print(f"{caught} caught")
"""
