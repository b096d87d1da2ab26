"""One self-contained HTML report of one or more results: tables of the study's style, the
corner and GG analysis, solver figures and every figure, embedded as base64 PNG ``data:`` URIs.

The file references nothing outside itself (no scripts, fonts, style sheets or images from the
network), so it opens offline and can be mailed. It is written atomically and never replaces an
existing file unless asked.
"""

from __future__ import annotations

import base64
import io
from collections.abc import Sequence
from datetime import datetime, timezone
from html import escape
from pathlib import Path

from aerokit.core.results.atomic import write_text
from aerokit.core.results.record import Result
from aerokit.core.results.compare import comparison

_CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 2em auto; max-width: 1200px;
       color: #222; line-height: 1.4; padding: 0 1em; }
h1 { font-size: 1.6em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: .2em; margin-top: 2em; }
table { border-collapse: collapse; margin: .8em 0; font-size: .9em; }
th, td { border: 1px solid #ccc; padding: .25em .6em; text-align: right; }
th { background: #f2f2f2; } td.l, th.l { text-align: left; }
.bad { color: #b00; font-weight: bold; } .neg { color: #06c; } .pos { color: #c40; }
figure { margin: 1.2em 0; } figure img { max-width: 100%; border: 1px solid #eee; }
figcaption { font-size: .9em; color: #555; } .note { color: #555; font-size: .9em; }
"""


def _table(header: Sequence[str], rows: Sequence[Sequence], left: int = 1) -> str:
    """An HTML table; the first ``left`` columns are left-aligned. Cells are escaped unless they
    are already markup (a tuple ``("html", text)``)."""
    def cell(tag, i, v):
        cls = ' class="l"' if i < left else ""
        text = v[1] if isinstance(v, tuple) and v and v[0] == "html" else escape(str(v))
        return f"<{tag}{cls}>{text}</{tag}>"

    head = "".join(cell("th", i, h) for i, h in enumerate(header))
    body = "".join("<tr>" + "".join(cell("td", i, v) for i, v in enumerate(r)) + "</tr>" for r in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _signed(x: float, fmt: str = "+.3f") -> tuple[str, str]:
    cls = "neg" if x < 0 else "pos" if x > 0 else ""
    return ("html", f'<span class="{cls}">{format(x, fmt)}</span>')


def figure_data_uri(fig, dpi: int | None = None) -> str:
    """A matplotlib figure as a ``data:image/png;base64,...`` URI."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii")


def _table6(data: dict) -> str:
    t6 = data["table6"]
    devices = sorted({d for row in t6 for d in row["devices"]})
    n_sec = max((len(row["sector_times_s"]) for row in t6), default=1)
    head = ["configuration", *[f"{d} (deg)" for d in devices]]
    head += [f"sector {i + 1} (s)" for i in range(n_sec)] if n_sec > 1 else []
    head += ["lap time (s)", "Δ lap time (s)", "Δ lap time (%)"]
    rows = []
    for i, row in enumerate(t6):
        name = row["configuration"] if row["success"] else ("html", f'{escape(row["configuration"])} '
                                                                    '<span class="bad">(not converged)</span>')
        cells = [name, *[row["devices"].get(d, "-") for d in devices]]
        if n_sec > 1:
            cells += [f"{t:.3f}" for t in row["sector_times_s"]] + [""] * (n_sec - len(row["sector_times_s"]))
        cells += [f"{row['laptime_s']:.3f}", "–" if i == 0 else f"{row['delta_s']:.3f}",
                  "–" if i == 0 else f"{row['delta_percent']:.2f}"]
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
        out.append([r["configuration"], *[f"{r[k]:.3f}" + ("" if i == 0 else f" ({r['change_percent'][k]:+.2f} %)")
                                          for k, _ in keys]])
    return _table(["configuration", *[h for _, h in keys]], out)


def _corner_table(cc: dict) -> str:
    names = list(cc["by_class"])
    head = ["corner", "direction", "class", "from (m)", "to (m)", "min radius (m)", "mean speed (km/h)",
            "min speed (km/h)", "time (s)", *[f"Δt {n} (s)" for n in names]]
    rows = [[r["corner"], r["direction"], r["class"], f"{r['start_m']:.0f}", f"{r['end_m']:.0f}",
             f"{r['min_radius_m']:.0f}", f"{r['mean_speed_ms'] * 3.6:.1f}", f"{r['min_speed_ms'] * 3.6:.1f}",
             f"{r['time_s']:.3f}", *[_signed(r["dt_segment_s"][n]) for n in names]] for r in cc["corners"]]
    html = _table(head, rows, left=3)
    if names:
        labels = (("low", "low-speed corners"), ("medium", "medium-speed corners"), ("high", "high-speed corners"),
                  ("within_corners", "of which within the corners"),
                  ("between_corners", "of which between the corners"), ("lap", "whole lap"))
        html += _table(["time against " + cc["baseline"], *[f"{n} (s)" for n in names]],
                       [[text, *[_signed(cc["by_class"][n][k]) for n in names]] for k, text in labels])
    return html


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


def build_report(results: Sequence[tuple[str, Result]], baseline: tuple[str, Result] | None = None, *,
                 title: str | None = None, dpi: int = 100) -> str:
    """The report as one HTML string. ``results`` are (label, Result) pairs; the tables compare
    ``baseline`` (if given, else the first of several results) with the others, and the figures of
    each result are drawn against it."""
    from aerokit import __version__
    from aerokit import plots
    from aerokit.report import analysis_comparison

    runs = ([baseline] if baseline is not None else []) + list(results)
    base = runs[0] if len(runs) > 1 else None
    data = comparison(runs)
    ana = analysis_comparison(runs)
    track = runs[0][1].track
    now = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    title = title or f"aerokit report: {', '.join(n for n, _ in runs)} on {track.name}"
    parts = [f"<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>{escape(title)}</title>"
             f"<style>{_CSS}</style></head><body>",
             f"<h1>{escape(title)}</h1>",
             f"<p class=\"note\">Written {now} by aerokit {escape(__version__)}. Track {escape(track.name)} "
             f"({track.length:.0f} m). " + (f"Baseline of all differences: <b>{escape(base[0])}</b>." if base else "")
             + "</p>",
             "<h2>Lap and sector times</h2>", _table6(data),
             "<h2>Optimised setup</h2>", _table7(data),
             "<h2>GG envelope</h2>",
             "<p class=\"note\">Polar-binned outer envelope (72 sectors of 5°); limits are envelope radii: "
             "pure within ±10° of an axis, combined over 20–70° from the axes (see docs/analysis.md). "
             "Changes are against the first row.</p>", _gg_table(ana["gg"]),
             "<h2>Corners</h2>",
             "<p class=\"note\">Corners from the curvature of the centre line; classes by the 33rd and 66th "
             "percentiles of the mean cornering speed" + (f" of {escape(base[0])}" if base else "")
             + ". Δt: time over the braking, corner and exit segment (half-way between corners), "
             "negative when faster than the baseline.</p>", _corner_table(ana["corners"]),
             "<h2>Solver</h2>", _solver_table(runs),
             "<h2>Figures</h2>"]
    shown = runs[1:] if base else runs
    for k, (name, r) in enumerate(shown):
        skipped: list[str] = []
        figs = plots.all_figures(r, base[1] if base else None, skipped)
        parts += [f"<p class=\"note\">Not drawn: {escape(s)}</p>" for s in skipped if k == 0 or "aero_" not in s]
        for fig_name, fig in figs.items():
            if k > 0 and fig_name in ("aero_elements", "aero_combined"):
                continue  # the aero map is the car's: shown once
            caption = f"{name}" + (f" against {base[0]}" if base and fig_name in ("speed", "gg", "aero_controls")
                                   else "") + f": {_CAPTIONS.get(fig_name, fig_name)}"
            parts.append(f"<figure><img alt=\"{escape(fig_name)}\" src=\"{figure_data_uri(fig, dpi)}\">"
                         f"<figcaption>{escape(caption)}</figcaption></figure>")
    parts.append("</body></html>")
    return "\n".join(parts)


_CAPTIONS = {
    "track_map": "racing line coloured by speed, corners and sectors (cf. Fig. 9)",
    "speed": "speed, Δspeed, Δtime, steering and wheel torque over distance (cf. Fig. 10)",
    "gg": "GG diagram with envelopes (cf. Fig. 11)",
    "aero_controls": "aero controls and load transfer over distance (cf. Fig. 12)",
    "aero_elements": "aero map: each element over its range (cf. Fig. 7)",
    "aero_combined": "aero map: symmetric front and rear wing actuation (cf. Fig. 8)",
}


def write_report(html: str, path: str | Path, *, overwrite: bool = False) -> Path:
    """Write ``html`` atomically; refuse to replace an existing file unless ``overwrite``."""
    return write_text(path, html, overwrite=overwrite)
