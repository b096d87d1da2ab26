"""IPOPT options that load code or write a file, taken from this machine (its command line and
environment), never from a configuration: the HSL library and IPOPT's own log (docs/security.md).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

import attrs

from ..contract.errors import LocalOptionError
from .threads import threads

HSL_LIBRARY_ENV = "AEROKIT_HSL_LIBRARY"

HSL_SOLVERS = ("ma27", "ma57", "ma86")
HSL_NAMES = ("libhsl.so", "libcoinhsl.so")
_SYSTEM_FOLDERS = ("/usr/local/lib", "/usr/local/lib64", "/usr/lib/x86_64-linux-gnu", "/usr/lib/aarch64-linux-gnu",
                   "/usr/lib64", "/usr/lib", "/lib/x86_64-linux-gnu", "/lib64", "/lib")


def hsl_folders(environ: Mapping[str, str] | None = None) -> list[Path]:
    """Where an HSL library is looked for when none is given: the absolute entries of
    LD_LIBRARY_PATH, then the system's library folders. An empty or relative entry (which the
    dynamic loader reads as the working folder) is never used, so a ``libhsl.so`` planted where
    a run starts is not loaded."""
    env = os.environ if environ is None else environ
    entries = [Path(e) for e in env.get("LD_LIBRARY_PATH", "").split(":") if e and os.path.isabs(e)]
    return [p for p in dict.fromkeys(entries + [Path(f) for f in _SYSTEM_FOLDERS])]


def system_hsl_library(environ: Mapping[str, str] | None = None) -> Path | None:
    """The first HSL library (:data:`HSL_NAMES`) in :func:`hsl_folders`, by absolute path, or None."""
    for folder in hsl_folders(environ):
        for name in HSL_NAMES:
            if (folder / name).is_file():
                return (folder / name).resolve()
    return None


@attrs.frozen(kw_only=True)
class LocalOptions:
    """IPOPT options that load code or write a file: from this machine, never from a configuration.

    ``hsl_library``: the HSL library IPOPT loads for ma27/ma57/ma86 (IPOPT's ``hsllib``; default:
    IPOPT looks for libhsl on the library search path). ``ipopt_log``: IPOPT's own log, every
    stage of the run appended (``output_file``, ``file_print_level`` 5).
    """

    hsl_library: Path | None = None
    ipopt_log: Path | None = None

    @classmethod
    def create(cls, *, hsl_library: str | Path | None = None, ipopt_log: str | Path | None = None,
               environ: Mapping[str, str] | None = None) -> "LocalOptions":
        """Check and resolve the paths; ``hsl_library`` falls back to $AEROKIT_HSL_LIBRARY of ``environ``."""
        where = "--hsl-library"
        if hsl_library is None and environ is not None and environ.get(HSL_LIBRARY_ENV):
            hsl_library, where = environ[HSL_LIBRARY_ENV], HSL_LIBRARY_ENV
        lib = None
        if hsl_library is not None:
            lib = Path(hsl_library).expanduser().resolve()
            if not lib.is_file():
                raise LocalOptionError(f"{where}: {hsl_library}: no such file (the HSL shared library, e.g. "
                                       "libcoinhsl.so)")
        log = None
        if ipopt_log is not None:
            log = Path(ipopt_log).expanduser().resolve()
            if not log.parent.is_dir():
                raise LocalOptionError(f"--ipopt-log: {ipopt_log}: the folder {log.parent} does not exist")
            if log.is_dir():
                raise LocalOptionError(f"--ipopt-log: {ipopt_log} is a folder; give a file name")
        if environ is not None:
            threads(environ)  # AEROKIT_THREADS is read when the checks run: a bad value is said before the solve
        return cls(hsl_library=lib, ipopt_log=log)

    def ipopt(self, linear_solver: str = "mumps") -> dict:
        """The IPOPT options these stand for; an HSL ``linear_solver`` without a library given gets
        one found in absolute system folders only (:func:`system_hsl_library`)."""
        out: dict = {}
        lib = self.hsl_library
        if lib is None and linear_solver in HSL_SOLVERS:
            lib = system_hsl_library()
            if lib is None:
                raise LocalOptionError(
                    f"solver.linear_solver = {linear_solver!r} needs the HSL library, and none of "
                    f"{', '.join(HSL_NAMES)} is in the system's library folders ({', '.join(map(str, hsl_folders()))}); "
                    f"give its path with --hsl-library or {HSL_LIBRARY_ENV} (docs/security.md), or use "
                    'linear_solver = "mumps"')
        if lib is not None:
            out["hsllib"] = str(lib)
        if self.ipopt_log is not None:
            out.update({"output_file": str(self.ipopt_log), "file_print_level": 5, "file_append": "yes"})
        return out

    def start_log(self) -> None:
        """Empty the IPOPT log (each stage of the run is appended to it)."""
        if self.ipopt_log is not None:
            self.ipopt_log.write_text("", encoding="utf-8")
