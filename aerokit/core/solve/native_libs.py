"""Process-wide settings of the C libraries IPOPT runs on: how the C allocator hands memory to
the linear solver (``[solver] allocator``) and how many threads its BLAS uses
(``[solver] blas_threads``). Both are applied when a solver is built. Also the version of the
IPOPT library CasADi loads (``aerokit --version``).

Allocator
---------

MUMPS allocates its factor workspace (tens of MB) afresh at every factorisation. glibc serves
blocks that large with ``mmap`` and unmaps them on ``free``, so every IPOPT iteration faults the
same pages back in from the kernel, which costs system CPU and wall time (BENCHMARKS.md,
"allocator", has the figures). With "retain", freed memory stays in the process heap and is
reused: no more page faults, and the peak memory is unchanged (the workspace is the same size at
every factorisation).

This is a setting of the whole process (``mallopt``); it only ever raises glibc's thresholds, and
it does nothing where the C library is not glibc. "system" leaves the settings as they are, so in a
process where "retain" was applied before, it stays.

BLAS threads
------------
CasADi's MUMPS calls its own OpenBLAS, which starts one thread per core unless OMP_NUM_THREADS
or OPENBLAS_NUM_THREADS says otherwise. On this problem's small dense fronts the extra threads
only spin: no faster, and nearly twice the CPU (BENCHMARKS.md, "blas_threads"), which halves
the throughput of two runs side by side.

The libraries are looked up once per process (every solver of a sweep applies the settings).
"""

from __future__ import annotations

import ctypes
import ctypes.util
import functools
from pathlib import Path

#: glibc's mallopt parameters (malloc.h)
_M_TRIM_THRESHOLD = -1
_M_MMAP_THRESHOLD = -3
#: the largest value mallopt takes (an int)
_LARGEST = 2 ** 31 - 1


@functools.cache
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


def apply_allocator(mode: str) -> bool:
    """Apply the ``[solver] allocator`` mode: "retain" (see the module) or "system" (leave it)."""
    return retain_freed_memory() if mode == "retain" else False


@functools.cache
def _casadi_openblas():
    import casadi

    here = Path(casadi.__file__).parent
    # the file named as MUMPS's dependency (its soname) first: the wheel ships copies, not links,
    # and only that one is the instance MUMPS calls
    soname = here / "libcasadi-tp-openblas.so.0"
    for path in [soname] + sorted(p for p in here.glob("libcasadi-tp-openblas.so*") if p != soname):
        try:
            lib = ctypes.CDLL(str(path))  # the copy MUMPS already uses, if loaded
        except OSError:
            continue
        if hasattr(lib, "openblas_set_num_threads"):
            return lib
    return None


def set_blas_threads(threads: int) -> int | None:
    """Make the BLAS under CasADi's MUMPS use ``threads`` threads (0: leave its own choice).

    Returns the number it now uses, or None where CasADi ships no OpenBLAS of its own.
    """
    lib = _casadi_openblas()
    if lib is None:
        return None
    if threads > 0:
        lib.openblas_set_num_threads(ctypes.c_int(threads))
    return int(lib.openblas_get_num_threads())


@functools.cache
def ipopt_version() -> str | None:
    """The version of the IPOPT library that CasADi ships and loads ("3.14.19"), asked from the
    library itself (its ``GetIpoptVersion``); None where it cannot be found."""
    import casadi

    here = Path(casadi.__file__).parent
    for path in sorted(here.glob("libipopt.so*")) + sorted(here.glob("libipopt*.dylib")):
        try:
            get = ctypes.CDLL(str(path)).GetIpoptVersion
        except (OSError, AttributeError):
            continue
        parts = [ctypes.c_int(), ctypes.c_int(), ctypes.c_int()]
        get(*[ctypes.byref(p) for p in parts])
        return ".".join(str(p.value) for p in parts)
    return None
