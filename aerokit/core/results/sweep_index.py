"""The index of a sweep: one CSV row per point (its inputs, status and lap time), rewritten
atomically after every point so that an interrupted sweep resumes where it stopped, and read
back by ``aerokit compare`` and ``aerokit plot``."""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path

from ..contract.errors import ResultFileError
from .atomic import write_text

INDEX_NAME = "index.csv"
FIXED_COLUMNS = ("point", "config", "track")
RESULT_COLUMNS = ("status", "laptime_s", "iterations", "wall_s", "build_s", "warm_started_from", "result", "error")


def read_index(path: str | Path) -> list[dict]:
    """Rows of a sweep index (CSV); numbers parsed. Raises ResultFileError if it is not one."""
    from ..contract.errors import ResultFileError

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


def _parse(v: str):
    if v is None or v == "":
        return v
    try:
        return json.loads(v)
    except (json.JSONDecodeError, ValueError):
        return v


def _cell(v) -> str:
    if isinstance(v, str):
        return v
    if isinstance(v, float) and math.isnan(v):
        return ""
    return json.dumps(v)


def write_index(path: Path, keys: Sequence[str], rows: Sequence[Mapping]) -> None:
    cols = [*FIXED_COLUMNS, *keys, *RESULT_COLUMNS]
    buf = io.StringIO(newline="")
    w = csv.DictWriter(buf, fieldnames=cols, extrasaction="ignore")
    w.writeheader()
    for r in rows:
        w.writerow({c: _cell(r.get(c, "")) for c in cols})
    write_text(path, buf.getvalue(), overwrite=True)
