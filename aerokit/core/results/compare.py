"""Results side by side: the study's Tables 6 and 7 as plain data (lap and sector times, deltas
to the first result, how each device was set, the optimised setup)."""

from __future__ import annotations

from collections.abc import Sequence

from ..contract.variables import SET_BY
from .record import Result
from .sign import difference, percent_difference

SETUP_PARAMETERS = ("brake_balance", "torque_split", "roll_stiffness_split")


def device_settings(result: Result) -> dict[str, str]:
    """How each device was set: its static angles, or 'active' (with its controls)."""
    out = {}
    controls = result.groups.get("controls", ())
    for comp in result.components:
        if comp["kind"] != "device":
            continue
        name = comp["name"]
        ctrls = [c.split(".", 1)[1] for c in controls if c.startswith(name + ".")]
        params = [p for p in result.parameters if p.name.startswith(name + ".")]
        if ctrls:
            text = "active" if len(ctrls) == 1 else "active (" + ", ".join(ctrls) + ")"
            if params:
                text += ", " + ", ".join(f"{p.name.split('.', 1)[1]} {p.value:.3f}" for p in params)
        else:
            text = ", ".join(f"{p.value:.3f}" for p in params) if params else "-"
        out[name] = text
    return out


def _setting(r: Result, name: str) -> float | None:
    """A Table 7 parameter's value; None when the run lacks it or an active system sets it over
    the lap in its place (then it is a channel, not a setting)."""
    p = next((p for p in r.parameters if p.name == name), None)
    return None if p is None or SET_BY in p.description else p.value


def comparison(results: Sequence[tuple[str, Result]]) -> dict:
    """Table 6 and Table 7 as plain data: lap and sector times, deltas to the first (run minus the
    first: negative is faster, :mod:`aerokit.core.results.sign`), setup."""
    if not results:
        return {"table6": [], "table7": []}
    base = results[0][1]
    t6, t7 = [], []
    for label, r in results:
        t6.append({"configuration": label, "devices": device_settings(r), "sector_times_s": list(r.sector_times),
                   "laptime_s": r.laptime, "delta_s": difference(r.laptime, base.laptime),
                   "delta_percent": percent_difference(r.laptime, base.laptime),
                   "success": r.success, "iterations": r.solver.iterations, "wall_time_s": r.solver.wall_time,
                   "status": r.solver.return_status})
        t7.append({"configuration": label, **{k: _setting(r, k) for k in SETUP_PARAMETERS}})
    return {"table6": t6, "table7": t7}
