"""Tables of each run of the HTML report as :class:`~aerokit.presentation.table.Table` data: the
solver's figures, the physics checks, the lap summaries the components declared,
their states and the control laws."""

from __future__ import annotations

from collections.abc import Sequence

from aerokit.analysis.law_share import LawShare
from aerokit.core.results.checks import TOLERANCES, Checks
from aerokit.core.results.record import Result

from .table import Column, Mark, Table


def solver(runs: Sequence[tuple[str, Result]]) -> Table:
    """Status, iterations (per homotopy stage), times, objective, infeasibility and size of each solve."""
    cols = [Column("configuration", text=True), Column("status", text=True), Column("iterations"),
            Column("stages"), Column("wall time", "s", fmt=".1f"), Column("IPOPT time", "s", fmt=".1f"),
            Column("objective", fmt=".4f"), Column("primal infeasibility", fmt=".1e"), Column("variables"),
            Column("constraints"), Column("linear solver"), Column("step", "m", fmt=".2f")]
    rows = []
    for name, r in runs:
        st = r.solver
        text = st.return_status if r.valid else f"{st.return_status}, not physically valid"
        rows.append([name, text if r.success else Mark(text, "bad"), st.iterations,
                     ", ".join(f"{s.name} {s.iterations}" for s in st.stages), st.wall_time, st.solve_time,
                     st.objective, st.primal_infeasibility, st.n_variables, st.n_constraints, st.linear_solver,
                     r.grid.get("step", 0.0)])
    return Table("solver", cols, rows)


def checks(runs: Sequence[tuple[str, Result]]) -> Table:
    """The verdict of each run's physics checks and the figures behind it, with where each worst
    value is; the limits of the warnings under it."""
    cols = [Column("configuration", text=True), Column("verdict", text=True),
            Column("dynamics defect (state, where)"), Column("intervals not re-integrated"),
            Column("highest grip usage (where)"), Column("lowest / highest wheel load", "N"),
            Column("lowest friction coefficient", fmt=".3g"), Column("track-edge violation (m, where)"),
            Column("track repairs")]
    rows = []
    for name, r in runs:
        ch = r.checks
        if not ch:
            rows.append([name, "not checked", *[""] * 7])
            continue
        c = Checks.from_dict(ch)
        verdict = (Mark("not valid", "bad") if [x for x in r.invalid_reason.split("; ") if x]
                   else Mark("warnings", "warn") if c.warnings() else "ok")
        rows.append([name, verdict,
                     f"{c.dynamics_defect:.2g} ({c.dynamics_defect_state}, s = {c.dynamics_defect_s:.0f} m)"
                     if c.dynamics_defect == c.dynamics_defect else "unknown",
                     f"{c.integration_failures} of {c.intervals}" if c.intervals else str(c.integration_failures),
                     f"{c.grip_usage:.3f} (s = {c.grip_usage_s:.0f} m)",
                     f"{c.min_wheel_load_N:.0f} / {c.max_wheel_load_N:.0f}" if c.max_wheel_load_N == c.max_wheel_load_N
                     else f"{c.min_wheel_load_N:.0f} / –",
                     c.min_friction, f"{c.edge_violation_m:.3f} (s = {c.edge_violation_s:.0f} m)",
                     str(ch.get("track_repairs", "") or "none")])
    limits = (f"Warnings above: dynamics defect {TOLERANCES['dynamics_defect']:g} (relative to each state's scale), "
              f"grip usage {TOLERANCES['grip_usage']:g}, track edge {TOLERANCES['edge_violation_m']:g} m; a wheel "
              "load below zero or outside the tyre's range, or a friction coefficient that is not positive, makes "
              "a solution not valid.")
    return Table("physics checks", cols, rows, notes=[limits])


def _figure(value: object) -> str:
    """A lap figure: four decimals at everyday magnitudes, else four significant digits."""
    v = float(value)
    if v != v:
        return "–"
    return f"{v:.4f}" if v == 0 or 1e-3 <= abs(v) < 1e4 else f"{v:.4g}"


def summaries(runs: Sequence[tuple[str, Result]]) -> Table | None:
    """The lap summaries the components declared, one row per component and figure, one column per
    run (``-`` where a run lacks it); None when no run has any."""
    keys: dict[tuple[str, str], tuple[str, str, str]] = {}
    for _, r in runs:
        for x in r.summaries:
            keys.setdefault((x.component, x.name), (x.label, x.unit, x.description))
    if not keys:
        return None
    values = [{(x.component, x.name): x.value for x in r.summaries} for _, r in runs]
    cols = [Column("component", text=True), Column("figure", key="name", text=True), Column("unit", text=True),
            *[Column(name, key=f"run.{name}", fmt=_figure) for name, _ in runs],
            Column("description", text=True, shown="report")]
    rows = [[comp, label, unit, *[v.get((comp, name)) for v in values], text]
            for (comp, name), (label, unit, text) in keys.items()]
    return Table("lap summaries", cols, rows)


def states(runs: Sequence[tuple[str, Result]]) -> Table | None:
    """Each run's component states in their display units: how each closes over the lap, its start,
    bounds and end bounds, and the configuration key that set them; None when no run has any. The
    run is a column only when there are several."""
    several = len(runs) > 1
    cols = [*([Column("run", text=True)] if several else []), Column("state", text=True), Column("unit", text=True),
            Column("closure", text=True), Column("start", fmt=_figure), Column("bounds", text=True),
            Column("end bounds", key="end_bounds", text=True), Column("set by", key="bound_key", text=True)]
    rows = []
    for name, r in runs:
        for x in r.component_states:
            unit, k = (x.get("display_unit"), float(x.get("display_scale", 1.0))) if x.get("display_unit") \
                else (x.get("unit", ""), 1.0)
            free = x.get("closure") == "free"
            rows.append([*([name] if several else []), x["name"], unit, x.get("closure", ""),
                         float(x["start"]) * k if free and x.get("start") is not None else None,
                         _interval(x.get("lower"), x.get("upper"), k),
                         _interval(x.get("end_lower"), x.get("end_upper"), k) if free else "",
                         x.get("bound_key") or ""])
    return Table("component states", cols, rows) if rows else None


def laws(runs: Sequence[tuple[str, Result]]) -> Table | None:
    """Each run's control laws: the control, its family and inputs, how many weights (optimised or
    fixed), and how closely the control follows the law over the lap (RMS and largest gap between
    the control and the law's command: zero at the points where the law holds, the control's own
    interpolation between them); None when no run has a law."""
    several = len(runs) > 1
    cols = [*([Column("run", text=True)] if several else []), Column("control", text=True),
            Column("law", text=True), Column("inputs", text=True), Column("weights"),
            Column("weights are", key="fixed", text=True), Column("gap rms", key="follow_rms", fmt=".3g"),
            Column("gap max", key="follow_max", fmt=".3g"), Column("unit", text=True),
            Column("drawn over", key="axes", text=True, shown="report")]
    rows = [[*([name] if several else []), f"{x['device']}.{x['control']}", x["form"], ", ".join(x["inputs"]) or "none",
             x["weights"], "fixed" if x["fixed"] else "optimised", x["follow_rms"], x["follow_max"], x["unit"],
             " and ".join(x["axes"]) + (f" ({x['held']})" if x["held"] else "")]
            for name, r in runs for x in r.laws]
    return Table("control laws", cols, rows) if rows else None


def law_shares(rows: Sequence[tuple[str, LawShare]]) -> Table:
    """The share of the open-loop gain each law run keeps: its lap against the static car's and
    the open loop's (aerokit.analysis.law_share)."""
    cols = [Column("run", text=True), Column("static lap", "s", fmt=".3f"), Column("open-loop lap", "s", fmt=".3f"),
            Column("law lap", "s", fmt=".3f"), Column("open-loop gain", "s", fmt=".3f"),
            Column("law gain", "s", fmt=".3f"), Column("share kept", "%", fmt=".0f")]
    return Table("share of the open-loop gain", cols,
                 [[name, x.static, x.open_loop, x.law, x.open_gain, x.law_gain,
                   None if x.share is None else 100.0 * x.share] for name, x in rows])


def _interval(lower, upper, scale: float) -> str:
    """``none``, ``<= b``, ``>= a`` or ``a to b`` of bounds in a unit (None or infinite: unbounded)."""
    lo = None if lower is None or not abs(float(lower)) < float("inf") else float(lower) * scale
    hi = None if upper is None or not abs(float(upper)) < float("inf") else float(upper) * scale
    if lo is None and hi is None:
        return "none"
    if lo is None:
        return f"≤ {_figure(hi)}"
    return f"≥ {_figure(lo)}" if hi is None else f"{_figure(lo)} to {_figure(hi)}"
