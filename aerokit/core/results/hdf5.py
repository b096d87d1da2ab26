"""Result files: one HDF5 file per run, layout documented in docs/results-format.md; written by
:mod:`.hdf5_write` (``write_result``, re-exported here), read here.

Files are written through :func:`aerokit.core.results.atomic.atomic_file` (an exclusively created
temporary file beside the target, moved into place), so a crash, Ctrl-C or SIGTERM never leaves
half a file where a result should be; an existing file is never overwritten unless asked. Two
SHA-256 checksums are stored at the root and checked on reading, so truncation, corruption or an
edit is reported as such: ``content-sha256`` over every dataset's bytes (format 1.0) and
``full-sha256`` over every group's and dataset's attributes and data (from format 1.1). Reading
uses h5py only: nothing in a file is ever executed or unpickled. A file is untrusted: before its
checksums, :mod:`.hdf5_guard` walks its links and bounds what it may read; after them,
:mod:`.hdf5_read` checks every value of the layout ("Reading rules" in docs/results-format.md).
"""

from __future__ import annotations

import re
from pathlib import Path

import h5py
import numpy as np

from ..contract.errors import ResultFileError
from .hdf5_guard import Damaged, check_attributes, survey
from .hdf5_read import check_1_0_layout, read_layout, unverified
from .hdf5_write import (DATA_SUM, ENCODING_TYPE, ENCODING_VERSION, FULL_SUM, _checksum,
                         _checksums, _full_checksum, write_result)
from .isolated import in_child
from .record import Result

__all__ = ["DATA_SUM", "ENCODING_TYPE", "ENCODING_VERSION", "FULL_SUM", "read_result", "write_result"]


def read_result(path: str | Path) -> Result:
    """Read a result file; refuse foreign, newer, damaged or hostile files with a clear message
    (``FILE: damaged result file: WHAT``), never another exception (docs/results-format.md,
    "Reading rules"). The file is read in a child process where the system can fork, so that a
    crash of libhdf5 on corrupted metadata is a damaged file too (:mod:`.isolated`)."""
    return in_child(Path(path), _read_here)


def _read_here(path: Path) -> Result:
    if not path.is_file():
        raise ResultFileError(f"{path}: no such result file")
    try:
        f = h5py.File(path, "r")
    except Exception as exc:  # OSError, mostly: not HDF5, truncated, a superblock pointing nowhere
        raise ResultFileError(f"{path}: damaged result file: not a readable HDF5 file (truncated or "
                              f"corrupted?): {exc}") from None
    try:
        with f:
            return _read_checked(f, path)
    except ResultFileError:
        raise
    except Damaged as exc:
        raise ResultFileError(f"{path}: damaged result file: {exc}") from None
    except Exception as exc:  # HDF5 or h5py failing on damaged metadata: a message, never a traceback
        raise ResultFileError(f"{path}: damaged result file: HDF5 cannot read it ({type(exc).__name__}: "
                              f"{exc})") from None


def _read_checked(f: h5py.File, path: Path) -> Result:
    check_attributes(f, "/")  # before the root's attributes are read
    sums = DATA_SUM in f.attrs or FULL_SUM in f.attrs
    kind = f.attrs.get("encoding-type")
    kind = kind.decode("utf-8", "replace") if isinstance(kind, bytes) else kind
    if not (isinstance(kind, str) and kind == ENCODING_TYPE):
        if sums:  # aerokit's checksums, a damaged name
            raise Damaged(f"encoding-type is {str(kind)!r:.40}, not {ENCODING_TYPE!r}")
        raise ResultFileError(f"{path}: not an aerokit result (encoding-type {kind!r:.60})")
    ver = f.attrs.get("encoding-version", "?")
    ver = ver.decode("utf-8", "replace") if isinstance(ver, bytes) else str(ver)
    m = re.fullmatch(r"([0-9]{1,4})\.([0-9]{1,4})", ver)
    if m is None or m[1] == "0":
        raise Damaged(f"encoding-version {ver!r:.40} is not a format version")
    if m[1] != ENCODING_VERSION.split(".")[0]:
        raise ResultFileError(f"{path}: result format version {ver} is not supported by this aerokit "
                              f"(reads {ENCODING_VERSION.split('.')[0]}.x); upgrade aerokit")
    inventory = survey(f, path.stat().st_size)
    stored, full = (f.attrs.get(k) for k in (DATA_SUM, FULL_SUM))
    old = m[2] == "0" and m[1] == "1"  # format 1.0: before full-sha256
    if full is None and not old:  # from 1.1 on every file has both
        raise Damaged(f"checksum {FULL_SUM} missing (every format {ver} file has it): the file is corrupted or "
                      "was modified")
    if old:
        check_1_0_layout(f)
    if not isinstance(stored, str) or (full is not None and not isinstance(full, str)):
        raise Damaged(f"checksum {DATA_SUM} missing or not text")
    data_now, full_now = _checksums(f, inventory)  # the full one also for 1.0: what the attributes read as is counted
    if data_now != stored or (full is not None and full_now != full):
        raise Damaged("checksum mismatch: the file is corrupted or was modified")
    result = read_layout(f)
    return unverified(result, path) if old else result
