"""Tables of each run of the HTML report as :class:`~aerokit.presentation.table.Table` data: the
solver's figures, the physics checks, and the battery energy over the lap."""

from __future__ import annotations

from collections.abc import Sequence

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


def energy(runs: Sequence[tuple[str, Result]]) -> Table | None:
    """The lap's battery energy of each run that reports it (kWh); None when none does."""
    rows = [(name, e) for name, e in ((name, r.energy()) for name, r in runs) if e is not None]
    if not rows:
        return None
    keys = (("net_kWh", "net"), ("drawn_kWh", "drawn"), ("recovered_kWh", "recovered"), ("losses_kWh", "losses"),
            ("motor_work_kWh", "motor work"), ("friction_brake_kWh", "friction brakes"))
    cols = [Column("run", text=True), *[Column(name, "kWh", key=k, fmt=".3f") for k, name in keys]]
    return Table("energy", cols, [[name, *[e[k] for k, _ in keys]] for name, e in rows])
