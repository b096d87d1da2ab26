"""Progress of solves as plain lines, for output that is not a terminal (a pipe, a CI log, a
notebook): a line at each stage of a solve and one every few IPOPT iterations.

The lines are records of the ``aerokit.progress`` logger at INFO, so whoever configures logging
decides where they go: the command line shows them on stderr unless ``-q`` (``-v`` adds the
DEBUG messages of aerokit and the native solvers); a script sees them after
``logging.basicConfig(level=logging.INFO)``, or on stderr with ``aerokit.solve(..., progress=True)``.
On a terminal the command line draws a live display instead.
"""

from __future__ import annotations

import logging
import sys
import time
from collections.abc import Callable

LOGGER = logging.getLogger("aerokit.progress")

#: an iteration line every this many IPOPT iterations (and at the first of each stage)
EVERY = 10


class PlainProgress:
    """The ``on_stage`` and ``progress`` callbacks of a solve, as plain lines (see the module).

    ``emit``: where a line goes (default: the ``aerokit.progress`` logger at INFO);
    ``iterations``: False for stages only (e.g. when IPOPT prints its own iterations)."""

    def __init__(self, emit: Callable[[str], None] | None = None, every: int = EVERY, iterations: bool = True):
        self.emit = emit or LOGGER.info
        self.every = max(int(every), 1)
        self.iterations = iterations
        self.t0 = time.perf_counter()

    def line(self, text: str) -> None:
        """``text`` after the time since this object was made: ``[  12.3 s] text``."""
        self.emit(f"[{time.perf_counter() - self.t0:7.1f} s] {text}")

    def stage(self, name: str) -> None:
        self.line(name)

    def update(self, p) -> None:
        """One IPOPT iteration (:class:`aerokit.core.solve.ipopt.Progress`): a line every ``every``."""
        if self.iterations and p.iteration % self.every == 0:
            self.line(f"  {p.stage}: iteration {p.iteration}, objective {p.objective:.6g}, "
                      f"infeasibility {p.infeasibility:.2e}")


def to_stderr() -> Callable[[str], None]:
    """A function printing a line on the stderr of now (progress=True of :func:`aerokit.solve`):
    bound before the solve, which collects what the native solvers write to ``sys.stderr``."""
    stream = sys.stderr

    def emit(line: str) -> None:
        print(line, file=stream, flush=True)
    return emit
