"""A result as a compact HTML table, for notebooks (``Result._repr_html_``): lap, status, validity,
solver figures, track and design parameters. Every string that comes from a run or a result file
(names, units, messages, paths) is HTML-escaped; nothing is read from outside the result."""

from __future__ import annotations

import html
import math
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .record import Result


def _e(value) -> str:
    return html.escape(str(value), quote=True)


def _number(value, fmt: str) -> str:
    try:
        v = float(value)
    except (TypeError, ValueError):
        return _e(value)
    return format(v, fmt) if math.isfinite(v) else _e(v)


def result_html(result: Result) -> str:
    """The table (an HTML fragment)."""
    r = result
    if r.success:
        status = '<span style="color:#070">success</span>'
    else:
        status = f'<span style="color:#b00">{"not physically valid" if r.solver.success else "not converged"}</span>'
    validity = "physically valid" if r.valid else "not physically valid" + (f": {r.invalid_reason}" if r.invalid_reason
                                                                               else "")
    step = r.grid.get("step")
    rows = [
        ("lap time", f"{_number(r.laptime, '.3f')} s"),
        ("status", f"{status} ({_e(r.solver.return_status)})"),
        ("validity", _e(validity)),
        ("iterations", _e(r.solver.iterations)),
        ("wall time", f"{_number(r.solver.wall_time, '.1f')} s (build {_number(r.solver.build_time, '.1f')} s)"),
        ("track", f"{_e(r.track.name)}, {_number(r.track.length, '.0f')} m, {len(r.s)} points"
                  + (f" (step {_number(step, '.3g')} m)" if step is not None else "")),
    ]
    if r.sector_times and len(r.sector_times) > 1:
        rows.append(("sectors", ", ".join(f"{_number(t, '.3f')} s" for t in r.sector_times)))
    cell = 'style="text-align:left;padding:1px 8px"'
    body = "".join(f"<tr><th {cell}>{name}</th><td {cell}>{value}</td></tr>" for name, value in rows)
    if r.parameters:
        body += f'<tr><th {cell} colspan="2">design parameters</th></tr>'
        for p in r.parameters:
            unit = "" if p.unit in ("", "-", "1") else f" {_e(p.unit)}"
            how = (f"optimised in [{_number(p.lower, '.4g')}, {_number(p.upper, '.4g')}]" if p.optimise else "fixed")
            body += (f"<tr><td {cell}>{_e(p.name)}</td><td {cell}>{_number(p.value, '.4g')}{unit} "
                     f'<span style="color:#666">{how}</span></td></tr>')
    title = _e(r.config_source or r.track.name)
    return (f'<table style="border-collapse:collapse"><caption style="text-align:left">'
            f"<b>aerokit Result</b> {title}</caption>{body}</table>")
