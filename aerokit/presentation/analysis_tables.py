"""Tables of the analysis of results as :class:`~aerokit.presentation.table.Table` data: the
design parameters and their lap-time sensitivities, the sensitivities to config values, the
corners (with the time against a baseline per corner and per class of corner) and the GG
envelope of several runs."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from aerokit.analysis.parameters import format_value, parameter_rows, sensitivity_text
from aerokit.core.results.record import Result

from .table import Column, Mark, Table


def parameters(runs: Sequence[tuple[str, Result]]) -> Table:
    """Every design parameter of every run: value, unit, how it was set (at a bound or not) and
    d lap / d value (a number where there is one, else what stands in for it)."""
    cols = [Column("configuration", text=True, shown="report"), Column("parameter", text=True),
            Column("value"), Column("unit", text=True), Column("how it was set", key="setting", text=True),
            Column("d lap / d value", key="sensitivity", fmt="+.3g", signed=True, shown="report"),
            Column("d lap / d value", key="sensitivity_text", shown="console"),
            Column("unit and meaning", key="meaning", text=True, shown="report")]
    rows = []
    for name, r in runs:
        for row in parameter_rows(r):
            sens = row["sensitivity"]
            rows.append([name, row["name"], format_value(row["value"], row["unit"]), row["unit"],
                         row["setting"] + (f", at the {row['bound']} bound" if row["bound"] else ""),
                         sensitivity_text(row) if sens != sens else sens, sensitivity_text(row),
                         row["of"] and f"{sensitivity_unit(row['unit'])}, of {row['of']}"])
    return Table("design parameters", cols, rows)


def sensitivity_unit(unit: str | None) -> str:
    """The unit of d(lap time)/d(value) of a value in ``unit`` (None: not known)."""
    return f"s/{unit}" if unit and unit not in ("-", "1") else "s per unit"


def value_sensitivities(runs: Sequence[tuple[str, Result]], units: Mapping[str, str | None] | None = None) -> Table:
    """The lap-time sensitivity to each config value asked for (at the optimum, no re-solve), in
    s per unit of the value (``units``: the unit of each key, where known), and the lap-time change
    for +1 % of the value; why, where it could not be computed."""
    cols = [Column("configuration", text=True, shown="report"), Column("config value", key="key", text=True),
            Column("at", key="value", fmt=".6g"),
            Column("d lap / d value", key="sensitivity", fmt="+.4g", signed=True),
            Column("unit", text=True), Column("lap for +1 %", "s", key="one_percent_s", fmt="+.4f")]
    units = units or {}
    rows = []
    for name, r in runs:
        for v in r.value_sensitivities:
            unit = sensitivity_unit(units.get(v.key, v.unit or None))
            rows.append([name, v.key, "", Mark("not computed", "bad"), "", v.error[:200]] if v.error else
                        [name, v.key, v.value, v.sensitivity, unit, 0.01 * v.value * v.sensitivity])
    return Table("sensitivities to config values (at the optimum, no re-solve)", cols, rows)


def corners(rows: list[dict], deltas: dict | None = None, title: str = "corners") -> Table:
    """The corners of :func:`aerokit.analysis.corner_table`, or of
    :func:`aerokit.analysis.corner_comparison` with ``deltas`` (its result), then with the time
    of each run against the baseline over each corner's segment; the console then leaves out
    each corner's extent, radius and time to make room for them."""
    names = list(deltas["by_class"]) if deltas else []
    base = deltas.get("baseline", "the first") if deltas else ""
    detail = "report" if names else "all"
    cols = [Column("corner", key="corner"), Column("dir", key="direction", text=True),
            Column("class", text=True), Column("from", "m", key="start_m", fmt=".0f", shown=detail),
            Column("to", "m", key="end_m", fmt=".0f", shown=detail),
            Column("min radius", "m", key="min_radius_m", fmt=".0f", shown=detail),
            Column("mean speed", "km/h", key="mean_speed_kmh", fmt=".1f"),
            Column("min speed", "km/h", key="min_speed_kmh", fmt=".1f", shown=detail),
            Column("time", "s", key="time_s", fmt=".3f", shown=detail),
            *[Column(f"Δt {n} − {base}", "s", key=f"dt_{n}_s", fmt="+.3f", signed=True) for n in names]]
    body = [[r["corner"], r["direction"], r["class"], r["start_m"], r["end_m"], r["min_radius_m"],
             r["mean_speed_ms"] * 3.6, r["min_speed_ms"] * 3.6, r["time_s"], *[r["dt_segment_s"][n] for n in names]]
            for r in rows]
    if names:
        title = f"time against {base} per corner (braking, corner and exit; negative: faster)"
    return Table(title, cols, body)


def corner_classes(deltas: dict) -> Table:
    """The time of each run against the baseline over the corners of each class, within and
    between the corners, and over the lap (from :func:`aerokit.analysis.corner_comparison`)."""
    names, base = list(deltas["by_class"]), deltas.get("baseline", "the first")
    labels = (("low", "low-speed corners"), ("medium", "medium-speed corners"), ("high", "high-speed corners"),
              ("within_corners", "of which within the corners"), ("between_corners", "of which between the corners"),
              ("lap", "whole lap"))
    cols = [Column(f"time against {base}", key="part", text=True),
            *[Column(f"{n} − {base}", "s", key=n, fmt="+.3f", signed=True) for n in names]]
    return Table(f"time against {base} per class of corner", cols,
                 [[text, *[deltas["by_class"][n][k] for n in names]] for k, text in labels])


#: why a GG figure can be missing (NaN): its part of the diagram holds no point of the lap
GG_MISSING = ("n/a: no point of the lap in that part of the GG diagram (combined braking: the car never brakes "
              "while turning to one side, or to both)")


def _with_change(cell) -> str:
    """A GG cell (value, change against the first run in per cent or None): ``0.123 (+1.23 %)``;
    ``n/a`` where there is no value (:data:`GG_MISSING`), the change left out where there is none."""
    value, change = cell
    text = "n/a" if value != value else f"{value:.3f}"
    return text if change is None or change != change else f"{text} ({change:+.2f} %)"


def gg_envelopes(rows: list[dict]) -> Table:
    """The GG envelope of each run (:func:`aerokit.analysis.gg_rows`), each value with its change
    against the first run; the console shows the area and four of the limits."""
    keys = (("area", "area", "g²", True), ("pure_lateral", "pure lateral", "g", True),
            ("pure_braking", "pure braking", "g", False), ("combined_braking", "combined braking", "g", True),
            ("combined_acceleration", "combined acceleration", "g", True),
            ("max_lateral", "max lateral", "g", False), ("max_braking", "max braking", "g", True),
            ("max_acceleration", "max acceleration", "g", False))
    cols = [Column("configuration", text=True),
            *[Column(name, unit, key=k, fmt=_with_change, shown="all" if brief else "report")
              for k, name, unit, brief in keys],
            Column("sectors with data", key="coverage", shown="report")]
    body = [[r["configuration"], *[(r[k], None if i == 0 else r["change_percent"][k]) for k, *_ in keys],
             f"{r['sectors_measured']} of {r['sectors']}"] for i, r in enumerate(rows)]
    missing = any(r[k] != r[k] for r in rows for k, *_ in keys)
    return Table("GG envelope (change against the first)", cols, body, notes=[GG_MISSING] if missing else [])
