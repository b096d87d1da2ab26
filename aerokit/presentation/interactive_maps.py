"""The interactive track map and GG diagram (Bokeh), each with one dot per run where the cursor
is on the traces. The map's racing line of one run is coloured by any channel, chosen with two
selects (the channel, Δtime and Δspeed against the baseline among them, and the run), with a
colour bar."""

from __future__ import annotations

import numpy as np
from bokeh.layouts import row
from bokeh.models import ColorBar, ColumnDataSource, CustomJS, HoverTool, LinearColorMapper, Select, Span
from bokeh.palettes import RdBu11, Turbo256
from bokeh.plotting import figure

from aerokit import analysis as an

from .interactive_data import ReportData, legend

#: the map's colours: recolour the dots of the chosen run by the chosen channel, over its range
#: (a difference over a range symmetric about zero, in a diverging palette)
_COLOUR_JS = """
const ch = chan.value;
let j = runs.indexOf(who.value);
if (!((ch + '_' + runs[j]) in src.data)) {
  j = runs.findIndex(k => (ch + '_' + k) in src.data);
  if (j < 0) return;
  if (who.value != runs[j]) { who.value = runs[j]; return; }
}
const col = ch + '_' + runs[j], v = src.data[col], m = meta[ch];
let mn = Infinity, mx = -Infinity;
for (const q of v) { if (q < mn) mn = q; if (q > mx) mx = q; }
if (m.delta) { const a = Math.max(Math.abs(mn), Math.abs(mx)) || 1; mn = -a; mx = a; }
if (!(mx > mn)) mx = mn + 1;
mapper.setv({palette: m.delta ? diverging : sequential, low: mn, high: mx});
dots.glyph.setv({x: {field: 'x_' + runs[j]}, y: {field: 'y_' + runs[j]}, fill_color: {field: col, transform: mapper}});
bar.title = m.axis + ', ' + labels[j];
hover.tooltips = [['s', '@s{0.0} m'], [m.axis, '@{' + col + '}' + (m.digits ? '{0.' + '0'.repeat(m.digits) + '}' : '{0}')]];
"""


def tag(run, renderer):
    """``renderer``, tagged as one of ``run``'s (its tick box finds it by the tag)."""
    renderer.tags = [*renderer.tags, run.tag]
    return renderer


def track_map(d: ReportData) -> tuple:
    """The racing line of every run, one of them dotted in the colours of a channel (hover:
    distance and value), the track edges, corner numbers and sector lines, the cursor's distance
    as one dot per run; and the row of selects that recolour it."""
    tr = d.ref.track
    f = figure(width=460, height=420, match_aspect=True, tools="pan,wheel_zoom,box_zoom,reset,save",
               title="racing line (hover the traces: the dots follow)",
               x_axis_label="x (m)", y_axis_label="y (m)")
    nx, ny = -np.sin(tr.heading), np.cos(tr.heading)
    for sign, w in ((1.0, tr.width_left), (-1.0, tr.width_right)):
        f.line(np.append(tr.x + sign * w * nx, tr.x[0] + sign * w[0] * nx[0]),
               np.append(tr.y + sign * w * ny, tr.y[0] + sign * w[0] * ny[0]), line_color="#999999",
               line_width=0.8)
    main = next(r for r in d.runs if not r.baseline)
    for run in d.runs:
        tag(run, f.line(f"x_{run.key}", f"y_{run.key}", source=d.source, legend_label=run.legend,
                        **{**run.style, "line_width": 1.0}))
    col = f"speed_{main.key}"
    v = d.source.data[col]
    mapper = LinearColorMapper(palette=Turbo256, low=float(np.nanmin(v)), high=float(np.nanmax(v)))
    dots = f.scatter(f"x_{main.key}", f"y_{main.key}", source=d.source, size=4, line_alpha=0,
                     fill_color={"field": col, "transform": mapper}, name="map_dots")
    hover = HoverTool(renderers=[dots], tooltips=[("s", "@s{0.0} m"), ("speed (km/h)", f"@{col}{{0.0}}")])
    f.add_tools(hover)
    bar = ColorBar(color_mapper=mapper, title=f"speed (km/h), {main.name}", width=10, name="map_colour_bar")
    f.add_layout(bar, "right")
    _marks(d, f)
    for run in d.runs:
        tag(run, f.scatter("x", "y", source=d.map_cursors[run.key], size=11, fill_color=run.colour,
                           line_color="#000000", line_width=1.5))
    legend(f, "below")
    options: dict[str, list[tuple[str, str]]] = {}
    for key, ch in d.channels.items():
        options.setdefault(ch.group, []).append((key, ch.axis))
    chan = Select(title="colour the line by", value="speed", options={g: options[g] for g in d.groups},
                  name="map_channel", width=300)
    who = Select(title="of the run", value=main.key, options=[(r.key, r.legend) for r in d.runs], name="map_run",
                 width=150)
    cb = CustomJS(args={**d.script_args(), "chan": chan, "who": who, "mapper": mapper, "dots": dots, "bar": bar,
                        "hover": hover, "labels": [r.name for r in d.runs], "diverging": list(RdBu11),
                        "sequential": list(Turbo256)}, code=_COLOUR_JS)
    chan.js_on_change("value", cb)
    who.js_on_change("value", cb)
    return f, row(chan, who)


def _marks(d: ReportData, f) -> None:
    """Corner numbers beside the apexes, and the start and sector lines across the track."""
    tr = d.ref.track
    nx, ny = -np.sin(tr.heading), np.cos(tr.heading)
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
        src = ColumnDataSource({"ay": pts.ay.astype(np.float32), "ax": pts.ax.astype(np.float32),
                                "s": np.asarray(r.s, np.float32)})
        dots = tag(run, f.scatter("ay", "ax", source=src, size=3, fill_color=run.colour, line_alpha=0,
                                  fill_alpha=0.35, legend_label=run.legend))
        ey, ex = env.closed()
        cover = "" if have == n else f", {have} of {n} sectors with data"
        tag(run, f.line(ey, ex, legend_label=f"{run.legend}: area {env.area:.3f} g²{cover}",
                        **{**run.style, "line_width": 2.0}))
        if have < n:
            gy, gx = env.gaps()
            tag(run, f.line(gy, gx, line_color=run.colour, line_dash="dotted", line_width=1.0,
                            legend_label="no data in these directions (not in the area)"))
        f.add_tools(HoverTool(renderers=[dots], tooltips=[(run.legend, ""), ("s", "@s{0.0} m"),
                                                          ("a_y", "@ay{0.000} g"), ("a_x", "@ax{0.000} g")]))
        tag(run, f.scatter("x", "y", source=d.gg_cursors[run.key], size=11, fill_color=run.colour,
                           line_color="#000000", line_width=1.5))
    legend(f, "below")
    return f
