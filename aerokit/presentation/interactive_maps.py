"""The interactive track map and GG diagram (Bokeh), each with one dot per run where the cursor
is on the traces."""

from __future__ import annotations

import numpy as np
from bokeh.models import ColorBar, ColumnDataSource, HoverTool, LinearColorMapper, Span
from bokeh.palettes import Turbo256
from bokeh.plotting import figure

from aerokit import analysis as an

from .interactive_data import ReportData, legend


def track_map(d: ReportData):
    """The racing line of the first result coloured by its speed (hover: distance and speed), the
    others and the baseline as lines, the track edges, corner numbers and sector lines, and the
    cursor's distance as one dot per run."""
    tr = d.ref.track
    f = figure(width=460, height=440, match_aspect=True, tools="pan,wheel_zoom,box_zoom,reset,save",
               title="racing line (hover the traces: the dots follow)",
               x_axis_label="x (m)", y_axis_label="y (m)")
    nx, ny = -np.sin(tr.heading), np.cos(tr.heading)
    for sign, w in ((1.0, tr.width_left), (-1.0, tr.width_right)):
        f.line(np.append(tr.x + sign * w * nx, tr.x[0] + sign * w[0] * nx[0]),
               np.append(tr.y + sign * w * ny, tr.y[0] + sign * w[0] * ny[0]), line_color="#999999",
               line_width=0.8)
    main = next(r for r in d.runs if not r.baseline)
    for run in d.runs:
        if run is main:
            continue
        r = f.line(f"x_{run.key}", f"y_{run.key}", source=d.source, legend_label=run.legend,
                   **{**run.style, "line_width": 1.0})
        if run.baseline:
            d.baseline_renderers.append(r)
    v = d.source.data[f"speed_{main.key}"]
    mapper = LinearColorMapper(palette=Turbo256, low=float(v.min()), high=float(v.max()))
    dots = f.scatter(f"x_{main.key}", f"y_{main.key}", source=d.source, size=4, line_alpha=0,
                     fill_color={"field": f"speed_{main.key}", "transform": mapper},
                     legend_label=f"{main.name} (colour: speed)")
    f.add_tools(HoverTool(renderers=[dots], tooltips=[("s", "@s{0.0} m"),
                                                      *[(run.legend, f"@speed_{run.key}{{0.0}} km/h")
                                                        for run in d.runs]]))
    f.add_layout(ColorBar(color_mapper=mapper, title=f"speed of {main.name} (km/h)", width=10), "right")
    span = max(np.ptp(tr.x), np.ptp(tr.y))
    idx = np.arange(tr.s.size)

    def at(s):
        return int(round(np.interp(s % d.length, tr.s, idx))) % tr.s.size

    js = [at(c.apex) for c in d.corners]
    off = np.array([(-1.0 if c.direction == "left" else 1.0) * 0.04 * span for c in d.corners])
    f.text(tr.x[js] + off * nx[js], tr.y[js] + off * ny[js], text=[str(c.number) for c in d.corners],
           text_align="center", text_baseline="middle", text_font_size="9pt", text_font_style="bold")
    js = [at(b) for b in (0.0, *tr.sectors)]
    w = 2.5 * np.maximum(tr.width_left[js], tr.width_right[js])
    f.multi_line([[x - a * u, x + a * u] for x, a, u in zip(tr.x[js], w, nx[js])],
                 [[y - a * u, y + a * u] for y, a, u in zip(tr.y[js], w, ny[js])], line_color="#000000",
                 line_width=2.5)
    f.text(tr.x[js] + 0.03 * span * nx[js], tr.y[js] + 0.03 * span * ny[js],
           text=["start / S1"] + [f"S{i + 2}" for i in range(len(tr.sectors))], text_font_size="8pt",
           text_align="center")
    for run in d.runs:
        r = f.scatter("x", "y", source=d.map_cursors[run.key], size=11, fill_color=run.colour,
                      line_color="#000000", line_width=1.5)
        if run.baseline:
            d.baseline_renderers.append(r)
    legend(f, below=True)
    return f


def gg(d: ReportData, bins: int = 72):
    """GG points and envelope of every run (sectors without points left out of the envelope and
    drawn dotted), hover: distance and accelerations; the cursor's distance as one dot per run."""
    f = figure(width=460, height=440, match_aspect=True, tools="pan,wheel_zoom,box_zoom,reset,save",
               title="GG diagram (envelope areas in the legend)",
               x_axis_label="lateral acceleration a_y (g, left +)",
               y_axis_label="longitudinal acceleration a_x (g, forward +)")
    f.add_layout(Span(location=0.0, dimension="width", line_color="#000000", line_width=0.6))
    f.add_layout(Span(location=0.0, dimension="height", line_color="#000000", line_width=0.6))
    for run in d.runs:
        r = run.result
        pts = an.gg_points(r, "g")
        env = an.envelope(pts, bins)
        have, n = env.coverage
        src = ColumnDataSource({"ay": pts.ay, "ax": pts.ax, "s": np.asarray(r.s, float)})
        dots = f.scatter("ay", "ax", source=src, size=3, fill_color=run.colour, line_alpha=0, fill_alpha=0.35,
                         legend_label=run.legend)
        ey, ex = env.closed()
        cover = "" if have == n else f", {have} of {n} sectors with data"
        line = f.line(ey, ex, legend_label=f"{run.legend}: area {env.area:.3f} g²{cover}",
                      **{**run.style, "line_width": 2.0})
        rs = [dots, line]
        if have < n:
            gy, gx = env.gaps()
            rs.append(f.line(gy, gx, line_color=run.colour, line_dash="dotted", line_width=1.0,
                             legend_label="no data in these directions (not in the area)"))
        f.add_tools(HoverTool(renderers=[dots], tooltips=[(run.legend, ""), ("s", "@s{0.0} m"),
                                                          ("a_y", "@ay{0.000} g"), ("a_x", "@ax{0.000} g")]))
        rs.append(f.scatter("x", "y", source=d.gg_cursors[run.key], size=11, fill_color=run.colour,
                            line_color="#000000", line_width=1.5))
        if run.baseline:
            d.baseline_renderers.extend(rs)
    legend(f, below=True)
    return f


