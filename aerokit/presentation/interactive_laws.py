"""The interactive figures of the control laws (Bokeh): each law drawn over the one or two signals
that move it most (as the result file records it, aerokit.core.ocp.law_records), with the lap's
operating points on it: over one signal the curve and the control at each point, over two the
law as a colour map and the points the lap visits."""

from __future__ import annotations

import numpy as np
from bokeh.layouts import gridplot
from bokeh.models import ColorBar, ColumnDataSource, HoverTool, LinearColorMapper
from bokeh.palettes import Viridis256
from bokeh.plotting import figure

from aerokit.core.results.record import Result

from .interactive_data import Run, legend

TOOLS = "pan,wheel_zoom,box_zoom,reset,save"


def law_figures(runs: list[Run]):
    """One figure per law of each run (None when no run has a law)."""
    figs = [_figure(run, law) for run in runs for law in run.result.laws if law["axes"]]
    return gridplot(figs, ncols=2, toolbar_location="right", merge_tools=True) if figs else None


def _title(run: Run, law: dict) -> str:
    held = f"; {law['held']}" if law["held"] else ""
    return f"{run.name}: {law['device']}.{law['control']}, {law['form']} law{held}"


def _signal(result: Result, law: dict, name: str) -> np.ndarray:
    return np.asarray(result[f"{law['device']}.law.{name}"], float)


def _figure(run: Run, law: dict):
    r, axes, unit = run.result, law["axes"], law["unit"]
    control = np.asarray(r[f"{law['device']}.{law['control']}"], float)
    if len(axes) == 1:
        f = figure(width=460, height=320, title=_title(run, law), tools=TOOLS, x_axis_label=_label(r, law, axes[0]),
                   y_axis_label=f"{law['control']} ({unit})")
        f.line(law["grid_0"], law["values"], line_color=run.colour, line_width=2.0, legend_label="law")
        pts = ColumnDataSource({"x": _signal(r, law, axes[0]), "u": control, "s": r.s})
        dots = f.scatter("x", "u", source=pts, size=4, color="#333333", alpha=0.55, legend_label="lap's points")
        f.add_tools(HoverTool(renderers=[dots], tooltips=[("s", "@s{0} m"), (axes[0], "@x{0.000}"),
                                                          (law["control"], f"@u{{0.000}} {unit}")]))
        legend(f)
        return f
    g0, g1, vals = law["grid_0"], law["grid_1"], np.asarray(law["values"], float)
    f = figure(width=460, height=360, title=_title(run, law), tools=TOOLS, x_range=(g0[0], g0[-1]),
               y_range=(g1[0], g1[-1]), x_axis_label=_label(r, law, axes[0]), y_axis_label=_label(r, law, axes[1]))
    mapper = LinearColorMapper(palette=Viridis256, low=float(vals.min()), high=float(vals.max()) + 1e-9)
    img = f.image(image=[vals.T], x=g0[0], y=g1[0], dw=g0[-1] - g0[0], dh=g1[-1] - g1[0], color_mapper=mapper)
    f.add_layout(ColorBar(color_mapper=mapper, width=10, title=f"{law['control']} ({unit})"), "right")
    pts = ColumnDataSource({"x": _signal(r, law, axes[0]), "y": _signal(r, law, axes[1]), "u": control, "s": r.s})
    dots = f.scatter("x", "y", source=pts, size=4, color="white", line_color="#333333", alpha=0.8)
    f.add_tools(HoverTool(renderers=[img], tooltips=[(axes[0], "$x{0.000}"), (axes[1], "$y{0.000}"),
                                                     ("law", "@image{0.000}")]))
    f.add_tools(HoverTool(renderers=[dots], tooltips=[("s", "@s{0} m"), (law["control"], f"@u{{0.000}} {unit}")]))
    return f


def _label(result: Result, law: dict, name: str) -> str:
    series = result.trajectory.get(f"{law['device']}.law.{name}")
    unit = series.unit if series is not None else ""
    return f"{name} ({unit})" if unit else name
