"""The interactive traces over distance (Bokeh): one column of figures on one distance range, the
corner strip above them, the road of a 3-D track under the speed, the differences against the
baseline, the driver inputs, the aero controls (or the static wing angles), the component states and the
load transfer."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from bokeh.layouts import gridplot
from bokeh.models import ColumnDataSource, CrosshairTool, HoverTool, Range1d, Span
from bokeh.palettes import Category10_10
from bokeh.plotting import figure

from aerokit.analysis.integrals import shown_state
from aerokit.analysis.traces import readable, static_angles
from aerokit.core.results.sign import delta_label

from .interactive_data import TOOLS, TRACE_HEIGHT, ReportData, Run, legend


def _trace_figure(d: ReportData, ylabel: str, height: int = TRACE_HEIGHT):
    """One trace over the shared distance range: crosshair and cursor callback, corners shaded, sectors dotted."""
    f = figure(height=height, sizing_mode="stretch_width", x_range=d.x_range, tools=TOOLS,
               active_drag="xbox_zoom", y_axis_label=ylabel, min_border_left=90, min_border_right=20)
    f.add_tools(CrosshairTool(overlay=d.cursor_line))
    f.xaxis.visible = False
    f.vstrip(x0="a", x1="b", source=d.corner_spans, fill_color="#000000", fill_alpha=0.05, line_alpha=0,
             level="underlay")
    f.vspan(x="s", source=d.sector_lines, line_color="#777777", line_dash="dotted")
    f.js_on_event("mousemove", d.cursor_callback)
    return f


def _lines(d: ReportData, f, quantity: str, unit: str, runs: Sequence[Run] | None = None,
           fmt: str = "0.00") -> None:
    """One line per run of column ``<quantity>_<key>``; a hover that lists every run's value."""
    drawn, tips = [], [("s", "@s{0.0} m")]
    for run in runs if runs is not None else d.runs:
        col = f"{quantity}_{run.key}"
        if col not in d.source.data:
            continue
        r = f.line("s", col, source=d.source, legend_label=run.legend, **run.style)
        drawn.append(r)
        tips.append((run.legend, f"@{col}{{{fmt}}} {unit}"))
        if run.baseline:
            d.baseline_renderers.append(r)
    if drawn:
        f.add_tools(HoverTool(renderers=[drawn[-1]], tooltips=tips, mode="vline", line_policy="nearest"))
        legend(f)


def traces(d: ReportData):
    """The distance traces in one column: corners, speed, Δspeed and Δtime against the baseline,
    steering, wheel torque, every aero control (or the static wing angles), Γx and Γy."""
    figs = [_corner_strip(d)]
    f = _trace_figure(d, "speed (km/h)")
    _lines(d, f, "speed", "km/h", fmt="0.0")
    figs.append(f)
    if "road_elevation" in d.source.data:
        figs += _road_figures(d)
    others = [r for r in d.runs if not r.baseline]
    if d.base is not None:
        for q, what, unit, fmt in (("dspeed", "speed", "km/h", "+0.00"), ("dtime", "time", "s", "+0.000")):
            names = ", ".join(r.name for r in others)
            f = _trace_figure(d, delta_label(what, names if len(others) == 1 else "run", d.base.name, unit)
                                   .replace(": ", "\n"))
            f.add_layout(Span(location=0.0, dimension="width", line_color="#000000", line_width=0.8))
            _lines(d, f, q, unit, others, fmt)
            figs.append(f)
    for q, ylabel, unit in (("steer", "steering δ (deg)", "deg"), ("torque", "wheel torque (kN m)", "kN m")):
        f = _trace_figure(d, ylabel)
        _lines(d, f, q, unit)
        figs.append(f)
    for c in d.controls:
        run = next(r for r in d.runs if c in r.result.trajectory)
        f = _trace_figure(d, f"{readable(c)} ({run.result.trajectory[c].unit})")
        _lines(d, f, d.column(c), run.result.trajectory[c].unit)
        figs.append(f)
    if not d.controls and (f := _static_angle_figure(d)) is not None:
        figs.append(f)
    for x in d.states:  # the component states (a battery's energy), in their display units
        shown = shown_state(x)
        f = _trace_figure(d, f"{readable(x['name'])} ({shown.unit})")
        _lines(d, f, d.column(x["name"]), shown.unit, fmt="0.000")
        figs.append(f)
    for q, ylabel in (("gx", "Γx, to the rear (kN)"), ("gy", "Γy, to the right (kN)")):
        f = _trace_figure(d, ylabel)
        _lines(d, f, q, "kN")
        figs.append(f)
    figs[-1].xaxis.visible = True
    figs[-1].xaxis.axis_label = "distance along the centre line s (m)"
    figs[-1].height += 40
    return gridplot([[f] for f in figs], toolbar_location="right", merge_tools=True, sizing_mode="stretch_width")


def _road_figures(d: ReportData) -> list:
    """Elevation (m) and banking and slope (deg) of a 3-D track, each a trace under the speed."""
    out = []
    for cols, ylabel, unit in ((("road_elevation", "elevation", "#6b4f2a"),), "elevation (m)", "m"), (
            (("road_banking", "banking (right edge lower +)", "#1b7837"),
             ("road_slope", "slope (uphill +)", "#762a83")), "banking, slope (deg)", "deg"):
        f = _trace_figure(d, ylabel, height=TRACE_HEIGHT * 2 // 3)
        drawn = [f.line("s", col, source=d.source, legend_label=name, line_color=colour, line_width=1.2)
                 for col, name, colour in cols]
        f.add_tools(HoverTool(renderers=drawn[-1:], mode="vline", line_policy="nearest",
                              tooltips=[("s", "@s{0.0} m")] + [(name, f"@{col}{{0.0}} {unit}")
                                                               for col, name, _ in cols]))
        legend(f)
        out.append(f)
    return out


def _corner_strip(d: ReportData):
    """The strip above the traces: corners numbered and shaded (hover: direction and extent), sectors."""
    f = figure(height=60, sizing_mode="stretch_width", x_range=d.x_range, y_range=(0, 1), tools=TOOLS,
               active_drag="xbox_zoom", min_border_left=90, min_border_right=20,
               title="corners (shaded) and sectors (dotted); drag to zoom, hover for values")
    f.add_tools(CrosshairTool(overlay=d.cursor_line))
    f.axis.visible = False
    f.grid.visible = False
    f.js_on_event("mousemove", d.cursor_callback)
    data = {"x": [c.apex % d.length for c in d.corners], "text": [str(c.number) for c in d.corners],
            "start": [c.start for c in d.corners], "end": [c.end % d.length for c in d.corners],
            "dir": [c.direction for c in d.corners]}
    src = ColumnDataSource(data)
    f.quad(left="a", right="b", bottom=0.05, top=0.95, source=d.corner_spans, fill_color="#000000",
           fill_alpha=0.08, line_alpha=0)
    r = f.text("x", 0.5, text="text", source=src, text_align="center", text_baseline="middle",
               text_font_size="9pt")
    f.add_tools(HoverTool(renderers=[r], tooltips=[("corner", "@text (@dir)"), ("from", "@start{0} m"),
                                                   ("to", "@end{0} m")]))
    sectors = list(d.ref.track.sectors)
    f.vspan(x="s", source=d.sector_lines, line_color="#777777", line_dash="dotted")
    f.text(sectors, [0.08] * len(sectors), text=[f" S{i + 2}" for i in range(len(sectors))],
           text_font_size="7pt", text_color="#555555", text_baseline="bottom")
    return f


def _static_angle_figure(d: ReportData):
    """No active controls in any run: the static wing angles as constant lines, the y-axis over
    their bounds (one colour per parameter, the baseline's dashed); None without any."""
    names: list[str] = []
    lows, highs = [0.0], []
    for run in d.runs:
        for p in static_angles(run.result):
            names += [p.name] if p.name not in names else []
            lows.append(min(p.value, p.lower) if np.isfinite(p.lower) else p.value)
            highs.append(max(p.value, p.upper) if np.isfinite(p.upper) else p.value)
    if not names:
        return None
    f = _trace_figure(d, "static wing angle (deg)")
    f.title.text = "no active aero controls: static angles (axis over their bounds)"
    tips, lines = [("s", "@s{0.0} m")], []
    for i, name in enumerate(names):
        colour = Category10_10[(i + 2) % 10]
        for run in d.runs:
            col = f"{d.column(name)}_{run.key}"
            if col not in d.source.data:
                continue
            r = f.line("s", col, source=d.source, legend_label=f"{readable(name)}, {run.legend}",
                       **{**run.style, "line_color": colour})
            tips.append((f"{readable(name)}, {run.legend}", f"@{col}{{0.000}} deg"))
            lines.append(r)
            if run.baseline:
                d.baseline_renderers.append(r)
    if highs:
        pad = 0.05 * ((max(highs) - min(lows)) or 1.0)
        f.y_range = Range1d(min(lows) - pad, max(highs) + pad)
    f.add_tools(HoverTool(renderers=[lines[-1]], tooltips=tips, mode="vline"))
    legend(f)
    return f

