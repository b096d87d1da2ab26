"""Rich renderables for results (handed a Console by the CLI; never print by themselves)."""

from __future__ import annotations

import numpy as np
from rich.console import Group
from rich.table import Table
from rich.text import Text

from aerokit.core.results import Result


def _fmt_param(value: float, unit: str) -> str:
    return f"{value:.3f}" if unit in ("-", "deg") else f"{value:.4g}"


def summary(result: Result, title: str | None = None) -> Group:
    """Lap time, status, solver figures, speeds and the design parameters of one result."""
    st = result.solver
    ok = "[green]converged[/]" if st.success else "[bold red]NOT converged[/]"
    head = Table(title=title or f"aerokit result: {result.track.name}", show_header=False, box=None, pad_edge=False)
    head.add_column(style="bold")
    head.add_column()
    lap = f"{result.laptime:.3f} s" + ("" if st.success else "  [red](not a valid lap time: solve failed)[/]")
    head.add_row("lap time", lap)
    if len(result.sector_times) > 1:
        head.add_row("sectors", "  ".join(f"{t:.3f}" for t in result.sector_times) + " s")
    head.add_row("status", f"{ok} ({st.return_status})")
    head.add_row("iterations", f"{st.iterations} (" + ", ".join(f"{s.name} {s.iterations}" for s in st.stages) + ")")
    head.add_row("time", f"{st.wall_time:.1f} s wall ({st.build_time:.1f} s build, {st.solve_time:.1f} s IPOPT)")
    head.add_row("NLP size", f"{st.n_variables} variables, {st.n_constraints} constraints")
    v = result.trajectory["vx"].values
    head.add_row("speed", f"top {v.max() * 3.6:.1f} km/h, minimum {v.min() * 3.6:.1f} km/h")
    head.add_row("track", f"{result.track.name} ({result.track.length:.0f} m), step {result.grid.get('step', 0):.2f} m")
    params = Table(title="design parameters", title_justify="left")
    params.add_column("parameter")
    params.add_column("value", justify="right")
    params.add_column("unit")
    params.add_column("")
    for p in result.parameters:
        params.add_row(p.name, _fmt_param(p.value, p.unit), p.unit,
                       f"optimised in [{p.lower:g}, {p.upper:g}]" if p.optimised else "fixed")
    return Group(head, Text(""), params)


def plugin_table(plugin_set) -> Table:
    tbl = Table(title="aerokit plugins")
    for col in ("kind", "name", "plugin", "distribution", "version", "description"):
        tbl.add_column(col)
    for e in plugin_set.registry.entries():
        tbl.add_row(e.kind, e.name, e.plugin, e.distribution, e.version, e.summary)
    return tbl


def speed_stats(result: Result) -> dict[str, float]:
    v = result.trajectory["vx"].values
    return {"max_kmh": float(np.max(v) * 3.6), "min_kmh": float(np.min(v) * 3.6)}


def comparison_tables(data: dict) -> Group:
    """The study's Table 6 (lap and sector times, deltas) and Table 7 (setup) from comparison()."""
    t6 = data["table6"]
    devices = sorted({d for row in t6 for d in row["devices"]})
    n_sec = max((len(row["sector_times_s"]) for row in t6), default=1)
    tab6 = Table(title="lap times (Table 6)", title_justify="left")
    tab6.add_column("configuration")
    for d in devices:
        tab6.add_column(f"{d} (deg)")
    if n_sec > 1:
        for i in range(n_sec):
            tab6.add_column(f"sector {i + 1} (s)", justify="right")
    for col in ("lap time (s)", "delta (s)", "delta (%)"):
        tab6.add_column(col, justify="right")
    for i, row in enumerate(t6):
        cells = [row["configuration"] + ("" if row["success"] else " [red](not converged)[/]")]
        cells += [row["devices"].get(d, "-") for d in devices]
        if n_sec > 1:
            cells += [f"{t:.3f}" for t in row["sector_times_s"]] + [""] * (n_sec - len(row["sector_times_s"]))
        cells += [f"{row['laptime_s']:.3f}", "-" if i == 0 else f"{row['delta_s']:.3f}",
                  "-" if i == 0 else f"{row['delta_percent']:.2f}"]
        tab6.add_row(*cells)
    tab7 = Table(title="optimised setup (Table 7)", title_justify="left")
    for col in ("configuration", "brake balance (-)", "torque split (-)", "roll-stiffness split (-)"):
        tab7.add_column(col, justify="left" if col == "configuration" else "right")
    for row in data["table7"]:
        tab7.add_row(row["configuration"], *[("-" if row[k] is None else f"{row[k]:.3f}")
                                             for k in ("brake_balance", "torque_split", "roll_stiffness_split")])
    return Group(tab6, Text(""), tab7)
