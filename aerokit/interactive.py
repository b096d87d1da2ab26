"""The interactive figures of the HTML report, drawn with Bokeh (imported only when a report is written).

Every trace over distance shares one distance axis: zooming or panning one zooms or pans them all,
one crosshair runs through all of them, and hovering shows every run's value at that distance.
The same distance is marked on the track map and in the GG diagram (a Bokeh ``CustomJS`` callback of
a few lines, the only script aerokit adds; everything else is Bokeh's own). A check box shows or
hides the baseline in every figure, and clicking a legend entry hides that line.

All runs are drawn over the distance points of the first run given (the baseline of a report), each
interpolated there as :func:`aerokit.analysis.delta` does, so the values under the cursor are
compared at the same point of the centre line. Differences are run minus baseline
(:mod:`aerokit.core.results.sign`).
"""

from __future__ import annotations

from collections.abc import Sequence

import attrs
import numpy as np
from bokeh.layouts import gridplot
from bokeh.models import (
    Checkbox,
    ColorBar,
    ColumnDataSource,
    CrosshairTool,
    CustomJS,
    HoverTool,
    LinearColorMapper,
    Range1d,
    Span,
)
from bokeh.palettes import Category10_10, Turbo256, Viridis256
from bokeh.plotting import figure

from aerokit import analysis as an
from aerokit.analysis.aeromap import aero_map, combined_map, element_curves, element_title
from aerokit.core.results.sign import delta_label
from aerokit.analysis.traces import (
    device_controls,
    racing_line,
    readable,
    static_angles,
    static_counterpart,
    unless_unreadable,
    wheel_torque,
)
from aerokit.core.contract.aero import COMPONENTS
from aerokit.core.results.record import Result

BASE_COLOUR = "#555555"
TOOLS = "xpan,xwheel_zoom,xbox_zoom,reset,save"
TRACE_HEIGHT = 170
#: the callback that puts the cursor's distance on the map and in the GG diagram: the point of
#: the common distance grid nearest to the mouse, for each run (a binary search of the grid)
_CURSOR_JS = """
const x = cb_obj.x;
if (x == null) return;
const s = grid.data.s;
let lo = 0, hi = s.length - 1;
while (hi - lo > 1) { const m = (lo + hi) >> 1; if (s[m] <= x) lo = m; else hi = m; }
const k = (Math.abs(s[hi] - x) < Math.abs(x - s[lo])) ? hi : lo;
for (let i = 0; i < keys.length; i++) {
  const key = keys[i];
  maps[i].data = {x: [grid.data['x_' + key][k]], y: [grid.data['y_' + key][k]], s: [s[k]]};
  ggs[i].data = {x: [grid.data['ay_' + key][k]], y: [grid.data['ax_' + key][k]], s: [s[k]]};
}
"""


@attrs.frozen
class Run:
    """A result as drawn: column key, name, colour, and whether it is the baseline."""

    key: str
    name: str
    result: Result
    colour: str
    baseline: bool = False

    @property
    def style(self) -> dict:
        return {"line_color": self.colour, "line_width": 1.2 if self.baseline else 1.6,
                "line_dash": "dashed" if self.baseline else "solid"}

    @property
    def legend(self) -> str:
        return f"{self.name} (baseline)" if self.baseline else self.name


def runs_of(results: Sequence[tuple[str, Result]], baseline: tuple[str, Result] | None) -> list[Run]:
    """The baseline (if any) first, then each result in its colour."""
    out = [Run("b", baseline[0], baseline[1], BASE_COLOUR, True)] if baseline else []
    out += [Run(f"r{i}", n, r, Category10_10[i % 10]) for i, (n, r) in enumerate(results)]
    return out


class _Figures:
    """Builds the figures of one report, keeping the renderers the baseline check box switches."""

    def __init__(self, runs: list[Run]):
        self.runs = runs
        self.base = next((r for r in runs if r.baseline), None)
        self.ref = runs[0].result
        self.length = self.ref.track.length
        self.corners = an.detect_corners(self.ref)
        self.s = np.asarray(self.ref.s, float)
        self.baseline_renderers: list = []
        self.x_range = Range1d(0.0, self.length, bounds=(0.0, self.length), name="distance")
        self.cursor_line = Span(dimension="height", line_color="#000000", line_alpha=0.5, line_width=1)
        self.source = ColumnDataSource(self._columns(), name="trace_data")
        self.map_cursors = {r.key: ColumnDataSource({"x": [], "y": [], "s": []}, name=f"map_cursor_{r.key}")
                            for r in runs}
        self.gg_cursors = {r.key: ColumnDataSource({"x": [], "y": [], "s": []}, name=f"gg_cursor_{r.key}")
                           for r in runs}
        spans = [(a, b) for c in self.corners
                 for a, b in ((c.start, min(c.end, self.length)), (0.0, c.end - self.length)) if b > a]
        self.corner_spans = ColumnDataSource({"a": [a for a, _ in spans], "b": [b for _, b in spans]})
        self.sector_lines = ColumnDataSource({"s": list(self.ref.track.sectors)})

    # data -------------------------------------------------------------------------------------------
    def _at(self, r: Result, values: np.ndarray) -> np.ndarray:
        return np.interp(self.s, r.s, np.asarray(values, float), period=r.track.length).astype(np.float32)

    def _columns(self) -> dict:
        cols = {"s": self.s.astype(np.float32)}
        tr = self.ref.track
        if tr.three_dimensional:  # the road under the speed trace (first result's track)
            at = lambda v: np.interp(self.s, tr.s, v, period=tr.length).astype(np.float32)  # noqa: E731
            cols.update({"road_elevation": at(tr.elevation - np.min(tr.elevation)),
                         "road_banking": at(np.degrees(tr.banking)), "road_slope": at(np.degrees(tr.slope))})
        for run in self.runs:
            r, k = run.result, run.key
            x, y = racing_line(r)
            g = 1.0 / an.gravity(r)
            lt = an.load_transfer(r)
            cols.update({f"speed_{k}": self._at(r, an.speed(r) * 3.6),
                         f"steer_{k}": self._at(r, np.degrees(r["delta"])),
                         f"torque_{k}": self._at(r, wheel_torque(r) / 1000.0),
                         f"gx_{k}": self._at(r, lt.gamma_x / 1000.0), f"gy_{k}": self._at(r, lt.gamma_y / 1000.0),
                         f"x_{k}": self._at(r, x), f"y_{k}": self._at(r, y),
                         f"ay_{k}": self._at(r, r["ay"] * g), f"ax_{k}": self._at(r, r["ax"] * g)})
            for c in self.controls:
                if c in r.trajectory:
                    cols[f"{self._col(c)}_{k}"] = self._at(r, r[c])
                elif (p := static_counterpart(r, c)) is not None:
                    cols[f"{self._col(c)}_{k}"] = np.full(self.s.size, p.value, np.float32)
            for p in static_angles(r):
                cols[f"{self._col(p.name)}_{k}"] = np.full(self.s.size, p.value, np.float32)
            if self.base is not None and not run.baseline:
                d = an.delta(r, self.base.result, self.s)
                cols[f"dspeed_{k}"] = (d.dspeed * 3.6).astype(np.float32)
                cols[f"dtime_{k}"] = d.dtime.astype(np.float32)
        return cols

    @property
    def controls(self) -> list[str]:
        names: list[str] = []
        for run in self.runs:
            names += [c for c in device_controls(run.result) if c not in names]
        return names

    @staticmethod
    def _col(name: str) -> str:
        return "c_" + "".join(ch if ch.isalnum() else "_" for ch in name)

    # distance traces ------------------------------------------------------------------------------------
    def _trace_figure(self, ylabel: str, height: int = TRACE_HEIGHT):
        f = figure(height=height, sizing_mode="stretch_width", x_range=self.x_range, tools=TOOLS,
                   active_drag="xbox_zoom", y_axis_label=ylabel, min_border_left=90, min_border_right=20)
        f.add_tools(CrosshairTool(overlay=self.cursor_line))
        f.xaxis.visible = False
        f.vstrip(x0="a", x1="b", source=self.corner_spans, fill_color="#000000", fill_alpha=0.05, line_alpha=0,
                 level="underlay")
        f.vspan(x="s", source=self.sector_lines, line_color="#777777", line_dash="dotted")
        f.js_on_event("mousemove", self._cursor_callback)
        return f

    def _lines(self, f, quantity: str, unit: str, runs: Sequence[Run] | None = None, fmt: str = "0.00") -> None:
        """One line per run of column ``<quantity>_<key>``; a hover that lists every run's value."""
        drawn, tips = [], [("s", "@s{0.0} m")]
        for run in runs if runs is not None else self.runs:
            col = f"{quantity}_{run.key}"
            if col not in self.source.data:
                continue
            r = f.line("s", col, source=self.source, legend_label=run.legend, **run.style)
            drawn.append(r)
            tips.append((run.legend, f"@{col}{{{fmt}}} {unit}"))
            if run.baseline:
                self.baseline_renderers.append(r)
        if drawn:
            f.add_tools(HoverTool(renderers=[drawn[-1]], tooltips=tips, mode="vline", line_policy="nearest"))
            _legend(f)

    def traces(self):
        """The distance traces in one column: corners, speed, Δspeed and Δtime against the baseline,
        steering, wheel torque, every aero control (or the static wing angles), Γx and Γy."""
        figs = [self._corner_strip()]
        f = self._trace_figure("speed (km/h)")
        self._lines(f, "speed", "km/h", fmt="0.0")
        figs.append(f)
        if "road_elevation" in self.source.data:
            figs += self._road_figures()
        others = [r for r in self.runs if not r.baseline]
        if self.base is not None:
            for q, what, unit, fmt in (("dspeed", "speed", "km/h", "+0.00"), ("dtime", "time", "s", "+0.000")):
                names = ", ".join(r.name for r in others)
                f = self._trace_figure(delta_label(what, names if len(others) == 1 else "run", self.base.name, unit)
                                       .replace(": ", "\n"))
                f.add_layout(Span(location=0.0, dimension="width", line_color="#000000", line_width=0.8))
                self._lines(f, q, unit, others, fmt)
                figs.append(f)
        for q, ylabel, unit in (("steer", "steering δ (deg)", "deg"), ("torque", "wheel torque (kN m)", "kN m")):
            f = self._trace_figure(ylabel)
            self._lines(f, q, unit)
            figs.append(f)
        for c in self.controls:
            run = next(r for r in self.runs if c in r.result.trajectory)
            f = self._trace_figure(f"{readable(c)} ({run.result.trajectory[c].unit})")
            self._lines(f, self._col(c), run.result.trajectory[c].unit)
            figs.append(f)
        if not self.controls and (f := self._static_angle_figure()) is not None:
            figs.append(f)
        for q, ylabel in (("gx", "Γx, to the rear (kN)"), ("gy", "Γy, to the right (kN)")):
            f = self._trace_figure(ylabel)
            self._lines(f, q, "kN")
            figs.append(f)
        figs[-1].xaxis.visible = True
        figs[-1].xaxis.axis_label = "distance along the centre line s (m)"
        figs[-1].height += 40
        return gridplot([[f] for f in figs], toolbar_location="right", merge_tools=True, sizing_mode="stretch_width")

    def _road_figures(self) -> list:
        """Elevation (m) and banking and slope (deg) of a 3-D track, each a trace under the speed."""
        out = []
        for cols, ylabel, unit in ((("road_elevation", "elevation", "#6b4f2a"),), "elevation (m)", "m"), (
                (("road_banking", "banking (right edge lower +)", "#1b7837"),
                 ("road_slope", "slope (uphill +)", "#762a83")), "banking, slope (deg)", "deg"):
            f = self._trace_figure(ylabel, height=TRACE_HEIGHT * 2 // 3)
            drawn = [f.line("s", col, source=self.source, legend_label=name, line_color=colour, line_width=1.2)
                     for col, name, colour in cols]
            f.add_tools(HoverTool(renderers=drawn[-1:], mode="vline", line_policy="nearest",
                                  tooltips=[("s", "@s{0.0} m")] + [(name, f"@{col}{{0.0}} {unit}")
                                                                   for col, name, _ in cols]))
            _legend(f)
            out.append(f)
        return out

    def _corner_strip(self):
        f = figure(height=60, sizing_mode="stretch_width", x_range=self.x_range, y_range=(0, 1), tools=TOOLS,
                   active_drag="xbox_zoom", min_border_left=90, min_border_right=20,
                   title="corners (shaded) and sectors (dotted); drag to zoom, hover for values")
        f.add_tools(CrosshairTool(overlay=self.cursor_line))
        f.axis.visible = False
        f.grid.visible = False
        f.js_on_event("mousemove", self._cursor_callback)
        data = {"x": [c.apex % self.length for c in self.corners], "text": [str(c.number) for c in self.corners],
                "start": [c.start for c in self.corners], "end": [c.end % self.length for c in self.corners],
                "dir": [c.direction for c in self.corners]}
        src = ColumnDataSource(data)
        f.quad(left="a", right="b", bottom=0.05, top=0.95, source=self.corner_spans, fill_color="#000000",
               fill_alpha=0.08, line_alpha=0)
        r = f.text("x", 0.5, text="text", source=src, text_align="center", text_baseline="middle",
                   text_font_size="9pt")
        f.add_tools(HoverTool(renderers=[r], tooltips=[("corner", "@text (@dir)"), ("from", "@start{0} m"),
                                                       ("to", "@end{0} m")]))
        sectors = list(self.ref.track.sectors)
        f.vspan(x="s", source=self.sector_lines, line_color="#777777", line_dash="dotted")
        f.text(sectors, [0.08] * len(sectors), text=[f" S{i + 2}" for i in range(len(sectors))],
               text_font_size="7pt", text_color="#555555", text_baseline="bottom")
        return f

    def _static_angle_figure(self):
        """No active controls in any run: the static wing angles as constant lines, the y-axis over
        their bounds (one colour per parameter, the baseline's dashed); None without any."""
        names: list[str] = []
        lows, highs = [0.0], []
        for run in self.runs:
            for p in static_angles(run.result):
                names += [p.name] if p.name not in names else []
                lows.append(min(p.value, p.lower) if np.isfinite(p.lower) else p.value)
                highs.append(max(p.value, p.upper) if np.isfinite(p.upper) else p.value)
        if not names:
            return None
        f = self._trace_figure("static wing angle (deg)")
        f.title.text = "no active aero controls: static angles (axis over their bounds)"
        tips, lines = [("s", "@s{0.0} m")], []
        for i, name in enumerate(names):
            colour = Category10_10[(i + 2) % 10]
            for run in self.runs:
                col = f"{self._col(name)}_{run.key}"
                if col not in self.source.data:
                    continue
                r = f.line("s", col, source=self.source, legend_label=f"{readable(name)}, {run.legend}",
                           **{**run.style, "line_color": colour})
                tips.append((f"{readable(name)}, {run.legend}", f"@{col}{{0.000}} deg"))
                lines.append(r)
                if run.baseline:
                    self.baseline_renderers.append(r)
        if highs:
            pad = 0.05 * ((max(highs) - min(lows)) or 1.0)
            f.y_range = Range1d(min(lows) - pad, max(highs) + pad)
        f.add_tools(HoverTool(renderers=[lines[-1]], tooltips=tips, mode="vline"))
        _legend(f)
        return f

    @property
    def _cursor_callback(self) -> CustomJS:
        if not hasattr(self, "_cb"):
            keys = [r.key for r in self.runs]
            self._cb = CustomJS(args={"grid": self.source, "keys": keys,
                                      "maps": [self.map_cursors[k] for k in keys],
                                      "ggs": [self.gg_cursors[k] for k in keys]}, code=_CURSOR_JS)
        return self._cb

    # track map and GG diagram -----------------------------------------------------------------------
    def track_map(self):
        """The racing line of the first result coloured by its speed (hover: distance and speed), the
        others and the baseline as lines, the track edges, corner numbers and sector lines, and the
        cursor's distance as one dot per run."""
        tr = self.ref.track
        f = figure(width=460, height=440, match_aspect=True, tools="pan,wheel_zoom,box_zoom,reset,save",
                   title="racing line (hover the traces: the dots follow)",
                   x_axis_label="x (m)", y_axis_label="y (m)")
        nx, ny = -np.sin(tr.heading), np.cos(tr.heading)
        for sign, w in ((1.0, tr.width_left), (-1.0, tr.width_right)):
            f.line(np.append(tr.x + sign * w * nx, tr.x[0] + sign * w[0] * nx[0]),
                   np.append(tr.y + sign * w * ny, tr.y[0] + sign * w[0] * ny[0]), line_color="#999999",
                   line_width=0.8)
        main = next(r for r in self.runs if not r.baseline)
        for run in self.runs:
            if run is main:
                continue
            r = f.line(f"x_{run.key}", f"y_{run.key}", source=self.source, legend_label=run.legend,
                       **{**run.style, "line_width": 1.0})
            if run.baseline:
                self.baseline_renderers.append(r)
        v = self.source.data[f"speed_{main.key}"]
        mapper = LinearColorMapper(palette=Turbo256, low=float(v.min()), high=float(v.max()))
        dots = f.scatter(f"x_{main.key}", f"y_{main.key}", source=self.source, size=4, line_alpha=0,
                         fill_color={"field": f"speed_{main.key}", "transform": mapper},
                         legend_label=f"{main.name} (colour: speed)")
        f.add_tools(HoverTool(renderers=[dots], tooltips=[("s", "@s{0.0} m"),
                                                          *[(run.legend, f"@speed_{run.key}{{0.0}} km/h")
                                                            for run in self.runs]]))
        f.add_layout(ColorBar(color_mapper=mapper, title=f"speed of {main.name} (km/h)", width=10), "right")
        span = max(np.ptp(tr.x), np.ptp(tr.y))
        idx = np.arange(tr.s.size)

        def at(s):
            return int(round(np.interp(s % self.length, tr.s, idx))) % tr.s.size

        js = [at(c.apex) for c in self.corners]
        off = np.array([(-1.0 if c.direction == "left" else 1.0) * 0.04 * span for c in self.corners])
        f.text(tr.x[js] + off * nx[js], tr.y[js] + off * ny[js], text=[str(c.number) for c in self.corners],
               text_align="center", text_baseline="middle", text_font_size="9pt", text_font_style="bold")
        js = [at(b) for b in (0.0, *tr.sectors)]
        w = 2.5 * np.maximum(tr.width_left[js], tr.width_right[js])
        f.multi_line([[x - a * u, x + a * u] for x, a, u in zip(tr.x[js], w, nx[js])],
                     [[y - a * u, y + a * u] for y, a, u in zip(tr.y[js], w, ny[js])], line_color="#000000",
                     line_width=2.5)
        f.text(tr.x[js] + 0.03 * span * nx[js], tr.y[js] + 0.03 * span * ny[js],
               text=["start / S1"] + [f"S{i + 2}" for i in range(len(tr.sectors))], text_font_size="8pt",
               text_align="center")
        for run in self.runs:
            r = f.scatter("x", "y", source=self.map_cursors[run.key], size=11, fill_color=run.colour,
                          line_color="#000000", line_width=1.5)
            if run.baseline:
                self.baseline_renderers.append(r)
        _legend(f, below=True)
        return f

    def gg(self, bins: int = 72):
        """GG points and envelope of every run (sectors without points left out of the envelope and
        drawn dotted), hover: distance and accelerations; the cursor's distance as one dot per run."""
        f = figure(width=460, height=440, match_aspect=True, tools="pan,wheel_zoom,box_zoom,reset,save",
                   title="GG diagram (envelope areas in the legend)",
                   x_axis_label="lateral acceleration a_y (g, left +)",
                   y_axis_label="longitudinal acceleration a_x (g, forward +)")
        f.add_layout(Span(location=0.0, dimension="width", line_color="#000000", line_width=0.6))
        f.add_layout(Span(location=0.0, dimension="height", line_color="#000000", line_width=0.6))
        for run in self.runs:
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
            rs.append(f.scatter("x", "y", source=self.gg_cursors[run.key], size=11, fill_color=run.colour,
                                line_color="#000000", line_width=1.5))
            if run.baseline:
                self.baseline_renderers.extend(rs)
        _legend(f, below=True)
        return f


def _legend(f, below: bool = False) -> None:
    """A small legend whose entries hide their line when clicked: in one row at the top left of a
    trace, or in a column below a map-like figure (where it would hide the drawing)."""
    leg = f.legend[0]
    leg.click_policy = "hide"
    leg.label_text_font_size = "8pt"
    leg.glyph_height = leg.glyph_width = 12
    leg.spacing = 0
    leg.padding = 4
    leg.background_fill_alpha = 0.7
    if below:
        f.center.remove(leg)
        f.add_layout(leg, "below")
    else:
        leg.orientation = "horizontal"
        leg.spacing = 10
        leg.location = "top_left"


def aero_elements(result: Result):
    """Fig. 7: each aero-map element's increments over its range (None without an aero map)."""
    amap = aero_map(result)
    if amap is None or not amap.elements:
        return None
    figs = []
    for e in amap.elements.values():
        angle, curves = element_curves(e)
        f = figure(width=420, height=300, title=element_title(e), tools="pan,wheel_zoom,box_zoom,reset,save",
                   x_axis_label=f"angle ({e.unit})", y_axis_label="coefficient increment (-)")
        src = ColumnDataSource({"angle": angle, **curves})
        for comp in curves:
            f.line("angle", comp, source=src, line_color=Category10_10[COMPONENTS.index(comp) % 10], line_width=1.8,
                   legend_label=f"Δ{comp}")
        f.add_tools(HoverTool(tooltips=[("angle", f"@angle{{0.0}} {e.unit}"),
                                        *[(f"Δ{c}", f"@{c}{{0.0000}}") for c in curves]], mode="vline",
                              renderers=[f.renderers[-1]]))
        _legend(f)
        figs.append(f)
    return gridplot(figs, ncols=2, toolbar_location="right", merge_tools=True)


def aero_combined(result: Result):
    """Fig. 8: downforce coefficient, rear share of downforce and drag over symmetric front and rear
    wing angles (None when the map has no front and rear wings); hover reads the value."""
    amap = aero_map(result)
    cm = combined_map(amap) if amap is not None else None
    if cm is None:
        return None
    figs = []
    for data, name in ((cm.CDF, "downforce coefficient -C_L (-)"), (cm.balance, "rear share of downforce (-)"),
                       (cm.CD, "drag coefficient C_D (-)")):
        f0, f1, r0, r1 = cm.front[0], cm.front[-1], cm.rear[0], cm.rear[-1]
        f = figure(width=380, height=340, title=name, x_range=(f0, f1), y_range=(r0, r1),
                   tools="pan,wheel_zoom,box_zoom,reset,save",
                   x_axis_label=f"front wing angle ({'+'.join(cm.front_names)}, deg)",
                   y_axis_label=f"rear wing angle ({'+'.join(cm.rear_names)}, deg)")
        mapper = LinearColorMapper(palette=Viridis256, low=float(np.min(data)), high=float(np.max(data)))
        img = f.image(image=[np.asarray(data, float)], x=f0, y=r0, dw=f1 - f0, dh=r1 - r0, color_mapper=mapper)
        f.add_layout(ColorBar(color_mapper=mapper, width=10), "right")
        f.add_tools(HoverTool(renderers=[img], tooltips=[("front", "$x{0.0} deg"), ("rear", "$y{0.0} deg"),
                                                         ("value", "@image{0.0000}")]))
        figs.append(f)
    return gridplot([figs], toolbar_location="right", merge_tools=True)


def report_models(runs: list[Run], skipped: list[str] | None = None) -> dict:
    """The report's Bokeh models by name: ``traces``, ``track_map``, ``gg``, ``aero_elements`` and
    ``aero_combined`` (left out when the result has no aero map, or with the reason appended to
    ``skipped`` when its file cannot be read here), and ``baseline_toggle`` when there is a baseline."""
    fig = _Figures(runs)
    models = {"traces": fig.traces(), "track_map": fig.track_map(), "gg": fig.gg()}
    main = next(r for r in runs if not r.baseline).result
    for name, fn in (("aero_elements", aero_elements), ("aero_combined", aero_combined)):
        if (m := unless_unreadable(name, lambda: fn(main), skipped)) is not None:  # noqa: B023 (called at once)
            models[name] = m
    if fig.base is not None:
        toggle = Checkbox(label=f"show the baseline ({fig.base.name})", active=True)
        for r in fig.baseline_renderers:
            r.tags = [*r.tags, "baseline"]
            toggle.js_link("active", r, "visible")
        models["baseline_toggle"] = toggle
    for name, m in models.items():
        m.name = name
    return models
