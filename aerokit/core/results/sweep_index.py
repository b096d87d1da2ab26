"""The index of a sweep: one CSV row per point (its inputs, status and lap time), rewritten
atomically after every point so that an interrupted sweep resumes where it stopped, and read
back by ``aerokit compare`` and ``aerokit plot``.

Ownership: every row names the sweep file that wrote it (the ``sweep`` column), and a sweep
replaces only an index of its own (:func:`claim_index`). A row's ``result`` is the point's file
relative to the index's folder (``points/<id>.h5``): a sweep never opens the path an index names,
only the point's own file. A reader resolves a relative ``result`` against the index's folder
(:func:`result_path`, :func:`index_results`), so a results folder can be moved or copied whole;
an index written before these were relative names an absolute path, which is read as it is. Text cells are written on one line, control characters escaped
(:func:`one_line`), so a message cannot spill into other rows or lines.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import stat
from collections.abc import Collection, Mapping, Sequence
from pathlib import Path

from ..contract.errors import OutputError, ResultFileError
from .atomic import write_text

INDEX_NAME = "index.csv"
FIXED_COLUMNS = ("point", "config", "track")
RESULT_COLUMNS = ("status", "laptime_s", "iterations", "wall_s", "build_s", "warm_started_from", "result", "error",
                  "sweep")
_ESCAPES = {"\\": "\\\\", "\n": "\\n", "\r": "\\r", "\t": "\\t"}


def read_index(path: str | Path) -> list[dict]:
    """Rows of a sweep index (CSV); numbers parsed. Raises ResultFileError if it is not one."""
    path = Path(path)
    if path.is_dir():
        path = path / INDEX_NAME
    try:
        with path.open(newline="", encoding="utf-8") as fh:
            rows = list(csv.DictReader(fh))
    except FileNotFoundError:
        raise ResultFileError(f"{path}: no sweep index here") from None
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise ResultFileError(f"{path}: cannot read the sweep index: {exc}") from None
    if rows and not {"point", "status", "laptime_s"} <= set(rows[0]):
        raise ResultFileError(f"{path}: not an aerokit sweep index (needs the columns point, status, laptime_s)")
    return [{k: _parse(v) for k, v in r.items()} for r in rows]


def index_keys(rows: Sequence[Mapping]) -> list[str]:
    """The swept key paths of an index (its columns between the fixed ones and the results)."""
    if not rows:
        return []
    return [k for k in rows[0] if k not in FIXED_COLUMNS and k not in RESULT_COLUMNS]


def one_line(text: str) -> str:
    """``text`` on one line: backslash, newline, carriage return and tab as ``\\\\ \\n \\r \\t``, any
    other control character as ``\\xNN`` / ``\\uNNNN`` (read back by :func:`read_index`)."""
    out = []
    for ch in text:
        if ch in _ESCAPES:
            out.append(_ESCAPES[ch])
        elif ord(ch) < 0x20 or 0x7F <= ord(ch) < 0xA0 or ch in "\u2028\u2029":
            out.append(f"\\x{ord(ch):02x}" if ord(ch) < 0x100 else f"\\u{ord(ch):04x}")
        else:
            out.append(ch)
    return "".join(out)


def _unescape(text: str) -> str:
    if "\\" not in text:
        return text
    out, i = [], 0
    simple = {v[1]: k for k, v in _ESCAPES.items()}
    while i < len(text):
        ch = text[i]
        nxt = text[i + 1] if i + 1 < len(text) else ""
        if ch == "\\" and nxt in simple:
            out.append(simple[nxt])
            i += 2
        elif ch == "\\" and nxt in "xu":
            n = 2 if nxt == "x" else 4
            code = text[i + 2:i + 2 + n]
            try:
                out.append(chr(int(code, 16)) if len(code) == n else ch)
                i += 2 + n if len(code) == n else 1
            except ValueError:
                out.append(ch)
                i += 1
        else:
            out.append(ch)
            i += 1
    return "".join(out)


def _parse(v: str):
    if v is None or v == "":
        return v
    try:
        return json.loads(v)
    except (json.JSONDecodeError, ValueError):
        return _unescape(v)


def _cell(v) -> str:
    if isinstance(v, str):
        return one_line(v)
    if isinstance(v, float) and math.isnan(v):
        return ""
    return json.dumps(v)


def write_index(path: Path, keys: Sequence[str], rows: Sequence[Mapping], *, sweep: str | Path = "") -> None:
    """Write the index; every row names ``sweep`` (the sweep file, resolved) as its writer."""
    cols = [*FIXED_COLUMNS, *keys, *RESULT_COLUMNS]
    buf = io.StringIO(newline="")
    w = csv.DictWriter(buf, fieldnames=cols, extrasaction="ignore")
    w.writeheader()
    for r in rows:
        w.writerow({c: _cell(str(sweep) if c == "sweep" else r.get(c, "")) for c in cols})
    write_text(path, buf.getvalue(), overwrite=True)


def claim_index(path: Path, sweep: Path, points: Collection[str]) -> list[dict]:
    """The rows of the index at ``path`` if the sweep file ``sweep`` may replace it, else OutputError.

    No index: nothing to keep. An index is this sweep's when it is a regular file (not a
    symbolic link), an aerokit sweep index, and every row's ``sweep`` is ``sweep``. An index of
    an aerokit from before the ``sweep`` column is adopted when each of its points is one of
    ``points`` (the ids hash the base configuration's path, the track and the values)."""
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return []
    except OSError as exc:
        raise OutputError(f"cannot read {path}: {exc.strerror}") from None
    fix = ("a sweep replaces only its own index: give this sweep another output folder (-o DIR, or `output` in "
           f"{sweep.name}), or move that file away")
    if stat.S_ISLNK(st.st_mode) or not stat.S_ISREG(st.st_mode):
        raise OutputError(f"{path} is {'a symbolic link' if stat.S_ISLNK(st.st_mode) else 'not a regular file'}, "
                          f"not an index the sweep {sweep} wrote; {fix}")
    try:
        rows = read_index(path)
    except ResultFileError:
        raise OutputError(f"{path} is not an aerokit sweep index, so not this sweep's ({sweep}); {fix}") from None
    owners = {str(r.get("sweep", "")) for r in rows}
    if rows and "sweep" not in rows[0]:
        if all(r.get("point") in points for r in rows):
            return rows
        raise OutputError(f"{path} is the index of another sweep (points this sweep does not have); {fix}")
    if not rows or owners != {str(sweep)}:
        other = ", ".join(sorted(o for o in owners if o)) or "no sweep file"
        raise OutputError(f"{path} is the index of another sweep ({other}), not of {sweep}; {fix}")
    return rows


def result_cell(folder: Path, result: Path) -> str:
    """How the index names ``result``: relative to the index's ``folder`` (``points/<id>.h5``)."""
    return Path(os.path.relpath(result, folder)).as_posix()



def _index_file(path: str | Path) -> Path:
    path = Path(path)
    return path / INDEX_NAME if path.is_dir() else path


def result_path(index: str | Path, cell) -> Path | None:
    """The result file a row's ``result`` cell names: relative to the folder of the ``index`` file
    (or folder), an absolute path (older indexes) as it is; None for an empty cell."""
    if cell is None or cell == "":
        return None
    p = Path(str(cell))
    return p if p.is_absolute() else _index_file(index).parent / p


def index_results(index: str | Path, statuses: Collection[str] = ("ok",)) -> list[tuple[str, Path]]:
    """(point id, result file) of each row of the sweep index whose status is one of ``statuses``
    and that names a result, in the index's order (:func:`result_path`)."""
    out = []
    for row in read_index(index):
        p = result_path(index, row.get("result"))
        if p is not None and str(row.get("status")) in statuses:
            out.append((str(row.get("point")), p))
    return out
