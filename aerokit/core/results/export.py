"""A result as a table for tools that do not read HDF5: CSV or Parquet, one row per collocation
point (docs/results-format.md, "Tables").

CSV: a row of column names, a row of their units, then the values; ``s`` (m) first.
Parquet: the same columns; each field's metadata holds ``units`` and ``long_name``, and the
file's metadata the frame's attrs where pandas keeps them, so ``pandas.read_parquet`` gives
back ``df.attrs``.
Both are written through :func:`~.atomic.atomic_file`.
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

from ..contract.errors import import_optional
from .atomic import atomic_file
from .record import Result

FORMATS = ("csv", "parquet")


def write_table(result: Result, path: str | Path, fmt: str, *, overwrite: bool = False) -> Path:
    """Write ``result`` as a ``fmt`` table ("csv" or "parquet") to ``path``; pandas (and for
    Parquet pyarrow) are the optional part ``aerokit[export]``."""
    if fmt not in FORMATS:
        raise ValueError(f"format {fmt!r}: one of {', '.join(FORMATS)}")
    df = result.to_pandas().reset_index()
    if fmt == "csv":
        buf = io.StringIO()
        units = [df.attrs["units"].get(c, "") for c in df.columns]
        # the two header rows are CSV rows too: a name or unit holding a comma or quote is quoted
        csv.writer(buf, lineterminator="\n").writerows([list(map(str, df.columns)), units])
        df.to_csv(buf, index=False, header=False, lineterminator="\n")  # shortest exact decimals
        data = buf.getvalue().encode("utf-8")
    else:
        data = _parquet_bytes(df)
    with atomic_file(path, overwrite=overwrite) as fh:
        fh.write(data)
    return Path(path)


def _parquet_bytes(df) -> bytes:
    pa = import_optional("pyarrow", "export", "Parquet export")
    pq = import_optional("pyarrow.parquet", "export", "Parquet export")
    table = pa.Table.from_pandas(df, preserve_index=False)
    units, names = df.attrs["units"], df.attrs["long_names"]
    fields = [f.with_metadata({"units": units.get(f.name, ""), "long_name": names.get(f.name, "")})
              for f in table.schema]
    meta = dict(table.schema.metadata or {})
    meta[b"PANDAS_ATTRS"] = json.dumps(df.attrs, default=str).encode()  # where pandas keeps attrs
    table = table.cast(pa.schema(fields, metadata=meta))
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink)
    return sink.getvalue().to_pybytes()
