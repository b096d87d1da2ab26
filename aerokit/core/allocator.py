"""How the C allocator hands memory to IPOPT's linear solver (``[solver] allocator``).

MUMPS allocates its factor workspace (tens of MB) afresh at every factorisation. glibc serves
blocks that large with ``mmap`` and unmaps them on ``free``, so every IPOPT iteration faults the
same pages back in from the kernel: on C1 Catalunya that was 4.3 s of system time in a 50 s run
(BENCHMARKS.md, "allocator"). With "retain", freed memory stays in the process heap and is
reused: no more page faults, and the peak memory is unchanged (the workspace is the same size at
every factorisation).

This is a setting of the whole process (``mallopt``), applied once when a solver is built; it
only ever raises glibc's thresholds, and it does nothing where the C library is not glibc.
"""

from __future__ import annotations

import ctypes
import ctypes.util

#: glibc's mallopt parameters (malloc.h)
_M_TRIM_THRESHOLD = -1
_M_MMAP_THRESHOLD = -3
#: the largest value mallopt takes (an int)
_LARGEST = 2 ** 31 - 1


def _glibc():
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        return libc if hasattr(libc, "mallopt") and hasattr(libc, "gnu_get_libc_version") else None
    except OSError:
        return None


def retain_freed_memory() -> bool:
    """Keep freed blocks in the heap for reuse instead of returning them to the kernel.

    Returns True if the C library took the setting (glibc), False where it does not apply.
    """
    libc = _glibc()
    if libc is None:
        return False
    return bool(libc.mallopt(_M_MMAP_THRESHOLD, _LARGEST)) and bool(libc.mallopt(_M_TRIM_THRESHOLD, _LARGEST))


def apply(mode: str) -> bool:
    """Apply the ``[solver] allocator`` mode: "retain" (see the module) or "system" (leave it)."""
    return retain_freed_memory() if mode == "retain" else False
