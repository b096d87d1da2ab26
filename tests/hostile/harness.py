"""One hostile or faulty input as a user meets it: files written into a folder, one aerokit
command, its exit code and what its output must (and must not) say, within a time limit.

Each area's cases are a list of :class:`Case` in a ``test_*.py`` module of this package; the
table of all of them is written into docs/bad-inputs.md by ``python -m tests.hostile.doc``.
A case runs in-process (click's runner) under an alarm, so a hang fails the case after
``seconds`` instead of stalling the suite.
"""

from __future__ import annotations

import os
import re
import signal
from collections.abc import Callable, Sequence
from pathlib import Path

import attrs
from click.testing import CliRunner, Result

from tests.conftest import CAR, ROOT

#: no case may take longer than this (a hang is a failure)
LIMIT_S = 10.0


class Hang(Exception):
    pass


@attrs.frozen
class Case:
    """``make(folder)`` writes the case's files and returns the command's arguments (after ``aerokit``)."""

    id: str
    make: Callable[[Path], Sequence[str]]
    code: int
    expect: tuple[str, ...] = ()  # fragments the output holds
    refuse: tuple[str, ...] = ()  # fragments it must not hold (a file's content, a false success)
    seconds: float = LIMIT_S
    after: Callable[[Path, Result], None] | None = None  # further checks on the folder (no half-written file)
    env: dict[str, str] | None = None  # environment variables set for the command


def config(folder: Path, body: str, name: str = "run.toml", car: bool = True) -> Path:
    """A run config extending the study's car (unless ``car`` is False) written into ``folder``."""
    path = folder / name
    path.write_text((f'extends = "{CAR.as_posix()}"\n' if car else "") + body, encoding="utf-8")
    return path


def quick(folder: Path, body: str = "", name: str = "run.toml") -> Path:
    """The quick-start config with ``body`` appended."""
    path = folder / name
    path.write_text(f'extends = "{(ROOT / "configs" / "quickstart.toml").as_posix()}"\n' + body, encoding="utf-8")
    return path


def invoke(args: Sequence[str], folder: Path, seconds: float = LIMIT_S, env: dict[str, str] | None = None) -> Result:
    """Run ``aerokit ARGS`` in ``folder``; raise :class:`Hang` after ``seconds``."""
    from aerokit.cli import cli

    def _alarm(signum, frame):
        raise Hang(f"aerokit {' '.join(args)} took more than {seconds:g} s")

    old = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    cwd = os.getcwd()
    try:
        os.chdir(folder)
        return CliRunner().invoke(cli, [str(a) for a in args], catch_exceptions=True, env=env)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
        os.chdir(cwd)


def run_case(case: Case, folder: Path) -> Result:
    """Run ``case`` in ``folder`` and assert its exit code, message and time limit."""
    args = case.make(folder)
    res = invoke(args, folder, case.seconds, case.env)
    out = res.output
    if isinstance(res.exception, Hang):
        raise AssertionError(str(res.exception))
    assert "Traceback" not in out and "internal error" not in out, out
    assert res.exit_code == case.code, (res.exit_code, out, res.exception)
    for frag in case.expect:
        assert frag in out, (frag, out)
    for frag in case.refuse:
        assert frag not in out, (frag, out)
    if case.after:
        case.after(folder, res)
    return res


def message(res: Result, folder: Path) -> str:
    """The output as documented: one line, the case's folder removed."""
    text = res.output.replace(str(folder.resolve()) + os.sep, "").replace(str(folder) + os.sep, "")
    return re.sub(r"\s+", " ", text).strip()
