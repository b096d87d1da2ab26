"""Threads of the BLAS under MUMPS: `[solver] blas_threads`.

    python benchmarks/blas_threads.py [--runs 3] [--cases quickstart,c1]

- `default` (1): aerokit sets CasADi's OpenBLAS to one thread when it builds a solver.
- `library` (0): OpenBLAS's own choice, one thread per core (2 here).

The solves run with OMP_NUM_THREADS and OPENBLAS_NUM_THREADS unset, as a user's shell has them,
so the library's own choice is what a user would get without the setting. Compare the CPU
columns with the wall time: CPU above wall is a second core kept busy. Writes the section
"blas_threads" of BENCHMARKS.md.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _variants  # noqa: E402

VARIANTS = {"default": ("solver", ""), "library": ("solver", "blas_threads = 0")}

if __name__ == "__main__":
    _variants.main(__doc__, "blas_threads", "BLAS threads under MUMPS", "blas_threads.py", VARIANTS,
                   cases=("quickstart", "c1"), unset_env=("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS"))
