"""Rich renderables for results (handed a Console by the CLI; never print by themselves)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from rich.console import Group
from rich.table import Table
from rich.text import Text

from aerokit.core.results.record import Result

from . import analysis_tables, lap_tables, run_tables
from .render import to_rich
from .safetext import escape, escape_line, visible


def summary(result: Result, title: str | None = None, units: dict | None = None) -> Group:
    """Lap time, status, solver figures, speeds and the design parameters of one result.

    Every string from the result file is escaped (it may hold markup or control characters);
    ``title`` is markup; ``units``: the unit of each config value whose sensitivity the result
    holds (its sensitivity is then in s per that unit).
    """
    st = result.solver
    ok = "[green]converged[/]" if st.success else "[bold red]NOT converged[/]"
    if st.success and not result.valid:
        ok = "[bold red]converged, but NOT physically valid[/]"
    head = Table(title=title or f"aerokit result: {escape_line(result.track.name)}", show_header=False, box=None,
                 pad_edge=False)
    head.add_column(style="bold")
    head.add_column()
    why = "" if result.success else "solve failed" if not st.success else "solution not physically valid"
    lap = f"{result.laptime:.3f} s" + (f"  [red](not a valid lap time: {why})[/]" if why else "")
    head.add_row("lap time", lap)
    if getattr(result, "unverified", ""):  # a format 1.0 file: no checksum covers the lines below
        head.add_row("unverified", f"[bold red]{escape(result.unverified)}[/]")
    if len(result.sector_times) > 1:
        head.add_row("sectors", "  ".join(f"{t:.3f}" for t in result.sector_times) + " s")
    head.add_row("status", f"{ok} ({escape(st.return_status)})")
    head.add_row("iterations", f"{st.iterations} (" + ", ".join(f"{escape(s.name)} {s.iterations}" for s in st.stages)
                 + ")")
    head.add_row("time", f"{st.wall_time:.1f} s wall ({st.build_time:.1f} s build, {st.solve_time:.1f} s IPOPT)")
    head.add_row("NLP size", f"{st.n_variables} variables, {st.n_constraints} constraints")
    v = result.trajectory["vx"].values
    head.add_row("speed", f"top {v.max() * 3.6:.1f} km/h, minimum {v.min() * 3.6:.1f} km/h")
    g = result.grid
    if g.get("mesh") == "adaptive":
        rounds = result.refinement
        laps = ", ".join(f"{r['laptime_s']:.3f}" for r in rounds)
        head.add_row("track", f"{escape_line(result.track.name)} ({result.track.length:.0f} m)"
                     + (f", {escape(g['controls'])} controls" if g.get('controls') else ""))
        head.add_row("mesh", f"adaptive: {g.get('intervals')} intervals of {g.get('min_step', 0):.2f} to "
                     f"{g.get('max_step', 0):.2f} m, {g.get('rounds')} rounds"
                     + (f" (laps {laps} s; tolerance {g['tolerance']:.2g})" if rounds and 'tolerance' in g else ""))
    else:
        head.add_row("track", f"{escape_line(result.track.name)} ({result.track.length:.0f} m), step "
                     f"{g.get('step', 0):.2f} m"
                     + (f", {escape(g['controls'])} controls" if g.get('controls') else ""))
    tr = result.track
    if tr.three_dimensional:
        deg = np.degrees
        head.add_row("road (3-D)", f"elevation {np.ptp(tr.elevation):.1f} m range, slope {deg(tr.slope.min()):+.1f} to "
                     f"{deg(tr.slope.max()):+.1f} deg, banking {deg(tr.banking.min()):+.1f} to "
                     f"{deg(tr.banking.max()):+.1f} deg")
    ch = result.checks
    if ch:
        from aerokit.core.results.checks import Checks

        warnings = Checks.from_dict(ch).warnings()
        defect = ch["dynamics_defect"]
        line = ((f"defect {defect:.2g} ({escape(ch['dynamics_defect_state'])})" if defect == defect
                 else "defect unknown")
                + f", grip usage {ch['grip_usage']:.3f}, lowest wheel load {ch['min_wheel_load_N']:.0f} N, edge "
                f"{ch['edge_violation_m']:.3f} m")
        if "min_friction" in ch:
            line += f", lowest friction coefficient {ch['min_friction']:.3g}"
        bad = [r for r in result.invalid_reason.split("; ") if r]
        head.add_row("checks", ("[bold red]NOT VALID[/]: " if bad else "[green]ok[/]: " if not warnings
                                else "[bold yellow]WARNING[/]: ") + line)
        for r in bad:
            head.add_row("", f"[bold red]x {escape(r)}[/]")
        for w in warnings:
            head.add_row("", f"[bold yellow]! {escape(w)}[/]")
        if ch.get("track_repairs"):
            head.add_row("track repairs", f"[yellow]{escape(str(ch['track_repairs']))}[/]")
    extra = []
    if result.value_sensitivities:
        extra = [to_rich(analysis_tables.value_sensitivities([("", result)], units)), Text("")]
    params = to_rich(analysis_tables.parameters([("", result)]))
    return Group(head, Text(""), params, Text(""), *extra, *_component_parts(result), *_analysis_parts(result))


def _component_parts(result: Result) -> list:
    """The lap summaries the components declared and their states, each a table (none without)."""
    out = []
    runs = [("value", result)]
    if (t := run_tables.summaries(runs)) is not None:
        out += [to_rich(t), Text("")]
    if (t := run_tables.states(runs)) is not None:
        out += [to_rich(t), Text("")]
    if (t := run_tables.laws(runs)) is not None:
        out += [to_rich(t), Text("")]
    return out


def _analysis_parts(result: Result) -> list:
    """The corner table and a compact GG summary of one result (empty if the analysis fails)."""
    from aerokit import analysis as an

    try:
        rows = an.corner_table(result)
        gg = an.gg_summary(result)
    except (KeyError, ValueError) as exc:  # a result without the outputs the analysis needs
        return [Text(f"no corner or GG analysis: {visible(exc)}", style="dim")]
    def g(key: str, digits: int = 2, unit: str = "g") -> str:
        return "n/a" if gg[key] != gg[key] else f"{gg[key]:.{digits}f} {unit}"

    gg_line = Text.from_markup(
        f"[bold]GG[/]: envelope area {g('area', 3, 'g^2')}, lateral {g('pure_lateral')} pure / "
        f"{g('max_lateral')} max, braking {g('max_braking')}, acceleration {g('max_acceleration')}, combined "
        f"{g('combined_braking')} braking / {g('combined_acceleration')} accelerating")
    shown = ("area", "pure_lateral", "max_lateral", "max_braking", "max_acceleration", "combined_braking",
             "combined_acceleration")
    missing = [k for k in shown if gg[k] != gg[k]]
    note = [Text(analysis_tables.GG_MISSING, style="dim")] if missing else []
    return [to_rich(analysis_tables.corners(rows)), gg_line, *note]


def analysis_comparison(results: list[tuple[str, Result]]) -> dict:
    """GG rows and per-corner time differences of several results (the first is the baseline), as plain data."""
    from aerokit import analysis as an

    return {"gg": an.gg_rows(results), "corners": an.corner_comparison(results)}


def analysis_comparison_tables(data: dict) -> Group:
    """Rich tables of :func:`analysis_comparison`: GG envelope per run, time gained per corner and class."""
    parts = [to_rich(analysis_tables.gg_envelopes(data["gg"])), Text(""),
             to_rich(analysis_tables.corners(data["corners"]["corners"], data["corners"]))]
    if data["corners"].get("by_class"):
        parts.append(to_rich(analysis_tables.corner_classes(data["corners"])))
    return Group(*parts)


def plugin_table(plugin_set, expand: bool = True) -> Group:
    """Components by kind, the plugins (distributions) with the hooks they implement, and failures;
    ``expand``: each table as wide as the console (on a terminal; else as wide as its cells)."""
    comps = Table(title="components", title_justify="left", expand=expand)
    comps.add_column("kind", no_wrap=True)
    comps.add_column("name", no_wrap=True, style="bold")
    comps.add_column("distribution", no_wrap=True)
    comps.add_column("version", no_wrap=True)
    comps.add_column("description", ratio=1)
    for e in plugin_set.registry.entries():
        comps.add_row(*map(escape, (e.kind, e.name, e.distribution, e.version, e.summary)))
    plugs = Table(title="plugins (entry points in group 'aerokit')", title_justify="left", expand=expand)
    plugs.add_column("plugin", no_wrap=True, style="bold")
    plugs.add_column("distribution", no_wrap=True)
    plugs.add_column("version", no_wrap=True)
    plugs.add_column("hooks implemented", ratio=1)
    for p in plugin_set.plugins:
        plugs.add_row(*map(escape, (p.name, p.distribution, p.version, ", ".join(p.hooks))))
    parts = [comps, plugs]
    if plugin_set.failures:
        bad = Table(title="plugins that failed to load (the rest work)", title_justify="left", expand=expand,
                    title_style="bold red")
        for col in ("plugin", "distribution", "version"):
            bad.add_column(col, no_wrap=True)
        bad.add_column("error", ratio=1)
        for f in plugin_set.failures:
            bad.add_row(*map(escape, (f.name, f.distribution, f.version, f.error)))
        parts.append(bad)
    if plugin_set.disabled:
        parts.append(Text(visible("disabled: " + ", ".join(plugin_set.disabled)), style="dim"))
    return Group(*parts)


def comparison_tables(data: dict) -> Group:
    """The study's Table 6 (lap and sector times, deltas) and Table 7 (setup) from comparison(),
    and whether the gains add up when ``data`` has ``additivity`` rows."""
    parts = [to_rich(lap_tables.lap_times(data)), Text(""), to_rich(lap_tables.setup(data))]
    if data.get("additivity"):
        parts += [Text(""), to_rich(lap_tables.additivity(data["additivity"]))]
    return Group(*parts)


def sweep_table(rows: list[dict], title: str = "sweep") -> Table:
    """A sweep index as a table: the swept values, status, lap time and its difference to the best point."""
    from aerokit.core.results.sweep_index import index_keys

    keys = index_keys(rows)
    show_config = len({r["config"] for r in rows}) > 1
    show_track = len({r["track"] for r in rows}) > 1
    ok = [r["laptime_s"] for r in rows if r["status"] == "ok" and isinstance(r.get("laptime_s"), (int, float))]
    best = min(ok) if ok else None
    tab = Table(title=title, title_justify="left")
    tab.add_column("point", no_wrap=True)
    if show_config:
        tab.add_column("config")
    if show_track:
        tab.add_column("track")
    for k in keys:
        tab.add_column(escape(k.removeprefix("devices.").replace(".", " ").replace("_", " ")), justify="right")
    for col in ("lap (s)", "vs best (s)", "iter", "wall (s)", "status"):
        tab.add_column(col, justify="right", no_wrap=True)
    colour = {"ok": "green", "not_converged": "yellow", "invalid": "red", "failed": "red", "pending": "dim"}
    for r in rows:
        cells = [escape(r["point"])]
        if show_config:
            cells.append(escape(Path(str(r["config"])).stem))
        if show_track:
            cells.append(escape(r["track"]))
        cells += [f"{r.get(k):g}" if isinstance(r.get(k), float) else escape(r.get(k)) for k in keys]
        lap = r.get("laptime_s")
        has_lap = isinstance(lap, (int, float)) and lap == lap
        cells += [f"{lap:.3f}" if has_lap else "",
                  f"{lap - best:+.3f}" if has_lap and best is not None and r["status"] == "ok" else "",
                  str(r.get("iterations", "")),
                  f"{r['wall_s']:.1f}" if isinstance(r.get("wall_s"), (int, float)) and r["wall_s"] == r["wall_s"] else "",
                  f"[{colour.get(r['status'], 'white')}]{escape(r['status'])}[/]"]
        tab.add_row(*cells)
    return tab
