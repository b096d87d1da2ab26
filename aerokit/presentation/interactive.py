"""The interactive figures of the HTML report, drawn with Bokeh (imported only when a report is written).

A lap-analysis view of any number of runs, each in a colour of its own: a stack of traces over
one distance axis, of channels the reader picks from every channel the results hold
(:mod:`.interactive_picker`); zooming or panning one trace zooms or pans them all and fits each
trace's y range to what is shown; one crosshair runs through all of them, and the read-out lists
every shown channel's value of every run there. The same distance is marked on the track map,
coloured by any channel (Δtime and Δspeed against the baseline among them), and in the GG
diagram. One tick box per run shows or hides it everywhere. The page's scripts are a few small
Bokeh ``CustomJS`` callbacks; everything else is Bokeh's own.

All runs are drawn over the distance points of the first run given (the baseline of a report), each
interpolated there as :func:`aerokit.analysis.delta` does, so the values under the cursor are
compared at the same point of the centre line. Differences are run minus baseline
(:mod:`aerokit.core.results.sign`).
"""

from __future__ import annotations

from bokeh.layouts import column

from aerokit.analysis.traces import unless_unreadable

from .interactive_aero import aero_combined, aero_elements
from .interactive_data import ReportData, Run, runs_of
from .interactive_laws import law_figures
from .interactive_maps import gg, track_map
from .interactive_picker import connect_toggles, picker, run_toggles
from .interactive_traces import MAX_SLOTS, Stack

__all__ = ["ReportData", "Run", "report_models", "runs_of"]


def report_models(runs: list[Run], skipped: list[str] | None = None) -> dict:
    """The report's Bokeh models by name: ``run_toggles``, ``channel_picker``, ``traces`` (the
    stack), ``readout``, ``map_controls``, ``track_map``, ``gg``, ``laws`` (when a run has a
    control law), and ``aero_elements`` and
    ``aero_combined`` (left out when the result has no aero map, or with the reason appended to
    ``skipped`` when its file cannot be read here)."""
    data = ReportData(runs)
    picked = data.default_stack(MAX_SLOTS)
    stack = Stack(data, picked)
    traces = stack.layout()
    toggles = run_toggles(data)
    box, tabs = picker(data, stack, picked, toggles)
    stack.connect(box, toggles)
    the_map, map_controls = track_map(data)
    the_gg = gg(data)
    connect_toggles(data, stack, box, toggles, [the_map, the_gg])
    models = {"run_toggles": toggles, "channel_picker": column(box, tabs, sizing_mode="stretch_width"),
              "traces": traces, "readout": stack.readout, "map_controls": map_controls, "track_map": the_map,
              "gg": the_gg}
    main = next(r for r in runs if not r.baseline).result
    if (m := law_figures(runs)) is not None:
        models["laws"] = m
    for name, fn in (("aero_elements", aero_elements), ("aero_combined", aero_combined)):
        if (m := unless_unreadable(name, lambda: fn(main), skipped)) is not None:  # noqa: B023 (called at once)
            models[name] = m
    for name, m in models.items():
        m.name = name
    return models
