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
from html import escape
from pathlib import Path

from aerokit.core.contract.errors import AerokitError
from aerokit.core.results.atomic import write_text
from aerokit.core.results.compare import comparison
from aerokit.core.results.record import Result
from aerokit.core.results.sign import TIME_NOTE


class ReportUnavailable(AerokitError):
    """The optional part that writes the report (Bokeh) is not installed."""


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
.bad { color: #b00; font-weight: bold; } .neg { color: #06c; } .pos { color: #c40; }
figcaption { font-size: .9em; color: #555; } .note { color: #555; font-size: .9em; }
.linked { display: grid; grid-template-columns: 470px minmax(0, 1fr); gap: 1em; align-items: start; }
.linked .side { position: sticky; top: .5em; }
.figure { margin: 1.2em 0; } .figure > .bk-root, .figure > div { max-width: 100%; }
pre.config { background: #f7f7f7; border: 1px solid #ddd; padding: .6em; font-size: .8em; overflow-x: auto; }
ul.checks { margin: .2em 0 .8em 0; font-size: .9em; }
"""


def _table(header: Sequence[str], rows: Sequence[Sequence], left: int | set[int] = 1) -> str:
    """An HTML table; the first ``left`` columns (or the columns in the set ``left``) are
    left-aligned. Cells are escaped unless they are already markup (a tuple ``("html", text)``)."""
    def cell(tag, i, v):
        cls = ' class="l"' if (i < left if isinstance(left, int) else i in left) else ""
        text = v[1] if isinstance(v, tuple) and v and v[0] == "html" else escape(str(v))
        return f"<{tag}{cls}>{text}</{tag}>"

    head = "".join(cell("th", i, h) for i, h in enumerate(header))
    body = "".join("<tr>" + "".join(cell("td", i, v) for i, v in enumerate(r)) + "</tr>" for r in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _signed(x: float, fmt: str = "+.3f") -> tuple[str, str]:
    cls = "neg" if x < 0 else "pos" if x > 0 else ""
    return ("html", f'<span class="{cls}">{format(x, fmt)}</span>')


def _table6(data: dict) -> str:
    t6 = data["table6"]
    devices = sorted({d for row in t6 for d in row["devices"]})
    n_sec = max((len(row["sector_times_s"]) for row in t6), default=1)
    head = ["configuration", *[f"{d} (deg)" for d in devices]]
    head += [f"sector {i + 1} (s)" for i in range(n_sec)] if n_sec > 1 else []
    head += ["lap time (s)", f"Δ lap time (s), {TIME_NOTE}", "Δ lap time (%)"]
    rows = []
    for i, row in enumerate(t6):
        name = row["configuration"] if row["success"] else ("html", f'{escape(row["configuration"])} '
                                                                    '<span class="bad">(not converged)</span>')
        cells = [name, *[row["devices"].get(d, "-") for d in devices]]
        if n_sec > 1:
            cells += [f"{t:.3f}" for t in row["sector_times_s"]] + [""] * (n_sec - len(row["sector_times_s"]))
        cells += [f"{row['laptime_s']:.3f}", "–" if i == 0 else _signed(row["delta_s"]),
                  "–" if i == 0 else _signed(row["delta_percent"], "+.2f")]
        rows.append(cells)
    return _table(head, rows, left=1 + len(devices))


def _table7(data: dict) -> str:
    keys = ("brake_balance", "torque_split", "roll_stiffness_split")
    rows = [[r["configuration"], *[("-" if r[k] is None else f"{r[k]:.3f}") for k in keys]] for r in data["table7"]]
    return _table(["configuration", "brake balance (-)", "torque split (-)", "roll-stiffness split (-)"], rows)


def _gg_table(rows: list[dict]) -> str:
    keys = (("area", "area (g²)"), ("pure_lateral", "pure lateral (g)"), ("pure_braking", "pure braking (g)"),
            ("combined_braking", "combined braking (g)"), ("combined_acceleration", "combined acceleration (g)"),
            ("max_lateral", "max lateral (g)"), ("max_braking", "max braking (g)"),
            ("max_acceleration", "max acceleration (g)"))
    out = []
    for i, r in enumerate(rows):
        out.append([r["configuration"], *[_num(r[k]) + ("" if i == 0 or r['change_percent'][k] != r['change_percent'][k]
                                                        else f" ({r['change_percent'][k]:+.2f} %)") for k, _ in keys],
                    f"{r['sectors_measured']} of {r['sectors']}"])
    return _table(["configuration", *[h for _, h in keys], "sectors with data"], out)


def _corner_table(cc: dict) -> str:
    names = list(cc["by_class"])
    head = ["corner", "direction", "class", "from (m)", "to (m)", "min radius (m)", "mean speed (km/h)",
            "min speed (km/h)", "time (s)", *[f"Δt {n} − {cc['baseline']} (s)" for n in names]]
    rows = [[r["corner"], r["direction"], r["class"], f"{r['start_m']:.0f}", f"{r['end_m']:.0f}",
             f"{r['min_radius_m']:.0f}", f"{r['mean_speed_ms'] * 3.6:.1f}", f"{r['min_speed_ms'] * 3.6:.1f}",
             f"{r['time_s']:.3f}", *[_signed(r["dt_segment_s"][n]) for n in names]] for r in cc["corners"]]
    html = _table(head, rows, left=3)
    if names:
        labels = (("low", "low-speed corners"), ("medium", "medium-speed corners"), ("high", "high-speed corners"),
                  ("within_corners", "of which within the corners"),
                  ("between_corners", "of which between the corners"), ("lap", "whole lap"))
        html += _table([f"time against {cc['baseline']}", *[f"{n} − {cc['baseline']} (s)" for n in names]],
                       [[text, *[_signed(cc["by_class"][n][k]) for n in names]] for k, text in labels])
    return html


def _energy_section(results: Sequence[tuple[str, Result]]) -> str:
    """The lap's battery energy of each run that reports it (kWh), or nothing."""
    rows = [(name, r.energy()) for name, r in results]
    rows = [(name, e) for name, e in rows if e is not None]
    if not rows:
        return ""
    keys = (("net_kWh", "net (kWh)"), ("drawn_kWh", "drawn (kWh)"), ("recovered_kWh", "recovered (kWh)"),
            ("losses_kWh", "losses (kWh)"), ("motor_work_kWh", "motor work (kWh)"),
            ("friction_brake_kWh", "friction brakes (kWh)"))
    return ("<h2>Energy</h2><p class=\"note\">At the battery, over the lap: drawn while discharging, recovered "
            "by regeneration, net = drawn − recovered; losses of motor, inverter and battery.</p>"
            + _table(["run", *[h for _, h in keys]], [[name, *[f"{e[k]:.3f}" for k, _ in keys]] for name, e in rows]))


def _solver_table(results: Sequence[tuple[str, Result]]) -> str:
    rows = []
    for name, r in results:
        st = r.solver
        text = st.return_status if r.valid else f"{st.return_status}, not physically valid"
        status = text if r.success else ("html", f'<span class="bad">{escape(text)}</span>')
        rows.append([name, status, st.iterations, ", ".join(f"{s.name} {s.iterations}" for s in st.stages),
                     f"{st.wall_time:.1f}", f"{st.solve_time:.1f}", f"{st.objective:.4f}",
                     f"{st.primal_infeasibility:.1e}", st.n_variables, st.n_constraints, st.linear_solver,
                     f"{r.grid.get('step', 0):.2f}"])
    return _table(["configuration", "status", "iterations", "stages", "wall time (s)", "IPOPT time (s)",
                   "objective", "primal infeasibility", "variables", "constraints", "linear solver",
                   "step (m)"], rows, left=2)


def _num(x: float, fmt: str = ".3f") -> str:
    return "–" if x != x else format(x, fmt)


def _parameter_table(runs: Sequence[tuple[str, Result]]) -> str:
    from aerokit.analysis.parameters import format_value, parameter_rows, sensitivity_text

    rows = []
    for name, r in runs:
        for row in parameter_rows(r):
            setting = row["setting"] + (f", at the {row['bound']} bound" if row["bound"] else "")
            sens = row["sensitivity"]
            rows.append([name, row["name"], format_value(row["value"], row["unit"]), row["unit"], setting,
                         sensitivity_text(row) if sens != sens else _signed(sens, "+.3g"),
                         row["of"] and f"s/{row['unit']}, of {row['of']}"])
    return _table(["configuration", "parameter", "value", "unit", "how it was set", "d lap / d value",
                   "unit and meaning"], rows, left={0, 1, 3, 4, 6})


def _value_sensitivity_table(runs: Sequence[tuple[str, Result]]) -> str:
    rows = []
    for name, r in runs:
        for v in r.value_sensitivities:
            if v.error:
                rows.append([name, v.key, "", ("html", '<span class="bad">not computed</span>'), v.error[:200]])
            else:
                rows.append([name, v.key, f"{v.value:.6g}", _signed(v.sensitivity, "+.4g"),
                             f"{0.01 * v.value * v.sensitivity:+.4f}"])
    if not rows:
        return ('<p class="note">None asked for (<code>aerokit run CONFIG --sensitivity KEY</code> or '
                '<code>[sensitivities] values</code> in the config).</p>')
    return _table(["configuration", "config value", "at", "d lap / d value (s per unit)", "lap for +1 % (s)"], rows,
                  left=2)


def _checks_section(runs: Sequence[tuple[str, Result]]) -> str:
    from aerokit.core.results.checks import TOLERANCES, Checks

    rows, notes = [], []
    for name, r in runs:
        ch = r.checks
        if not ch:
            rows.append([name, "not checked", *[""] * 7])
            continue
        c = Checks.from_dict(ch)
        bad = [x for x in r.invalid_reason.split("; ") if x]
        warnings = c.warnings()
        verdict = ("html", '<span class="bad">not valid</span>') if bad else (
            ("html", '<span class="pos">warnings</span>') if warnings else "ok")
        rows.append([name, verdict,
                     f"{c.dynamics_defect:.2g} ({c.dynamics_defect_state}, s = {c.dynamics_defect_s:.0f} m)"
                     if c.dynamics_defect == c.dynamics_defect else "unknown",
                     f"{c.integration_failures} of {c.intervals}" if c.intervals else str(c.integration_failures),
                     f"{c.grip_usage:.3f} (s = {c.grip_usage_s:.0f} m)",
                     f"{c.min_wheel_load_N:.0f} / {c.max_wheel_load_N:.0f}" if c.max_wheel_load_N == c.max_wheel_load_N
                     else f"{c.min_wheel_load_N:.0f} / –",
                     _num(c.min_friction, ".3g"), f"{c.edge_violation_m:.3f} (s = {c.edge_violation_s:.0f} m)",
                     str(ch.get("track_repairs", "") or "none")])
        items = [f'<li class="bad">{escape(x)}</li>' for x in bad] + [f"<li>{escape(w)}</li>" for w in warnings]
        if items:
            notes.append(f"<p><b>{escape(name)}</b>:</p><ul class=\"checks\">{''.join(items)}</ul>")
    limits = (f"Warnings above: dynamics defect {TOLERANCES['dynamics_defect']:g} (relative to each state's scale), "
              f"grip usage {TOLERANCES['grip_usage']:g}, track edge {TOLERANCES['edge_violation_m']:g} m; a wheel "
              "load below zero or outside the tyre's range, or a friction coefficient that is not positive, makes "
              "a solution not valid.")
    return (_table(["configuration", "verdict", "dynamics defect (state, where)", "intervals not re-integrated",
                    "highest grip usage (where)", "lowest / highest wheel load (N)", "lowest friction coefficient",
                    "track-edge violation (m, where)", "track repairs"], rows, left=2)
            + f'<p class="note">{escape(limits)}</p>' + "".join(notes))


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
{{ figure("baseline_toggle") }}
<div class="linked">
<div class="side">{{ figure("track_map") }}{{ figure("gg") }}</div>
<div>{{ figure("traces") }}</div>
</div>
{{ middle }}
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
        "<h2>Lap and sector times</h2>", _table6(data),
        "<h2>Optimised setup</h2>", _table7(data)])
    middle = "\n".join([
        "<h2>Design parameters and their lap-time sensitivities</h2>",
        "<p class=\"note\">d lap / d value from the bound multipliers at the optimum, no re-solve: for a fixed "
        "parameter the effect of changing it, for an optimised one at a bound the effect of moving that bound "
        f"(at a bound: within {BOUND_TOLERANCE:g} of the range), zero for an optimised one inside its bounds.</p>",
        _parameter_table(runs),
        "<h2>Sensitivities to config values</h2>", _value_sensitivity_table(runs),
        "<h2>Physics checks</h2>", _checks_section(runs),
        _energy_section(runs),
        "<h2>GG envelope</h2>",
        "<p class=\"note\">Polar-binned outer envelope (72 sectors of 5°; a sector without points is not "
        "measured and not in the area); limits are envelope radii: pure within ±10° of an axis, combined over "
        "20–70° from the axes (see docs/analysis.md). Changes are against the first row.</p>", _gg_table(ana["gg"]),
        "<h2>Corners</h2>",
        "<p class=\"note\">Corners from the curvature of the centre line; classes by the 33rd and 66th "
        "percentiles of the mean cornering speed" + (f" of {escape(base[0])}" if base else "")
        + ". Δt: time over the braking, corner and exit segment (half-way between corners), "
        f"{escape(TIME_NOTE)}.</p>", _corner_table(ana["corners"]),
        "<h2>Solver</h2>", _solver_table(runs),
        *[f"<p class=\"note\">Not drawn: {escape(s)}</p>" for s in skipped]])
    tail = "<h2>Resolved configurations</h2>" + _config_section(runs)
    note = ("Drag across a trace to zoom into that stretch of the lap (all traces follow), use the toolbar to pan "
            "or wheel-zoom, double-click or ↻ to reset. Hovering a trace shows every run's value at that distance "
            "and marks it on the track map and in the GG diagram. Click a legend entry to hide its line"
            + ("; the check box shows or hides the baseline everywhere" if base else "") + ".")
    return file_html(list(models.values()), INLINE, title, template=_TEMPLATE,
                     template_variables={"css": _CSS, "head": head, "middle": middle, "tail": tail,
                                         "figure_note": escape(note), "captions": _CAPTIONS})


_CAPTIONS = {
    "aero_elements": "Aero map: each element over its range (cf. Fig. 7)",
    "aero_combined": "Aero map: symmetric front and rear wing actuation (cf. Fig. 8)",
}


def write_report(html: str, path: str | Path, *, overwrite: bool = False) -> Path:
    """Write ``html`` atomically; refuse to replace an existing file unless ``overwrite``."""
    return write_text(path, html, overwrite=overwrite)
