"""Results from Python, side by side: :func:`report` writes the HTML report of ``aerokit report``
and :func:`compare` gives the study's Tables 6 and 7 as pandas frames (docs/python-api.md).

Both take results as ``Result`` objects, result files, ``(name, result)`` pairs or sweep indexes
(``index.csv`` or its folder: the points that solved, their files found relative to the index).
Nothing here is imported by ``import aerokit``; Bokeh only by :func:`report`, when it runs.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import NamedTuple

from aerokit.core.contract.errors import OutputError, import_optional
from aerokit.core.results.record import Result

class Comparison(NamedTuple):
    """The comparison of :func:`compare`, one row per run (index ``configuration``), the baseline
    first. Each frame's ``attrs``: ``baseline`` (its name) and ``units`` (per column)."""

    #: Table 6: ``laptime_s``, ``delta_s`` and ``delta_percent`` (run minus baseline: negative is
    #: faster), ``sector_1_s``..., ``success``, ``iterations``, ``wall_time_s``, ``status``
    laps: object
    #: Table 7 and every other design parameter: a column per parameter (its value at the optimum;
    #: NaN where a run has none), units in ``attrs["units"]``
    setup: object
    #: how each device was set: a column per device, its static angles or ``active (...)``
    devices: object


def _name(result: Result) -> str:
    return Path(result.config_source).stem if result.config_source else result.track.name


def _is_path(item) -> bool:
    return isinstance(item, (str, os.PathLike))


def _is_pair(item) -> bool:
    """A (name, result) pair: a tuple of a name and a Result or a result file's path."""
    return (isinstance(item, tuple) and len(item) == 2 and isinstance(item[0], str)
            and (isinstance(item[1], Result) or _is_path(item[1])))


def _expand(item) -> list[tuple[str, Result]]:
    """(name, Result) of one item; a sweep index gives each of its solved points."""
    from aerokit.core.results.hdf5 import read_result

    if isinstance(item, Result):
        return [(_name(item), item)]
    if _is_pair(item):
        name, what = item
        return [(name, what if isinstance(what, Result) else read_result(what))]
    if _is_path(item):
        path = Path(item)
        if path.suffix.lower() == ".csv" or path.is_dir():
            from aerokit.core.results.sweep_index import index_results

            return [(point, read_result(p)) for point, p in index_results(path)]
        return [(path.stem, read_result(path))]
    raise TypeError(f"a result is a Result, a result file's path or a (name, result) pair, not {type(item).__name__}")


def runs(items: Iterable) -> list[tuple[str, Result]]:
    """(name, Result) of each item, in order; names made unique (``quickstart``, ``quickstart-2``)."""
    if isinstance(items, Result) or _is_path(items) or _is_pair(items):
        items = [items]
    out, seen = [], set()
    for item in items:
        for name, r in _expand(item):
            unique, k = name, 1
            while unique in seen:
                k += 1
                unique = f"{name}-{k}"
            seen.add(unique)
            out.append((unique, r))
    return out


def _with_baseline(results, baseline) -> tuple[list[tuple[str, Result]], tuple[str, Result] | None]:
    items = runs(results)
    if baseline is None:
        return items, None
    base = runs([baseline])
    if len(base) != 1:
        raise ValueError(f"baseline: one result (got {len(base)})")
    for name, r in items:  # the baseline given again as one of the results: itself, not a copy
        if r is base[0][1]:
            return [x for x in items if x[1] is not r], (name, r)
    return items, base[0]


def report(results, baseline=None, *, path, title: str | None = None, overwrite: bool = False) -> Path:
    """Write the self-contained HTML report of ``aerokit report`` for ``results`` (one or a list)
    to ``path``; differences are run minus ``baseline`` (default: the first result). Refuses an
    existing ``path`` unless ``overwrite`` (OutputError). Returns the path. Needs Bokeh:
    ``pip install 'aerokit[report]'``."""
    from aerokit.presentation.html_report import build_report, write_report

    path = Path(path)
    if not overwrite and os.path.lexists(path):  # before the work, as the command does
        raise OutputError(f"{path} already exists; choose another name or pass overwrite=True")
    items, base = _with_baseline(results, baseline)
    if not items:
        raise ValueError("report: no results")
    html = build_report(items, base, title=title)
    write_report(html, path, overwrite=overwrite)
    return path


def _frame(pd, rows: Sequence[dict], base_name: str, units: dict):
    df = pd.DataFrame(rows).set_index("configuration")
    df.attrs = {"baseline": base_name, "units": {c: units.get(c, "") for c in df.columns}}
    return df


def compare(*results, baseline=None) -> Comparison:
    """Lap and sector times, setup and device settings of ``results`` (Results, files, pairs, or
    one list of them) as pandas frames: a :class:`Comparison` (``laps``, ``setup``, ``devices``).
    The baseline (default: the first) is the first row; every delta is run minus baseline.
    Needs pandas: ``pip install 'aerokit[export]'``."""
    from aerokit.core.results.compare import SETUP_PARAMETERS, comparison

    pd = import_optional("pandas", "export", "aerokit.compare()")
    if len(results) == 1 and isinstance(results[0], (list, tuple)) and not _is_pair(results[0]):
        results = tuple(results[0])  # one list of results
    items, base = _with_baseline(results, baseline)
    items = ([base] if base is not None else []) + items
    if not items:
        raise ValueError("compare: no results")
    data = comparison(items)
    laps, units = [], {"laptime_s": "s", "delta_s": "s", "delta_percent": "%", "wall_time_s": "s"}
    for row in data["table6"]:
        sectors = {f"sector_{i}_s": t for i, t in enumerate(row["sector_times_s"], 1)}
        units.update({k: "s" for k in sectors})
        laps.append({"configuration": row["configuration"], "laptime_s": row["laptime_s"], "delta_s": row["delta_s"],
                     "delta_percent": row["delta_percent"], **sectors, "success": row["success"],
                     "iterations": row["iterations"], "wall_time_s": row["wall_time_s"], "status": row["status"]})
    names = list(SETUP_PARAMETERS) + [p.name for _, r in items for p in r.parameters if p.name not in SETUP_PARAMETERS]
    names = list(dict.fromkeys(n for n in names if any(p.name == n for _, r in items for p in r.parameters)))
    setup, punits = [], {}
    for label, r in items:
        values = {p.name: p for p in r.parameters}
        setup.append({"configuration": label, **{n: (values[n].value if n in values else float("nan")) for n in names}})
        punits.update({n: "1" if values[n].unit in ("", "-") else values[n].unit
                       for n in names if n in values and n not in punits})
    devices = [{"configuration": row["configuration"], **row["devices"]} for row in data["table6"]]
    base_name = items[0][0]
    return Comparison(laps=_frame(pd, laps, base_name, units), setup=_frame(pd, setup, base_name, punits),
                      devices=_frame(pd, devices, base_name, {}))
