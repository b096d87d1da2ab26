"""Tables and plain data the command line prints (rich tables for people, dicts for --json),
built from what the drivers return; the result tables themselves are :mod:`aerokit.presentation.console`.
The tracks and the aero fits are :class:`~aerokit.presentation.table.Table` data, rendered by
:mod:`aerokit.presentation.render` for either."""

from __future__ import annotations

from collections.abc import Sequence

from rich import box
from rich.table import Table

from . import table
from .safetext import escape


def convergence_view(rows: Sequence[dict], title: str) -> Table:
    """The grid study: one row per step (aerokit.core.studies.convergence.convergence_table)."""
    tbl = Table(title=title)
    for col in ("step m", "N", "vars", "iter", "wall s", "lap s", "vs finest %", "defect", "status"):
        tbl.add_column(col, justify="right", no_wrap=True)
    for r in rows:
        if "laptime_s" not in r:
            tbl.add_row(f"{r['step_m']:g}", *[""] * 7, "[red]failed[/]")
            continue
        tbl.add_row(f"{r['step_m']:g}", str(r["intervals"]), str(r["variables"]), str(r["iterations"]),
                    f"{r['wall_time_s']:.1f}", f"{r['laptime_s']:.3f}",
                    _signed(r.get("laptime_diff_percent"), ".4f"),
                    f"{r['dynamics_defect']:.2g}" if r.get("dynamics_defect") is not None else "",
                    "[green]ok[/]" if r["success"] else "[red]not converged[/]")
    return tbl


def _signed(value, fmt: str) -> str:
    """A difference with its sign, or ``–`` where there is none (None or NaN)."""
    return "–" if value is None or value != value else format(value, "+" + fmt)


def study_runs(entries) -> list[dict]:
    """What became of each configuration of a study (its StudyEntry records), as plain data."""
    return [{"config": e.config, "output": str(e.output) if e.result is not None else None,
             "error": e.error, "warm_started_from": e.warm_started_from,
             "wall_time_s": e.result.solver.wall_time if e.result else None,
             "iterations": e.result.solver.iterations if e.result else None} for e in entries]


def plugin_data(ps) -> dict:
    """A loaded plugin set as plain data (``aerokit plugins --json``)."""
    return {"components": [{"kind": e.kind, "name": e.name, "plugin": e.plugin, "distribution": e.distribution,
                            "version": e.version, "description": e.summary} for e in ps.registry.entries()],
            "plugins": [{"name": p.name, "distribution": p.distribution, "version": p.version,
                         "module": p.module, "hooks": list(p.hooks)} for p in ps.plugins],
            "failures": [{"name": f.name, "distribution": f.distribution, "version": f.version,
                          "error": f.error} for f in ps.failures],
            "disabled": list(ps.disabled), "warnings": list(ps.warnings)}


def plugin_options_data(ps, name: str) -> list[dict]:
    """The components that ``name`` names (a component name or the entry-point name of the plugin
    that registers them), each with its configuration keys (``aerokit plugins NAME --json``)."""
    from aerokit import PluginError
    from aerokit.config import config_options

    entries = [e for e in ps.registry.entries() if name in (e.name, e.plugin)]
    if not entries:
        names = sorted({e.name for e in ps.registry.entries()} | {e.plugin for e in ps.registry.entries()})
        raise PluginError(f"no installed plugin or component is called {name!r}; installed: {', '.join(names)}")
    out = []
    for e in entries:
        config = getattr(e.obj, "Config", None)
        out.append({"kind": e.kind, "name": e.name, "plugin": e.plugin, "distribution": e.distribution,
                    "version": e.version, "description": e.summary,
                    "options": config_options(config) if config is not None else []})
    return out


def plugin_options_view(components: Sequence[dict], expand: bool = True) -> list:
    """One table per component: its configuration keys (key, type, default, range, unit, description);
    ``expand``: as wide as the console (on a terminal; else as wide as its cells)."""
    from rich.text import Text

    parts: list = []
    for c in components:
        head = (f"{c['kind']} {c['name']!r} from {c['distribution']} {c['version']} (plugin {c['plugin']})"
                + (f": {c['description']}" if c["description"] else ""))
        if not c["options"]:
            parts.append(Text(head + "\n  no configuration keys" + (
                " (a track source is chosen by [track] source = NAME)" if c["kind"] == "track" else "")))
            continue
        where = {"device": "a [[devices]] table (beside its name and plugin)", "tyre": "the [tyre] table",
                 "powertrain": "the [powertrain] table"}.get(c["kind"], "its table")
        tbl = Table(title=escape(f"{head}\nkeys of {where}:"), title_justify="left", box=box.SIMPLE_HEAD,
                    pad_edge=False, expand=expand)
        tbl.add_column("key", no_wrap=True, style="bold")
        tbl.add_column("type, range", ratio=2)
        tbl.add_column("default", ratio=1, min_width=8, overflow="fold")
        tbl.add_column("unit", no_wrap=True)
        tbl.add_column("description", ratio=3)
        for o in c["options"]:
            default = "required" if o["required"] else "(none)" if o["default"] is None else _toml(o["default"])
            kind = o["type"] + (f"; {o['range']}" if o["range"] else "")
            tbl.add_row(*map(escape, (o["key"], kind, default, o["unit"], o["description"])))
        parts.append(tbl)
    return parts


def _toml(value) -> str:
    """A default as a configuration writes it."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, list):
        return "[" + ", ".join(map(_toml, value)) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{k} = {_toml(v)}" for k, v in value.items()) + " }"
    return str(value)


def tracks_table(infos) -> table.Table:
    """The tracks the sources can open (their TrackInfo records): name, source, location."""
    cols = [table.Column(name, text=True) for name in ("name", "source", "location")]
    return table.Table("tracks", cols, [[i.name, i.source, i.location] for i in infos])


def fit_table(fits, title: str) -> table.Table:
    """The polynomial fit of each force component (aerokit.core.config.aerofit): its coefficients
    P(1..N) and how well it fits."""
    cols = [table.Column("component", text=True), table.Column("P(1..N)", key="coefficients", fmt=".4g", text=True),
            table.Column("rms residual", key="rms", fmt=".2e", text=True),
            table.Column("max residual", key="max_abs", fmt=".2e", text=True),
            table.Column("R^2", key="r2", fmt=".5f", text=True)]
    return table.Table(title, cols, [[f.component, list(f.coefficients), f.rms, f.max_abs, f.r2] for f in fits])


def defaults_table(rows, title: str) -> Table:
    """The defaults a configuration relies on (aerokit.core.config.defaults.filled_defaults)."""
    tbl = Table(title=title)
    tbl.add_column("key", no_wrap=True)
    for col in ("value", "unit", "description"):
        tbl.add_column(col, overflow="fold")
    for r in rows:
        value = "none" if r["value"] is None else str(r["value"]).lower() if isinstance(r["value"], bool) \
            else repr(r["value"]) if isinstance(r["value"], str) else str(r["value"])
        tbl.add_row(escape(r["key"]), escape(value), escape(r["unit"]), escape(r["description"]))
    return tbl
