"""A result as a table for tools that do not read HDF5: CSV or Parquet, one row per collocation
point, the columns of ``Result.to_pandas()`` (docs/results-format.md, "Tables").

CSV: one row of column names (``s`` first), then the values, so ``pandas.read_csv(path)`` reads
numbers; the units, long names, angle unit, design parameters and headline values go to a JSON
sidecar beside it, ``NAME.units.json`` (:func:`units_path`). The sidecar is put in place first
and the CSV after it, both through :func:`~.atomic.atomic_file`: a CSV is never there without its
sidecar, and neither is ever half written; if the CSV cannot be put in place the new sidecar is
removed.
Parquet: the same columns with ``s`` as the index (pandas' metadata, so ``pandas.read_parquet``
gives it back as the index); each field's metadata holds ``units`` and ``long_name``, and the
file's metadata the frame's attrs where pandas keeps them, so ``pandas.read_parquet`` gives back
``df.attrs``.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import TYPE_CHECKING

from ..contract.errors import OutputError, import_optional
from .atomic import atomic_file, write_bytes

if TYPE_CHECKING:  # the record exports itself (Result.export): annotations only
    from .record import Result

FORMATS = ("csv", "parquet")
SIDECAR_SUFFIX = ".units.json"


def units_path(path: str | Path) -> Path:
    """The sidecar of the CSV ``path``: ``run.csv`` -> ``run.units.json``."""
    path = Path(path)
    return path.with_name((path.stem if path.suffix.lower() == ".csv" else path.name) + SIDECAR_SUFFIX)


def write_table(result: Result, path: str | Path, fmt: str, *, overwrite: bool = False,
                angles: str = "rad") -> Path:
    """Write ``result`` as a ``fmt`` table ("csv" or "parquet") to ``path``, every angle in
    ``angles`` ("rad" or "deg"); a CSV's units go to :func:`units_path`. pandas (and for Parquet
    pyarrow) are the optional part ``aerokit[export]``. Returns ``path``."""
    if fmt not in FORMATS:
        raise ValueError(f"format {fmt!r}: one of {', '.join(FORMATS)}")
    df = result.to_pandas(angles=angles)
    path = Path(path)
    if fmt == "parquet":
        data = _parquet_bytes(df)
        with atomic_file(path, overwrite=overwrite) as fh:
            fh.write(data)
        return path
    data = df.to_csv(lineterminator="\n").encode("utf-8")  # the index s first; shortest exact decimals
    _write_with_sidecar(path, data, units_path(path), _sidecar(df), overwrite)
    return path


def _plain(value):
    """Strict JSON: non-finite numbers as null."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def _sidecar(df) -> bytes:
    attrs = dict(df.attrs)
    doc = {"format": "aerokit-table", "version": "1", "index": "s", "columns": ["s", *map(str, df.columns)],
           "units": attrs.pop("units"), "long_names": attrs.pop("long_names"), **attrs}
    return (json.dumps(_plain(doc), indent=1, default=str) + "\n").encode("utf-8")


def _write_with_sidecar(path: Path, data: bytes, side: Path, side_data: bytes, overwrite: bool) -> None:
    if not overwrite:
        for p in (side, path):  # both refused before either is written
            if os.path.lexists(p):
                raise OutputError(f"{p} already exists; choose another name or pass --overwrite")
    published = None
    try:
        with atomic_file(path, overwrite=overwrite) as fh:
            fh.write(data)
            write_bytes(side, side_data, overwrite=overwrite)
            published = os.lstat(side)
    except BaseException:
        if published is not None:  # the CSV did not follow: take back the sidecar written for it
            try:
                now = os.lstat(side)
                if (now.st_dev, now.st_ino) == (published.st_dev, published.st_ino):
                    os.unlink(side)
            except OSError:
                pass
        raise


def _parquet_bytes(df) -> bytes:
    pa = import_optional("pyarrow", "export", "Parquet export")
    pq = import_optional("pyarrow.parquet", "export", "Parquet export")
    table = pa.Table.from_pandas(df, preserve_index=True)  # pandas' metadata names s the index
    units, names = df.attrs["units"], df.attrs["long_names"]
    fields = [f.with_metadata({"units": units.get(f.name, ""), "long_name": names.get(f.name, "")})
              for f in table.schema]
    meta = dict(table.schema.metadata or {})
    meta[b"PANDAS_ATTRS"] = json.dumps(df.attrs, default=str).encode()  # where pandas keeps attrs
    table = table.cast(pa.schema(fields, metadata=meta))
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink)
    return sink.getvalue().to_pybytes()
