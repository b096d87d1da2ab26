"""The data the interactive figures share: each run as drawn (name, colour, baseline or not), every
run interpolated onto one distance grid in one Bokeh data source, the sources of the cursor on the
track map and in the GG diagram, and the legend every figure uses."""

from __future__ import annotations

from collections.abc import Sequence

import attrs
import numpy as np
from bokeh.models import ColumnDataSource, CustomJS, Range1d, Span
from bokeh.palettes import Category10_10

from aerokit import analysis as an
from aerokit.analysis.integrals import shown_state, states
from aerokit.analysis.traces import device_controls, racing_line, static_angles, static_counterpart, wheel_torque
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


class ReportData:
    """What the figures of one report share: every run over one distance grid (one Bokeh data
    source), the distance range, the cursor's sources on the map and in the GG diagram, the corners
    and sectors, and the renderers the baseline check box switches."""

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
                    cols[f"{self.column(c)}_{k}"] = self._at(r, r[c])
                elif (p := static_counterpart(r, c)) is not None:
                    cols[f"{self.column(c)}_{k}"] = np.full(self.s.size, p.value, np.float32)
            for p in static_angles(r):
                cols[f"{self.column(p.name)}_{k}"] = np.full(self.s.size, p.value, np.float32)
            for x in states(r):
                shown = shown_state(x)
                cols[f"{self.column(x['name'])}_{k}"] = self._at(r, np.asarray(r[x["name"]], float) * shown.scale)
            if self.base is not None and not run.baseline:
                d = an.delta(r, self.base.result, self.s)
                cols[f"dspeed_{k}"] = (d.dspeed * 3.6).astype(np.float32)
                cols[f"dtime_{k}"] = d.dtime.astype(np.float32)
        return cols

    @property
    def controls(self) -> list[str]:
        """The names of the aero controls of any run, in order of appearance."""
        names: list[str] = []
        for run in self.runs:
            names += [c for c in device_controls(run.result) if c not in names]
        return names

    @property
    def states(self) -> list[dict]:
        """The records of the component states of any run (the first run's of each), in order of appearance."""
        out: dict[str, dict] = {}
        for run in self.runs:
            for x in states(run.result):
                out.setdefault(x["name"], x)
        return list(out.values())

    @staticmethod
    def column(name: str) -> str:
        """The data-source column prefix of a control or parameter name."""
        return "c_" + "".join(ch if ch.isalnum() else "_" for ch in name)

    @property
    def cursor_callback(self) -> CustomJS:
        """The callback (one, shared) that marks the cursor's distance on the map and in the GG diagram."""
        if not hasattr(self, "_cb"):
            keys = [r.key for r in self.runs]
            self._cb = CustomJS(args={"grid": self.source, "keys": keys,
                                      "maps": [self.map_cursors[k] for k in keys],
                                      "ggs": [self.gg_cursors[k] for k in keys]}, code=_CURSOR_JS)
        return self._cb


def legend(f, below: bool = False) -> None:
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


