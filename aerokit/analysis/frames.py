"""The corner and sector tables as ``pandas.DataFrame`` objects, for notebooks (pandas is the
optional part ``aerokit[export]``; the numbers are those of :func:`.corners.corner_table` and
:func:`.lap.sector_times`). Each frame's ``attrs["units"]`` gives every column's unit."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from aerokit.core.contract.errors import import_optional
from aerokit.core.results.record import Result
from aerokit.core.results.sign import difference

from .corners import Corner, DetectionSettings, corner_table
from .lap import lap_length, sector_times

#: the unit of a corner-table column, by its name's ending (``dt_corner_s`` in s)
_SUFFIX_UNITS = (("_deg", "deg"), ("_ms", "m/s"), ("_m", "m"), ("_s", "s"))


def _unit(column: str) -> str:
    for suffix, unit in _SUFFIX_UNITS:
        if column.endswith(suffix):
            return unit
    return ""


def corners_frame(result: Result, baseline: Result | None = None, corners: Sequence[Corner] | None = None,
                  settings: DetectionSettings | None = None):
    """One row per corner, indexed by its number (``corner``): the columns of
    :func:`~.corners.corner_table` (position, direction, class, speeds, time, and with a
    ``baseline`` the time gained, run minus baseline: negative is faster)."""
    pd = import_optional("pandas", "export", "aerokit.analysis.corners_frame()")
    rows = corner_table(result, baseline=baseline, corners=corners, settings=settings)
    df = pd.DataFrame(rows)
    if df.empty:
        df = pd.DataFrame(columns=["corner", "direction", "start_m", "end_m", "apex_m", "length_m",
                                   "min_radius_m", "turn_deg", "class", "mean_speed_ms", "min_speed_ms", "time_s"])
    df = df.set_index("corner")
    df.attrs["units"] = {c: _unit(c) for c in df.columns}
    return df


def sectors_frame(result: Result, baseline: Result | None = None):
    """One row per sector, indexed by its number from 1 (``sector``): ``start_m``, ``end_m``,
    ``time_s``; with a ``baseline`` (same track) also ``baseline_time_s`` and ``dt_s`` (run minus
    baseline: negative is faster). The sector times add up to the lap time."""
    pd = import_optional("pandas", "export", "aerokit.analysis.sectors_frame()")
    bounds = np.sort(np.asarray(result.track.sectors, float))
    edges = np.concatenate([[0.0], bounds, [lap_length(result)]])
    times = sector_times(result)
    data = {"start_m": edges[:-1], "end_m": edges[1:], "time_s": times}
    if baseline is not None:
        if abs(lap_length(baseline) - lap_length(result)) > 1e-6 * max(1.0, lap_length(result)):
            raise ValueError(f"the results are on different tracks ({result.track.name}, {baseline.track.name})")
        base = sector_times(baseline, tuple(bounds))
        data["baseline_time_s"] = base
        data["dt_s"] = difference(times, base)
    df = pd.DataFrame(data, index=pd.Index(np.arange(1, len(times) + 1), name="sector"))
    df.attrs["units"] = {c: "m" if c.endswith("_m") else "s" for c in df.columns}
    return df
