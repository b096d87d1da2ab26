"""One self-contained, interactive HTML report of one or more results: tables of the study's
style (lap and sector times, setup), the design parameters with their lap-time sensitivities, the
physics checks, the corner and GG analysis, solver figures, the resolved configurations, and
interactive figures (:mod:`aerokit.presentation.interactive`, Bokeh).

The file references nothing outside itself: Bokeh's JavaScript and style sheets are written into
it (``bokeh.resources.INLINE``), there are no fonts, images or scripts from the network, so it
opens offline and can be mailed. Every difference is run minus baseline (:mod:`aerokit.core.results.sign`).
It is written atomically and never replaces an existing file unless asked.
"""

from __future__ import annotations

from collections.abc import Sequence
from datetime import datetime, timezone
from pathlib import Path

from aerokit.core.contract.errors import MissingPart
from aerokit.core.results.atomic import write_text
from aerokit.core.results.compare import comparison
from aerokit.core.results.record import Result
from aerokit.core.results.sign import TIME_NOTE

from . import analysis_tables, lap_tables, run_tables
from .render import to_html
from .safetext import escape_html as escape


class ReportUnavailable(MissingPart):
    """The optional part that writes the report (Bokeh) is not installed (exit 2, as every missing part)."""


def require_bokeh() -> None:
    """Raise :class:`ReportUnavailable`, saying how to install it, when Bokeh cannot be imported."""
    try:
        import bokeh  # noqa: F401
    except ImportError as exc:
        raise ReportUnavailable(f"the HTML report needs Bokeh, an optional part of aerokit ({exc}): "
                                "pip install 'aerokit[report]'") from None


_CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 2em auto; max-width: 1500px;
       color: #222; line-height: 1.4; padding: 0 1em; }
h1 { font-size: 1.6em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: .2em; margin-top: 2em; }
table { border-collapse: collapse; margin: .8em 0; font-size: .9em; }
th, td { border: 1px solid #ccc; padding: .25em .6em; text-align: right; }
th { background: #f2f2f2; } td.l, th.l { text-align: left; }
.bad { color: #b00; font-weight: bold; } .neg { color: #06c; } .pos, .warn { color: #c40; } .ok { color: #070; }
.strong { font-weight: bold; }
figcaption { font-size: .9em; color: #555; } .note { color: #555; font-size: .9em; }
.linked { display: grid; grid-template-columns: 470px minmax(0, 1fr); gap: 1em; align-items: start; }
.linked .side { position: sticky; top: .5em; }
.figure { margin: 1.2em 0; } .figure > .bk-root, .figure > div { max-width: 100%; }
pre.config { background: #f7f7f7; border: 1px solid #ddd; padding: .6em; font-size: .8em; overflow-x: auto; }
ul.checks { margin: .2em 0 .8em 0; font-size: .9em; }
"""


def _check_notes(runs: Sequence[tuple[str, Result]]) -> str:
    """Under the checks table, what makes each run not valid and its warnings, as lists."""
    from aerokit.core.results.checks import Checks

    out = []
    for name, r in runs:
        if not r.checks:
            continue
        items = [f'<li class="bad">{escape(x)}</li>' for x in r.invalid_reason.split("; ") if x]
        items += [f"<li>{escape(w)}</li>" for w in Checks.from_dict(r.checks).warnings()]
        if items:
            out.append(f"<p><b>{escape(name)}</b>:</p><ul class=\"checks\">{''.join(items)}</ul>")
    return "".join(out)


def _component_section(runs: Sequence[tuple[str, Result]]) -> str:
    """The lap summaries the components declared and their states, or nothing when no run has any."""
    out = []
    if (table := run_tables.summaries(runs)) is not None:
        out += ["<h2>Lap summaries</h2><p class=\"note\">Figures of the lap the components declare "
                "(<code>Component.summaries()</code>) and, for every integrated output and state they do not "
                "name, its net integral, start, end and extremes.</p>", to_html(table)]
    if (table := run_tables.states(runs)) is not None:
        out += ["<h2>Component states</h2><p class=\"note\">States the components add to the chassis's: "
                "periodic ones close over the lap; free ones start at a value and end within their end bounds "
                "(an energy budget), set by the key named.</p>", to_html(table)]
    return "".join(out)


def _additivity(runs: Sequence[tuple[str, Result]]) -> list[str]:
    """Whether the gains add up, when some run is the union of others (aerokit.analysis.additivity)."""
    from aerokit.analysis.additivity import additivity

    rows = additivity(runs)
    return ["<h2>Do the gains add up?</h2>", to_html(lap_tables.additivity(rows))] if rows else []


def _law_section(runs: Sequence[tuple[str, Result]], base: tuple[str, Result] | None) -> str:
    """The control laws of every run with, where the report holds the baseline (the static car)
    and the open loop (a run with the same controls and no law), the share of its gain each law
    keeps; nothing when no run has a law."""
    from aerokit.analysis.law_share import law_share, open_loop_of

    table = run_tables.laws(runs)
    if table is None:
        return ""
    out = ["<h2>Control laws</h2><p class='note'>Each law is met at the first collocation point of every "
           "interval; between those points the control keeps its own interpolation, bounds and rate limits, and "
           "the gap columns say how far it strays from the law's command over the lap. The figures draw each law "
           "over the one or two signals that move it most (the others at their lap medians), with the lap's "
           "points.</p>", to_html(table)]
    shares, missing = [], []
    for name, r in runs:
        if not r.laws:
            continue
        found = open_loop_of(r, [x for x in runs if x is not base])
        if base is None or base[1] is r or found is None:
            missing.append(name)
            continue
        try:
            shares.append((f"{name} (open loop {found[0]}, static {base[0]})", law_share(r, base[1], found[1])))
        except ValueError as exc:
            missing.append(f"{name} ({exc})")
    if shares:
        out.append(to_html(run_tables.law_shares(shares)))
    if missing:
        out.append("<p class='note'>No share of the open-loop gain for " + escape(", ".join(missing)) + ": it needs "
                   "the static car as the baseline and, among the runs, the same devices as free schedules "
                   "(<code>aerokit report C1.h5 OPEN.h5 LAW.h5</code>).</p>")
    return "".join(out)


def _value_sensitivity_section(runs: Sequence[tuple[str, Result]]) -> str:
    """The sensitivities to config values of every run, or a note on how to ask for them."""
    table = analysis_tables.value_sensitivities(runs)
    if table.rows:
        return to_html(table)
    return ('<p class="note">None asked for (<code>aerokit run CONFIG --sensitivity KEY</code> or '
            '<code>[sensitivities] values</code> in the config).</p>')


def _corner_section(deltas: dict) -> str:
    """The corner table with the time against the baseline per corner, then per class of corner."""
    html = to_html(analysis_tables.corners(deltas["corners"], deltas))
    return html + (to_html(analysis_tables.corner_classes(deltas)) if deltas["by_class"] else "")


def _config_section(runs: Sequence[tuple[str, Result]]) -> str:
    out = []
    for name, r in runs:
        out.append(f"<details><summary><b>{escape(name)}</b>: {escape(r.config_source or 'no file')} "
                   f"({escape(r.command or 'aerokit')}, aerokit {escape(r.aerokit_version)}, {escape(r.created_utc)})"
                   f"</summary><pre class=\"config\">{escape(r.config_text)}</pre></details>")
    return "".join(out)


_TEMPLATE = """
{% from macros import embed %}
{% macro figure(name, heading="") %}{% for r in roots if r.name == name %}{{ heading }}
<div class="figure" id="fig-{{ name }}">{{ embed(r) }}</div>{% endfor %}{% endmacro %}
{% block preamble %}<style>{{ css }}</style>{% endblock %}
{% block resources %}{{ bokeh_css }}{{ bokeh_js }}{% endblock %}
{% block contents %}
{{ head }}
<h2>Figures</h2>
<p class="note">{{ figure_note }}</p>
{{ figure("run_toggles") }}
{{ figure("channel_picker") }}
<div class="linked">
<div class="side">{{ figure("readout") }}{{ figure("map_controls") }}{{ figure("track_map") }}{{ figure("gg") }}</div>
<div>{{ figure("traces") }}</div>
</div>
{{ middle }}
{{ laws }}
{{ figure("laws") }}
{{ figure("aero_elements", "<h2>" ~ captions.aero_elements ~ "</h2>") }}
{{ figure("aero_combined", "<h2>" ~ captions.aero_combined ~ "</h2>") }}
{{ tail }}
{% endblock %}
"""


def build_report(results: Sequence[tuple[str, Result]], baseline: tuple[str, Result] | None = None, *,
                 title: str | None = None) -> str:
    """The report as one HTML string. ``results`` are (label, Result) pairs; the tables compare
    ``baseline`` (if given, else the first of several results) with the others, and the figures
    draw every run against it. Raises :class:`ReportUnavailable` without Bokeh."""
    require_bokeh()
    from bokeh.document import Document
    from bokeh.embed import file_html
    from bokeh.resources import INLINE

    from aerokit import __version__
    from aerokit.analysis.parameters import BOUND_TOLERANCE
    from .interactive import report_models, runs_of
    from .console import analysis_comparison

    runs = ([baseline] if baseline is not None else []) + list(results)
    base = runs[0] if len(runs) > 1 else None
    data = comparison(runs)
    ana = analysis_comparison(runs)
    track = runs[0][1].track
    now = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    title = title or f"aerokit report: {', '.join(n for n, _ in runs)}" + (
        "" if [n for n, _ in runs] == [track.name] else f" on {track.name}")
    skipped: list[str] = []
    models = report_models(runs_of(runs[1:] if base else runs, base), skipped)
    head = "\n".join([
        f"<h1>{escape(title)}</h1>",
        f"<p class=\"note\">Written {now} by aerokit {escape(__version__)}. Track {escape(track.name)} "
        f"({track.length:.0f} m). " + (f"Baseline of all differences: <b>{escape(base[0])}</b>; every Δ is "
                                       f"{escape(TIME_NOTE)}." if base else "") + "</p>",
        "<h2>Lap and sector times</h2>", to_html(lap_tables.lap_times(data)),
        "<h2>Optimised setup</h2>", to_html(lap_tables.setup(data)),
        "<p class=\"note\">–: the run has no such setting, or an active system sets it over the lap (its control "
        "is a channel).</p>", *_additivity(runs)])
    middle = "\n".join([
        "<h2>Design parameters and their lap-time sensitivities</h2>",
        "<p class=\"note\">d lap / d value from the bound multipliers at the optimum, no re-solve: for a fixed "
        "parameter the effect of changing it, for an optimised one at a bound the effect of moving that bound "
        f"(at a bound: within {BOUND_TOLERANCE:g} of the range), zero for an optimised one inside its bounds.</p>",
        to_html(analysis_tables.parameters(runs)),
        "<h2>Sensitivities to config values</h2>", _value_sensitivity_section(runs),
        "<h2>Physics checks</h2>", to_html(run_tables.checks(runs)), _check_notes(runs),
        _component_section(runs),
        "<h2>GG envelope</h2>",
        "<p class=\"note\">Polar-binned outer envelope (72 sectors of 5°; a sector without points is not "
        "measured and not in the area); limits are envelope radii: pure within ±10° of an axis, combined over "
        "20–70° from the axes (see docs/analysis.md). Changes are against the first row.</p>", to_html(analysis_tables.gg_envelopes(ana["gg"])),
        "<h2>Corners</h2>",
        "<p class=\"note\">Corners from the curvature of the centre line; classes by the 33rd and 66th "
        "percentiles of the mean cornering speed" + (f" of {escape(base[0])}" if base else "")
        + ". Δt: time over the braking, corner and exit segment (half-way between corners), "
        f"{escape(TIME_NOTE)}.</p>", _corner_section(ana["corners"]),
        "<h2>Solver</h2>", to_html(run_tables.solver(runs)),
        *[f"<p class=\"note\">Not drawn: {escape(s)}</p>" for s in skipped]])
    tail = "<h2>Resolved configurations</h2>" + _config_section(runs)
    note = ("Pick the channels to stack in the box (type to find one) or tick them in the tabs below it: a channel "
            "ticked is added at the bottom of the stack, unticked it is dropped. Drag across a trace to zoom into that "
            "stretch of the lap (all traces follow, each y axis fits what is shown), use the toolbar to pan or "
            "wheel-zoom, double-click or ↻ to reset. Hovering a trace lists every shown channel's value of every run "
            "at that distance beside the track map and marks it on the map and in the GG diagram; the map is "
            "coloured by the channel chosen above it" + (", Δtime and Δspeed against the baseline among them"
                                                          if base else "")
            + ". The tick box of a run shows or hides it everywhere; clicking a legend entry hides that line.")
    # one document whose roots are added at once: Bokeh re-walks every model of a document each
    # time a root is added outside a freeze, which made most of a report's time
    doc = Document()
    with doc.models.freeze():
        for m in models.values():
            doc.add_root(m)
    return file_html(doc, INLINE, title, template=_TEMPLATE,
                     template_variables={"css": _CSS, "head": head, "middle": middle, "tail": tail,
                                         "laws": _law_section(runs, base),
                                         "figure_note": escape(note), "captions": _CAPTIONS})


_CAPTIONS = {
    "aero_elements": "Aero map: each element over its range (cf. Fig. 7)",
    "aero_combined": "Aero map: symmetric front and rear wing actuation (cf. Fig. 8)",
}


def write_report(html: str, path: str | Path, *, overwrite: bool = False) -> Path:
    """Write ``html`` atomically; refuse to replace an existing file unless ``overwrite``."""
    return write_text(path, html, overwrite=overwrite)
