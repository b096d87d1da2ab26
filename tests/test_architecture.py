"""The package's dependencies run one way: the import-linter contracts of pyproject.toml.

``lint-imports`` (from the project folder) shows the same report; this test makes a wrong
arrow or an import cycle fail the suite.
"""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_import_contracts_are_kept():
    lint = Path(sys.executable).with_name("lint-imports")
    done = subprocess.run([str(lint), "--config", str(ROOT / "pyproject.toml"), "--no-cache"], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "0 broken" in done.stdout


def test_every_module_is_in_the_layout_and_none_is_over_450_lines():
    """docs/architecture.md names every module of the package, and each stays small enough to read."""
    doc = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    unnamed, long = [], []
    for path in sorted((ROOT / "aerokit").rglob("*.py")):
        if path.name != "__init__.py" and path.name not in doc:
            unnamed.append(str(path.relative_to(ROOT)))
        if len(path.read_text(encoding="utf-8").splitlines()) > 450:
            long.append(str(path.relative_to(ROOT)))
    assert not unnamed, f"not in docs/architecture.md: {unnamed}"
    assert not long, f"over 450 lines: {long}"
