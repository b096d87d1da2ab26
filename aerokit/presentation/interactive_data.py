"""The data the interactive figures share: each run as drawn (name, colour of its own, baseline or
not), every channel of every run interpolated onto one distance grid in one Bokeh data source
(float32 columns ``<channel>_<run>``), the channels' catalogue, the sources of the cursor on the
track map and in the GG diagram, and the legend every figure uses."""

from __future__ import annotations

from collections.abc import Sequence

import attrs
import numpy as np
from bokeh.models import ColumnDataSource, Range1d, Span
from bokeh.palettes import Category10_10, Turbo256

from aerokit import analysis as an
from aerokit.analysis.traces import device_controls, racing_line
from aerokit.core.results.record import Result

from .interactive_channels import Channel, catalogue, column_key, ordered_groups
from .safetext import escape_html

BASE_COLOUR = "#333333"
#: the runs' colours: Category10 without its grey (the baseline's is darker still), then Turbo256
#: steps for more runs than that, so that no two runs share a colour
RUN_COLOURS = tuple(c for c in Category10_10 if c != "#7f7f7f")
TOOLS = "xpan,xwheel_zoom,xbox_zoom,reset,save"
TRACE_HEIGHT = 150


def run_colours(n: int) -> list[str]:
    """``n`` distinct colours, none the baseline's."""
    if n <= len(RUN_COLOURS):
        return list(RUN_COLOURS[:n])
    extra = n - len(RUN_COLOURS)
    steps = np.linspace(20, 235, extra + 2)[1:-1].round().astype(int)
    out = list(RUN_COLOURS) + [Turbo256[i] for i in steps]
    for i, c in enumerate(out):  # Turbo256 holds no colour of Category10, but be sure
        while c in out[:i] or c == BASE_COLOUR:
            c = f"#{(int(c[1:], 16) + 0x010101) % 0xFFFFFF:06x}"
        out[i] = c
    return out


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
        return {"line_color": self.colour, "line_width": 1.3 if self.baseline else 1.6,
                "line_dash": "dashed" if self.baseline else "solid"}

    @property
    def legend(self) -> str:
        return f"{self.name} (baseline)" if self.baseline else self.name

    @property
    def tag(self) -> str:
        """The tag of every renderer of this run (its visibility toggle finds them by it)."""
        return f"run:{self.key}"


def runs_of(results: Sequence[tuple[str, Result]], baseline: tuple[str, Result] | None) -> list[Run]:
    """The baseline (if any) first, then each result in a colour of its own."""
    out = [Run("b", baseline[0], baseline[1], BASE_COLOUR, True)] if baseline else []
    out += [Run(f"r{i}", n, r, c) for i, ((n, r), c) in enumerate(zip(results, run_colours(len(results))))]
    return out


class ReportData:
    """What the figures of one report share: every channel of every run over one distance grid (one
    Bokeh data source), the channels (the union over the runs, in order), the distance range, the
    cursor's sources on the map and in the GG diagram, the corners and sectors."""

    def __init__(self, runs: list[Run]):
        self.runs = runs
        self.base = next((r for r in runs if r.baseline), None)
        self.ref = runs[0].result
        self.length = self.ref.track.length
        self.corners = an.detect_corners(self.ref)
        self.s = np.asarray(self.ref.s, float)
        self.x_range = Range1d(0.0, self.length, bounds=(0.0, self.length), name="distance")
        self.cursor_line = Span(dimension="height", line_color="#000000", line_alpha=0.5, line_width=1)
        self.channels: dict[str, Channel] = {}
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
        cols = {"s": self.s.astype(np.float32), "_nan": np.full(self.s.size, np.nan, np.float32)}
        if self.base is not None:
            others = [r for r in self.runs if not r.baseline]
            who = others[0].name if len(others) == 1 else "run"
            for key, what, unit, digits in (("delta_time", "time", "s", 3), ("delta_speed", "speed", "km/h", 2)):
                self.channels[key] = Channel(key=key, label=f"Δ{what}: {who} − {self.base.name}",
                                             name=f"Δ{what}", unit=unit, group="differences", digits=digits,
                                             delta=True, description=f"run − baseline ({self.base.name})")
        for run in self.runs:
            r, k = run.result, run.key
            for ch, values in catalogue(r):
                self.channels.setdefault(ch.key, ch)
                cols[f"{ch.key}_{k}"] = self._at(r, values)
            x, y = racing_line(r)
            g = 1.0 / an.gravity(r)
            cols.update({f"x_{k}": self._at(r, x), f"y_{k}": self._at(r, y),
                         f"ay_{k}": self._at(r, r["ay"] * g), f"ax_{k}": self._at(r, r["ax"] * g)})
            if self.base is not None and not run.baseline:
                d = an.delta(r, self.base.result, self.s)
                cols[f"delta_speed_{k}"] = (d.dspeed * 3.6).astype(np.float32)
                cols[f"delta_time_{k}"] = d.dtime.astype(np.float32)
        return cols

    def has(self, key: str, run: Run) -> bool:
        return f"{key}_{run.key}" in self.source.data

    @property
    def groups(self) -> list[str]:
        """The channels' groups, in the picker's order."""
        return ordered_groups(list(dict.fromkeys(c.group for c in self.channels.values())))

    def default_stack(self, limit: int) -> list[str]:
        """The channels first shown: speed, Δtime (with a baseline), the driver's controls (steering,
        drive and brake torques), every device's controls and every component state."""
        want = ["speed", "delta_time" if self.base is not None else ""]
        for run in self.runs:
            r = run.result
            controls = r.groups.get("controls", ())
            devices = device_controls(r)
            want += [column_key(c) for c in controls if c not in devices]
            want += [column_key(c) for c in devices]
            want += [column_key(x["name"]) for x in r.component_states]
        if not any(column_key(c) in want for run in self.runs for c in device_controls(run.result)):
            want += [k for k, c in self.channels.items() if k.startswith("par_") and c.unit == "deg"]
        return [k for k in dict.fromkeys(want) if k in self.channels][:limit]

    def script_args(self) -> dict:
        """What every callback of the page gets: the data, the runs' keys and the channels' labels."""
        return {"src": self.source, "runs": [r.key for r in self.runs],
                "names": [escape_html(r.legend) for r in self.runs], "colours": [r.colour for r in self.runs],
                "meta": {k: {**c.meta, "html": escape_html(c.axis)} for k, c in self.channels.items()}}


def legend(f, where: str = "right") -> None:
    """A small legend outside the data whose entries hide their line when clicked: to the right of
    a trace, or below a map-like figure."""
    leg = f.legend[0]
    leg.click_policy = "hide"
    leg.label_text_font_size = "8pt"
    leg.glyph_height = leg.glyph_width = 12
    leg.spacing = 0
    leg.padding = 4
    leg.margin = 4
    leg.border_line_alpha = 0
    f.center.remove(leg)
    f.add_layout(leg, where)
