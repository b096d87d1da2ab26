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

from bokeh.models import Checkbox

from aerokit.analysis.traces import unless_unreadable

from .interactive_aero import aero_combined, aero_elements
from .interactive_data import ReportData, Run, runs_of
from .interactive_maps import gg, track_map
from .interactive_traces import traces

__all__ = ["ReportData", "Run", "report_models", "runs_of"]


def report_models(runs: list[Run], skipped: list[str] | None = None) -> dict:
    """The report's Bokeh models by name: ``traces``, ``track_map``, ``gg``, ``aero_elements`` and
    ``aero_combined`` (left out when the result has no aero map, or with the reason appended to
    ``skipped`` when its file cannot be read here), and ``baseline_toggle`` when there is a baseline."""
    data = ReportData(runs)
    models = {"traces": traces(data), "track_map": track_map(data), "gg": gg(data)}
    main = next(r for r in runs if not r.baseline).result
    for name, fn in (("aero_elements", aero_elements), ("aero_combined", aero_combined)):
        if (m := unless_unreadable(name, lambda: fn(main), skipped)) is not None:  # noqa: B023 (called at once)
            models[name] = m
    if data.base is not None:
        toggle = Checkbox(label=f"show the baseline ({data.base.name})", active=True)
        for r in data.baseline_renderers:
            r.tags = [*r.tags, "baseline"]
            toggle.js_link("active", r, "visible")
        models["baseline_toggle"] = toggle
    for name, m in models.items():
        m.name = name
    return models
