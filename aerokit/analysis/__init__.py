"""Analysis of results (numpy only): sector times, corners, GG diagrams, load transfer, deltas.

Every function takes :class:`aerokit.core.results.record.Result` objects, as returned by
:func:`aerokit.read_result`; see docs/analysis.md for the definitions. Figures of the same
quantities are in :mod:`aerokit.presentation.plots` (matplotlib, imported only when used).
"""

from .corners import (
    CLASSES,
    Corner,
    DetectionSettings,
    by_class,
    classify,
    corner_table,
    corner_time,
    detect_corners,
    detect_corners_on,
    mean_speed,
    segments,
    span_time,
)
from .frames import corners_frame, sectors_frame
from .gg import GG_KEYS, Envelope, GGPoints, envelope, gg_change, gg_points, gg_summary, hull_area
from .lap import (
    Delta,
    LoadTransfer,
    delta,
    gravity,
    interp_periodic,
    lap_length,
    load_transfer,
    sector_times,
    speed,
    time_at,
)
from aerokit.core.results.sign import TIME_NOTE, delta_label, difference, percent_difference
from .summary import corner_comparison, gg_rows

__all__ = [
    "CLASSES", "GG_KEYS", "TIME_NOTE", "Corner", "Delta", "DetectionSettings", "Envelope", "GGPoints", "LoadTransfer",
    "by_class", "classify", "corner_comparison", "corner_table", "corners_frame", "corner_time", "delta", "delta_label",
    "detect_corners", "difference",
    "detect_corners_on", "envelope", "gg_change", "gg_points", "gg_rows", "gg_summary", "gravity", "hull_area",
    "interp_periodic", "lap_length", "load_transfer", "mean_speed", "percent_difference", "sector_times",
    "sectors_frame", "segments", "span_time",
    "speed", "time_at",
]
