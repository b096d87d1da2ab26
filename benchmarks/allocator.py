"""How freed memory is handled during a solve: `[solver] allocator`.

    python benchmarks/allocator.py [--runs 3] [--cases quickstart,c1,c4]

- `default` ("retain"): glibc keeps freed blocks in the heap (mallopt: mmap and trim
  thresholds raised), so MUMPS's factor workspace, allocated afresh at every factorisation, is
  reused instead of being unmapped and faulted in again from the kernel.
- `system`: the C library's own behaviour (blocks over its mmap threshold are unmapped on free).

The system CPU column is the solve process's kernel time (page faults). Writes the section
"allocator" of BENCHMARKS.md.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _variants  # noqa: E402

VARIANTS = {"default": ("solver", ""), "system": ("solver", 'allocator = "system"')}

if __name__ == "__main__":
    _variants.main(__doc__, "allocator", "Allocator: freed memory kept in the heap or returned", "allocator.py",
                   VARIANTS)
