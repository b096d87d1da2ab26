"""The study's Tables 6 and 7 as :class:`~aerokit.presentation.table.Table` data, from
:func:`aerokit.core.results.compare.comparison`: lap and sector times with the differences
against the first run, and the optimised setup."""

from __future__ import annotations

from .table import Column, Mark, Table


def lap_times(data: dict) -> Table:
    """Table 6: each run's device settings, sector times (when there are several sectors), lap
    time and its difference to the first run's, in seconds and per cent."""
    t6 = data["table6"]
    devices = sorted({d for row in t6 for d in row["devices"]})
    n_sec = max((len(row["sector_times_s"]) for row in t6), default=1)
    first = t6[0]["configuration"] if t6 else "the first"
    cols = [Column("configuration", text=True), *[Column(d, "deg", key=f"devices.{d}", text=True) for d in devices]]
    if n_sec > 1:
        cols += [Column(f"sector {i + 1}", "s", key=f"sector_{i + 1}_s", fmt=".3f") for i in range(n_sec)]
    cols += [Column("lap time", "s", key="laptime_s", fmt=".3f"),
             Column("Δ lap time", "s", key="delta_s", fmt="+.3f", signed=True),
             Column("Δ lap time", "%", key="delta_percent", fmt="+.2f", signed=True)]
    rows = []
    for i, row in enumerate(t6):
        name = row["configuration"]
        cells = [name if row["success"] else Mark(name, "bad", note="(not converged)"),
                 *[row["devices"].get(d, "-") for d in devices]]
        if n_sec > 1:
            cells += [*row["sector_times_s"], *[""] * (n_sec - len(row["sector_times_s"]))]
        cells += [row["laptime_s"], None if i == 0 else row["delta_s"], None if i == 0 else row["delta_percent"]]
        rows.append(cells)
    return Table(f"lap times (Table 6); Δ: run − {first}, negative is faster", cols, rows)


def setup(data: dict) -> Table:
    """Table 7: the optimised brake balance, torque split and roll-stiffness split of each run."""
    keys = (("brake_balance", "brake balance"), ("torque_split", "torque split"),
            ("roll_stiffness_split", "roll-stiffness split"))
    cols = [Column("configuration", text=True), *[Column(name, "-", key=k, fmt=".3f") for k, name in keys]]
    return Table("optimised setup (Table 7)", cols,
                 [[r["configuration"], *[r[k] for k, _ in keys]] for r in data["table7"]])


def additivity(rows: list[dict]) -> Table:
    """Whether the gains add up (aerokit.analysis.additivity): each combined run against the sum
    of the single gains of the runs it is made of."""
    cols = [Column("configuration", text=True), Column("made of", key="parts", text=True),
            Column("sum of single gains", "s", key="sum_s", fmt=".3f"), Column("combined gain", "s", key="combined_s",
                                                                              fmt=".3f"),
            Column("combined - sum", "s", key="interaction_s", fmt="+.3f"), Column("combined / sum", "%", key="share",
                                                                                   fmt=".0f")]
    return Table("do the gains add up? (gain: the baseline's lap minus the run's)", cols,
                 [[r["configuration"], "; ".join(r["parts"]), r["sum_s"], r["combined_s"], r["interaction_s"],
                   None if r["share"] is None else 100.0 * r["share"]] for r in rows])
