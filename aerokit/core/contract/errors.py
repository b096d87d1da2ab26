"""Exceptions that reach the user as a clean message (the CLI turns them into exit codes)."""

from __future__ import annotations

import importlib
import signal
from types import ModuleType


class AerokitError(Exception):
    """Base class: a problem the user can act on. ``exit_code`` is what the CLI exits with."""

    exit_code = 1


class ConfigError(AerokitError):
    """A configuration file is invalid. Holds every problem found, each naming file and key path."""

    exit_code = 2

    def __init__(self, problems: list[str] | str, source: str | None = None):
        self.problems = [problems] if isinstance(problems, str) else list(problems)
        self.source = source
        head = f"invalid configuration {source}" if source else "invalid configuration"
        lines = "\n".join(f"  - {p}" for p in self.problems)
        super().__init__(f"{head} ({len(self.problems)} problem{'s' if len(self.problems) != 1 else ''}):\n{lines}")


class PluginError(AerokitError):
    """A plugin is unknown, failed to load, or broke the plugin contract."""

    exit_code = 2


class TrackError(AerokitError):
    """A track could not be found or read."""

    exit_code = 2


class ResultFileError(AerokitError):
    """A result file is missing, foreign, of an unsupported version, or corrupted."""

    exit_code = 2


class LocalOptionError(AerokitError):
    """A solver option given on this machine's command line or environment is unusable."""

    exit_code = 2


class SolverStartFailed(AerokitError):
    """IPOPT stopped before its first iteration (its options or a library it loads). Nothing is written."""

    exit_code = 2


class OutputError(ResultFileError):
    """An output file or folder cannot be written: not creatable, not writable, already there
    (without --overwrite), or being written by another aerokit process."""


class CacheError(AerokitError):
    """The compiled-function cache folder is not safe to load code from (docs/security.md)."""

    exit_code = 2


class MissingPart(AerokitError):
    """An optional part of aerokit is not installed; the message names the pip extra that adds it."""

    exit_code = 2


def import_optional(module: str, extra: str, purpose: str, alternative: str = "") -> ModuleType:
    """Import ``module`` of the optional part ``extra`` (``pip install 'aerokit[extra]'``), or raise
    :class:`MissingPart` saying what needs it, how to install it and ``alternative``, if any."""
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise MissingPart(f"{purpose} needs {module.split('.')[0]}, an optional part of aerokit ({exc}): "
                          f"pip install 'aerokit[{extra}]'" + (f"; {alternative}" if alternative else "")) from None


class SolveFailed(AerokitError):
    """IPOPT did not converge, or the solution is not physically valid. The result may still have been written."""

    exit_code = 3

    def __init__(self, message: str, result=None):
        super().__init__(message)
        self.result = result


class InfeasibleProblem(SolveFailed):
    """No lap can satisfy the problem's bounds (e.g. an energy budget below what any lap uses),
    found before the solve: nothing is solved and nothing is written. Exit code 2, as any bad input
    found before the solve (3 is for a solve that failed and wrote its result)."""

    exit_code = 2


class Interrupted(BaseException):
    """A signal stopped the work: Ctrl-C (SIGINT) or SIGTERM, in ``signum``. Like KeyboardInterrupt
    not an Exception, so code that records an Exception and carries on (a sweep point, a study
    entry) lets it through; the CLI exits with 130 (SIGINT) or 143 (SIGTERM)."""

    def __init__(self, message: str = "interrupted", signum: int = signal.SIGINT):
        super().__init__(message)
        self.signum = signum

    def __reduce__(self):
        return type(self), (str(self), self.signum)
