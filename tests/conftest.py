"""Shared fixtures: a fresh plugin manager per test, the repository's configs, small solved runs."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ROOT / "configs"
CAR = CONFIGS / "cars" / "drivaer-hpf.toml"


@pytest.fixture
def plugins():
    from aerokit.core.host.plugins import make_plugin_manager

    return make_plugin_manager()


@pytest.fixture(scope="session")
def session_plugins():
    from aerokit.core.host.plugins import make_plugin_manager

    return make_plugin_manager()


def write_config(tmp_path: Path, body: str, name: str = "run.toml") -> Path:
    """A run config extending the study's car, written into ``tmp_path``."""
    path = tmp_path / name
    path.write_text(f'extends = "{CAR.as_posix()}"\n' + body, encoding="utf-8")
    return path


def quickstart_config(tmp_path: Path, plugins, name: str, body: str = "", step: float = 20.0):
    """The quick-start config at ``step`` (coarse by default, for speed) with ``body`` appended, loaded."""
    from aerokit.core.config.load import load_config

    path = tmp_path / f"{name}.toml"
    path.write_text(f'extends = "{(CONFIGS / "quickstart.toml").as_posix()}"\n[grid]\nstep = {step}\n{body}',
                    encoding="utf-8")
    return load_config(path, plugins.registry)


STATIC_WINGS = """
[[devices]]
name = "front_wing"
plugin = "static_wing"
elements = ["FW_L", "FW_R"]
angle = {front}

[[devices]]
name = "rear_wing"
plugin = "static_wing"
elements = ["RW"]
angle = {rear}
"""


def wings(front="10.0", rear="8.0") -> str:
    return STATIC_WINGS.format(front=front, rear=rear)


@pytest.fixture(scope="session")
def quick_result(tmp_path_factory, session_plugins):
    """The quick-start car on the generated circuit at a coarse 20 m step (a few seconds)."""
    from aerokit.core.config.load import load_config
    from aerokit.core.studies.run import run

    tmp = tmp_path_factory.mktemp("quick")
    cfg_path = write_config(tmp, '[track]\nname = "quickstart"\n[grid]\nstep = 20.0\n'
                            + wings("{ optimise = true, min = 0.0, max = 10.0, value = 10.0 }",
                                    "{ optimise = true, min = 0.0, max = 30.0, value = 8.0 }"))
    cfg = load_config(cfg_path, session_plugins.registry)
    return run(cfg, session_plugins, command="pytest")


def shared_tracks() -> Path | None:
    for p in os.environ.get("AEROKIT_TRACK_PATH", "").split(os.pathsep):
        if p and (Path(p) / "Catalunya.csv").is_file():
            return Path(p)
    cand = ROOT.parent / "shared" / "tracks"
    return cand if (cand / "Catalunya.csv").is_file() else None


C4_DEVICES = """
[[devices]]
name = "front_wing"
plugin = "split_front_wing"
left = "active"
right = "active"
initial = 10.0

[[devices]]
name = "rear_wing"
plugin = "tilt_rear_wing"
aoa = "active"
tilt = "active"
"""
