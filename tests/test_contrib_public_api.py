"""Contrib plugins use aerokit's public API only (no aerokit.core internals)."""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PUBLIC = {"aerokit", "aerokit.config", "aerokit.testing"}


def test_contrib_packages_import_only_the_public_api():
    files = list((ROOT / "plugins_contrib").glob("*/src/**/*.py"))
    assert files, "no contrib packages found"
    for path in files:
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            mods = []
            if isinstance(node, ast.ImportFrom) and node.module:
                mods = [node.module]
            elif isinstance(node, ast.Import):
                mods = [a.name for a in node.names]
            for mod in mods:
                if mod.split(".")[0] == "aerokit":
                    assert mod in PUBLIC, f"{path.relative_to(ROOT)} imports {mod}"
