"""Plain-data summaries of the analysis for tables (console, HTML and JSON): the GG figures of
several runs against the first, and the time each run gains per corner and per corner class."""

from __future__ import annotations

from collections.abc import Sequence

from aerokit.core.results.record import Result

from .corners import CLASSES, by_class, corner_table, detect_corners
from .gg import GG_KEYS, gg_summary
from aerokit.core.results.sign import difference, percent_difference


def gg_rows(results: Sequence[tuple[str, Result]], unit: str = "g") -> list[dict]:
    """One row per run: the GG figures of :func:`gg_summary` and their change (%) against the first run."""
    rows = []
    base = None
    for name, r in results:
        g = gg_summary(r, unit)
        base = base or g
        g = {"configuration": name, **g,
             "change_percent": {k: percent_difference(g[k], base[k]) for k in GG_KEYS}}
        rows.append(g)
    return rows


def corner_comparison(results: Sequence[tuple[str, Result]]) -> dict:
    """Corners of the first run's track, classified by its speeds, with each later run's time gained.

    Returns ``{"corners": [...], "by_class": {configuration: {...}}}``: per class the time gained over
    the class's braking-corner-exit segments (they partition the lap, so the classes add up to the
    lap-time difference ``lap``), and the part of it gained ``within_corners`` and
    ``between_corners`` (on the straights and braking zones). Each corner row
    holds the first run's data (see :func:`corner_table`) and ``dt_segment_s`` / ``dt_corner_s``
    as ``{configuration: seconds}`` (negative: faster than the first run).
    """
    if not results:
        return {"corners": [], "by_class": {}}
    base_name, base = results[0]
    corners = detect_corners(base)
    rows = corner_table(base, corners=corners)
    for row in rows:
        row["dt_segment_s"], row["dt_corner_s"] = {}, {}
    classes: dict[str, dict[str, float]] = {}
    for name, r in results[1:]:
        rr = corner_table(r, base, corners=corners)
        for row, x in zip(rows, rr):
            row["dt_segment_s"][name] = x["dt_segment_s"]
            row["dt_corner_s"][name] = x["dt_corner_s"]
        classes[name] = {c: v["total"] for c, v in by_class(rr).items()}
        within = sum(x["dt_corner_s"] for x in rr)
        lap = difference(r.laptime, base.laptime)
        classes[name].update({"within_corners": within, "between_corners": lap - within, "lap": lap})
    return {"baseline": base_name, "corners": rows, "by_class": classes, "classes": list(CLASSES)}
