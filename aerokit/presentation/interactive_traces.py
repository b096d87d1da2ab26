"""The stack of traces over distance (Bokeh): the corner strip, then one slot per picked channel,
all on one distance range. Each slot holds one line per run; the picker
(:mod:`.interactive_picker`) points a slot's lines at a channel's columns, and a small callback
fits each slot's y range to the data inside the distance range shown whenever that range, the
stack or the runs shown change. Hovering a slot moves the cursor: its distance on the track map
and in the GG diagram, and every shown channel's value of every shown run in the read-out."""

from __future__ import annotations

import numpy as np
from bokeh.layouts import gridplot
from bokeh.models import ColumnDataSource, CrosshairTool, CustomJS, Div, HoverTool, InlineStyleSheet, Range1d, Span
from bokeh.plotting import figure

from .interactive_data import TOOLS, TRACE_HEIGHT, ReportData, legend

#: how many channels the stack shows at once
MAX_SLOTS = 12
#: room to the right of every trace for its legend, the same for all so that their distances line up
LEGEND_WIDTH = 140
#: the functions the stack's callbacks share: ``layout`` points the slots at the picked channels
#: and shows the runs ticked, ``fit`` fits each shown slot's y range to the distance range shown
STACK_JS = """
function layout() {
  const v = picked.value.slice(0, slots.length);
  for (let i = 0; i < slots.length; i++) {
    const on = i < v.length;
    slots[i].visible = on;
    if (!on) continue;
    const m = meta[v[i]];
    slots[i].left[0].axis_label = m.axis;
    zeros[i].visible = m.delta;
    for (let j = 0; j < runs.length; j++) {
      const col = v[i] + '_' + runs[j];
      const have = col in src.data;
      if (lines[i][j].glyph.y.field != (have ? col : '_nan')) lines[i][j].glyph.y = {field: have ? col : '_nan'};
      lines[i][j].visible = have && toggles.active.includes(j);
    }
  }
  for (let i = 0; i < slots.length; i++) slots[i].below[0].visible = (i == v.length - 1);
}
function fit() {
  const s = src.data.s, a = xr.start, b = xr.end, n = s.length;
  let L = 0, H = n;
  while (L < H) { const m = (L + H) >> 1; if (s[m] < a) L = m + 1; else H = m; }
  const lo = Math.max(0, L - 1);
  L = 0; H = n;
  while (L < H) { const m = (L + H) >> 1; if (s[m] <= b) L = m + 1; else H = m; }
  const hi = Math.min(n - 1, L);
  for (let i = 0; i < slots.length; i++) {
    if (!slots[i].visible) continue;
    let mn = Infinity, mx = -Infinity;
    for (const r of lines[i]) {
      if (!r.visible) continue;
      const y = src.data[r.glyph.y.field];
      for (let k = lo; k <= hi; k++) { const q = y[k]; if (q < mn) mn = q; if (q > mx) mx = q; }
    }
    if (!(mn <= mx)) continue;
    const pad = mx > mn ? 0.06 * (mx - mn) : (Math.abs(mx) * 0.05 || 1);
    ys[i].setv({start: mn - pad, end: mx + pad});
  }
}
"""
#: the cursor: the point of the common grid nearest to the mouse (a binary search), its place on
#: the map and in the GG diagram for each run, and the read-out of every shown channel there
_CURSOR_JS = r"""
const x = cb_obj.x;
if (x == null) return;
const s = src.data.s;
let lo = 0, hi = s.length - 1;
while (hi - lo > 1) { const m = (lo + hi) >> 1; if (s[m] <= x) lo = m; else hi = m; }
const k = (Math.abs(s[hi] - x) < Math.abs(x - s[lo])) ? hi : lo;
const d = src.data, on = toggles.active;
for (let i = 0; i < runs.length; i++) {
  const key = runs[i];
  maps[i].data = {x: [d['x_' + key][k]], y: [d['y_' + key][k]], s: [s[k]]};
  ggs[i].data = {x: [d['ay_' + key][k]], y: [d['ax_' + key][k]], s: [s[k]]};
}
let h = '<table><tr><th>s = ' + s[k].toFixed(1) + ' m</th>';
for (const j of on) h += '<th style="color:' + colours[j] + '">' + names[j] + '</th>';
h += '</tr>';
for (const c of picked.value) {
  const m = meta[c];
  h += '<tr><td class="l">' + m.html + '</td>';
  for (const j of on) {
    const col = d[c + '_' + runs[j]];
    const q = col === undefined ? NaN : col[k];
    h += '<td>' + (isFinite(q) ? (m.delta && q > 0 ? '+' : '') + q.toFixed(m.digits).replace(/^-(0\.?0*)$/, '$1') : '–') + '</td>';
  }
  h += '</tr>';
}
readout.text = h + '</table>';
"""
_READOUT_CSS = """
table { border-collapse: collapse; font-size: 12px; font-variant-numeric: tabular-nums; }
th, td { border-bottom: 1px solid #ddd; padding: 1px 6px; text-align: right; white-space: nowrap; }
td.l, th:first-child { text-align: left; color: #333; max-width: 220px; overflow: hidden; text-overflow: ellipsis; }
"""


class Stack:
    """The trace slots and what the page's callbacks need of them."""

    def __init__(self, d: ReportData, picked: list[str]):
        self.d = d
        self.slots, self.lines, self.ys, self.zeros = [], [], [], []
        self.readout = Div(text="<i>Hover a trace: every shown channel's value of every run at that distance.</i>",
                           width=440, name="readout", stylesheets=[InlineStyleSheet(css=_READOUT_CSS)])
        for i in range(MAX_SLOTS):
            self._slot(picked[i] if i < len(picked) else None, last=i == len(picked) - 1)

    def _slot(self, key: str | None, last: bool) -> None:
        d = self.d
        lo, hi = self._full_range(key)
        ch = d.channels.get(key) if key else None
        ys = Range1d(lo, hi)
        f = figure(height=TRACE_HEIGHT, sizing_mode="stretch_width", x_range=d.x_range, y_range=ys, tools=TOOLS,
                   active_drag="xbox_zoom", y_axis_label=ch.axis if ch else "", min_border_left=90,
                   min_border_right=LEGEND_WIDTH, visible=key is not None, name=f"slot_{len(self.slots)}")
        f.add_tools(CrosshairTool(overlay=d.cursor_line))
        f.xaxis.visible = last
        f.xaxis.axis_label = "distance along the centre line s (m)"
        f.yaxis.axis_label_text_font_size = "8pt"
        f.vstrip(x0="a", x1="b", source=d.corner_spans, fill_color="#000000", fill_alpha=0.05, line_alpha=0,
                 level="underlay")
        f.vspan(x="s", source=d.sector_lines, line_color="#777777", line_dash="dotted")
        zero = Span(location=0.0, dimension="width", line_color="#000000", line_width=0.8,
                    visible=bool(ch and ch.delta))
        f.add_layout(zero)
        lines = []
        for run in d.runs:
            have = key is not None and d.has(key, run)
            r = f.line("s", f"{key}_{run.key}" if have else "_nan", source=d.source, legend_label=run.legend[:24],
                       visible=have, **run.style)
            r.tags = [run.tag, "trace"]
            lines.append(r)
        legend(f, "right")
        self.slots.append(f)
        self.lines.append(lines)
        self.ys.append(ys)
        self.zeros.append(zero)

    def _full_range(self, key: str | None) -> tuple[float, float]:
        cols = [self.d.source.data[f"{key}_{r.key}"] for r in self.d.runs if key and self.d.has(key, r)]
        vals = np.concatenate(cols) if cols else np.array([])
        vals = vals[np.isfinite(vals)]
        if not vals.size:
            return 0.0, 1.0
        lo, hi = float(vals.min()), float(vals.max())
        pad = 0.06 * (hi - lo) if hi > lo else (abs(hi) * 0.05 or 1.0)
        return lo - pad, hi + pad

    def args(self, picked, toggles) -> dict:
        """The arguments of every callback that runs :data:`STACK_JS`."""
        return {**self.d.script_args(), "slots": self.slots, "lines": self.lines, "ys": self.ys,
                "zeros": self.zeros, "xr": self.d.x_range, "picked": picked, "toggles": toggles}

    def connect(self, picked, toggles) -> None:
        """Fit the y ranges when the distance range changes; move the cursor with the mouse."""
        fit = CustomJS(args=self.args(picked, toggles), code=STACK_JS + "fit();")
        self.d.x_range.js_on_change("start", fit)
        self.d.x_range.js_on_change("end", fit)
        d = self.d
        keys = [r.key for r in d.runs]
        cursor = CustomJS(args={**d.script_args(), "picked": picked, "toggles": toggles, "readout": self.readout,
                                "maps": [d.map_cursors[k] for k in keys], "ggs": [d.gg_cursors[k] for k in keys]},
                          code=_CURSOR_JS)
        for f in [self.strip, *self.slots]:
            f.js_on_event("mousemove", cursor)

    def layout(self):
        """The corner strip and the slots in one column, one toolbar."""
        self.strip = _corner_strip(self.d)
        return gridplot([[f] for f in [self.strip, *self.slots]], toolbar_location="right", merge_tools=True,
                        sizing_mode="stretch_width")


def _corner_strip(d: ReportData):
    """The strip above the traces: corners numbered and shaded (hover: direction and extent), sectors."""
    f = figure(height=60, sizing_mode="stretch_width", x_range=d.x_range, y_range=(0, 1), tools=TOOLS,
               active_drag="xbox_zoom", min_border_left=90, min_border_right=LEGEND_WIDTH,
               title="corners (shaded) and sectors (dotted); drag to zoom, hover for values")
    f.add_tools(CrosshairTool(overlay=d.cursor_line))
    f.axis.visible = False
    f.grid.visible = False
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
