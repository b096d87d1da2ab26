"""Write one named section of BENCHMARKS.md, leaving the sections other scripts wrote alone."""

from __future__ import annotations

import os
import platform
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BENCHMARKS = ROOT / "BENCHMARKS.md"
HEADER = ("# Benchmarks\n\nWritten by the scripts in `benchmarks/` (do not edit by hand); each section names "
          "the script and command that wrote it. The machine is shared and noisy: figures are medians "
          "of several fresh runs, and comparisons are ratios within one section.\n")


def machine() -> dict:
    """The machine and versions a figure was measured with."""
    import casadi
    import numpy

    cpu = "?"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    mem = "?"
    try:
        kb = int(Path("/proc/meminfo").read_text().split()[1])
        mem = f"{kb / 1024 ** 2:.0f} GiB"
    except (OSError, ValueError):
        pass
    from aerokit import __version__

    return {"cpu": cpu, "cores": os.cpu_count(), "memory": mem, "python": platform.python_version(),
            "casadi": casadi.__version__, "numpy": numpy.__version__, "aerokit": __version__,
            "os": platform.platform(), "OMP_NUM_THREADS": os.environ.get("OMP_NUM_THREADS", "unset")}


def machine_lines() -> list[str]:
    return [f"- {k}: {v}" for k, v in machine().items()]


def update_section(name: str, body: str, path: Path = BENCHMARKS) -> None:
    """Replace (or append) the section between the markers of ``name`` with ``body``."""
    begin, end = f"<!-- begin {name} -->", f"<!-- end {name} -->"
    block = f"{begin}\n{body.rstrip()}\n{end}\n"
    text = path.read_text() if path.exists() else HEADER
    pattern = re.compile(re.escape(begin) + r".*?" + re.escape(end) + r"\n?", re.S)
    text = pattern.sub(lambda _: block, text) if pattern.search(text) else text.rstrip() + "\n\n" + block
    tmp = path.with_suffix(".md.tmp")
    tmp.write_text(text)
    tmp.replace(path)


def write_section(name: str, lines: list[str], *, echo: bool = True, path: Path = BENCHMARKS) -> None:
    """Append the machine description to ``lines``, write them as section ``name``, and print them."""
    text = "\n".join([*lines, "", "Machine:", "", *machine_lines()])
    update_section(name, text, path)
    if echo:
        print(text)
