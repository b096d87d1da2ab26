"""`aerokit plugins new` writes a package whose component passes aerokit's contract checks, in this
process and, built into a wheel, from a plain install beside a non-editable aerokit."""

import importlib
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


def _new(folder: Path, kind: str, name: str) -> Path:
    res = CliRunner().invoke(cli, ["plugins", "new", kind, name, "-d", str(folder)])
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
