"""`aerokit plugins new` writes a package whose component passes aerokit's contract checks."""

import importlib
import sys

import pytest
from click.testing import CliRunner

from aerokit.cli import cli
from aerokit.testing import check_device, check_tyre


@pytest.mark.parametrize("kind, name, check", [("device", "gurney_flap", check_device), ("tyre", "lin_tyre", check_tyre)])
def test_skeleton_passes_its_contract(tmp_path, monkeypatch, kind, name, check):
    res = CliRunner().invoke(cli, ["plugins", "new", kind, name, "-d", str(tmp_path)])
    assert res.exit_code == 0, res.output
    root = tmp_path / ("aerokit-" + name.replace("_", "-"))
    pyproject = (root / "pyproject.toml").read_text()
    assert f'{name} = "aerokit_{name}"' in pyproject and "[project.entry-points.aerokit]" in pyproject
    monkeypatch.syspath_prepend(str(root / "src"))
    mod = importlib.import_module(f"aerokit_{name}")
    try:
        cls = getattr(mod, "".join(p.capitalize() for p in name.split("_")))
        kwargs = {"symmetric": True} if kind == "device" else {}
        check(cls, **kwargs)
        source = (root / "src" / f"aerokit_{name}" / f"{kind}.py").read_text()
        assert "aerokit.core" not in source  # the public API only
    finally:
        for m in [m for m in sys.modules if m.startswith(f"aerokit_{name}")]:
            del sys.modules[m]


def test_existing_folder_and_bad_name_are_refused(tmp_path):
    runner = CliRunner()
    assert runner.invoke(cli, ["plugins", "new", "device", "flap", "-d", str(tmp_path)]).exit_code == 0
    again = runner.invoke(cli, ["plugins", "new", "device", "flap", "-d", str(tmp_path)])
    assert again.exit_code == 2 and "already exists" in again.output
    bad = runner.invoke(cli, ["plugins", "new", "device", "Bad-Name", "-d", str(tmp_path)])
    assert bad.exit_code == 2 and "lower-case" in bad.output
    kind = runner.invoke(cli, ["plugins", "new", "fan", "x", "-d", str(tmp_path)])
    assert kind.exit_code == 2
