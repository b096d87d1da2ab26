"""How many threads the re-integration of every interval (core/ocp/checks.py) uses: a CasADi map
of the IDAS integrator over independent intervals, run by CasADi's thread map. The intervals are
independent, so the results are the same for any count. (The initial guess's tables, batch.py,
are not faster in threads: their points are cheap.)

By default: the cores this process may run on, at most ``MAX_THREADS``. ``AEROKIT_THREADS`` sets
the count (1: one thread, e.g. for many runs side by side, one per core); a setting of this
machine, checked with the other local options before a run starts (local_options.py).
"""

from __future__ import annotations

import os

from ..contract.errors import LocalOptionError

THREADS_ENV = "AEROKIT_THREADS"
#: the most threads used by default
MAX_THREADS = 8
#: the most a user may ask for
MAX_ASKED = 256


def threads(environ=os.environ) -> int:
    """The thread count: ``AEROKIT_THREADS`` if set, else the usable cores (at most MAX_THREADS)."""
    asked = environ.get(THREADS_ENV, "").strip()
    if asked:
        if not asked.isdigit() or not 1 <= int(asked) <= MAX_ASKED:
            raise LocalOptionError(f"{THREADS_ENV}={asked!r}: expected a whole number of threads from 1 to "
                                   f"{MAX_ASKED} (or leave it unset: the cores this process may use, at most "
                                   f"{MAX_THREADS})")
        return int(asked)
    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # not on Linux
        cores = os.cpu_count() or 1
    return max(1, min(cores, MAX_THREADS))

