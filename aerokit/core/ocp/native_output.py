"""Messages the native solvers print, sent to Python logging instead of the terminal.

CasADi writes its own warnings and those of SUNDIALS (IDAS: "Newton/Linesearch algorithm
failed to converge", "At t = ..., mxstep steps taken") through Python's ``sys.stderr``. Around
the calls that produce them, :func:`to_log` collects that text and logs each line at DEBUG on
the given logger (``aerokit.checks``, ``aerokit.solve``), so a failing re-integration is a
count in the checks, not a screen of warnings; ``aerokit run -v`` shows the lines. The
``aerokit`` logger has a NullHandler: a library never prints unless the application asks.
"""

from __future__ import annotations

import contextlib
import io
import logging

logging.getLogger("aerokit").addHandler(logging.NullHandler())


@contextlib.contextmanager
def to_log(logger: logging.Logger):
    """Collect what is written to ``sys.stderr`` inside the block and log it line by line at DEBUG."""
    buf = io.StringIO()
    try:
        with contextlib.redirect_stderr(buf):
            yield
    finally:
        log_lines(logger, buf.getvalue())


def log_lines(logger: logging.Logger, text: str) -> None:
    """Each non-blank line of ``text`` at DEBUG on ``logger``."""
    for line in text.splitlines():
        if line.strip():
            logger.debug("%s", line.rstrip())
