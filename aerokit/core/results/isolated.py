"""Reading an untrusted file in a child process, so that a crash of a C library on crafted or
corrupted metadata (libhdf5 follows a flipped heap address into unmapped memory) is a message
naming the file, not the end of the program.

Where the system can fork (Linux, macOS) :func:`in_child` forks, calls the reader in the child
and sends back its result, or the :class:`~aerokit.core.contract.errors.ResultFileError` it
raised, through a pipe (pickled: both come from this process's own code). A child killed by a
signal is a damaged file. Elsewhere, or with ``AEROKIT_READ_IN_PROCESS=1``, the reader runs here.
"""

from __future__ import annotations

import faulthandler
import os
import pickle
import signal
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

from ..contract.errors import ResultFileError

T = TypeVar("T")


def in_child(path: Path, reader: Callable[[Path], T]) -> T:
    """``reader(path)``, run in a forked child where the system has fork."""
    if not hasattr(os, "fork") or os.environ.get("AEROKIT_READ_IN_PROCESS") == "1":
        return reader(path)
    rfd, wfd = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: read, send, and leave without running the parent's exit handlers
        code = 0
        try:
            faulthandler.disable()  # a crash here is reported by the parent, not dumped as a traceback
            os.close(rfd)
            try:
                payload = pickle.dumps(("ok", reader(path)), protocol=pickle.HIGHEST_PROTOCOL)
            except ResultFileError as exc:
                payload = pickle.dumps(("refused", str(exc)))
            with os.fdopen(wfd, "wb") as out:
                out.write(payload)
        except BaseException:  # noqa: BLE001 - anything else: the parent reports the exit code
            code = 70
        finally:
            os._exit(code)
    os.close(wfd)
    with os.fdopen(rfd, "rb") as inp:
        data = inp.read()
    _, status = os.waitpid(pid, 0)
    if os.WIFSIGNALED(status):
        sig = os.WTERMSIG(status)
        if sig in (signal.SIGINT, signal.SIGTERM):
            raise KeyboardInterrupt
        name = signal.Signals(sig).name if sig in signal.Signals._value2member_map_ else str(sig)
        raise ResultFileError(f"{path}: damaged result file: the HDF5 library crashed reading it ({name}); "
                              "the file is corrupted or crafted")
    if not data or os.WEXITSTATUS(status) != 0:
        raise ResultFileError(f"{path}: damaged result file: it could not be read (the reader stopped with "
                              f"exit code {os.WEXITSTATUS(status)})")
    kind, value = pickle.loads(data)  # noqa: S301 - our own child's output, not the file's
    if kind == "refused":
        raise ResultFileError(value)
    return value
