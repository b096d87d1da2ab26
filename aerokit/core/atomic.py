"""Atomic file writing: the one way aerokit puts a file in place (results, reports, figures)."""

from __future__ import annotations

import os
from contextlib import contextmanager
from pathlib import Path

from .errors import ResultFileError


@contextmanager
def atomic_path(path: str | Path, *, overwrite: bool = False):
    """Yield a temporary path beside ``path`` to write to; on success it is renamed to ``path``
    (``os.replace``), on failure removed, so no half-written file ever has the final name.
    Refuses an existing ``path`` (ResultFileError) unless ``overwrite``."""
    path = Path(path)
    if path.exists() and not overwrite:
        raise ResultFileError(f"{path} already exists; choose another name or pass --overwrite")
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
