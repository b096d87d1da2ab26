"""Design parameters of a result as table rows (plain data for the console summary, JSON and the
HTML report): how each was set, whether an optimised one ended at a bound, and what its lap-time
sensitivity means.

A parameter's ``sensitivity`` is d(objective)/d(value) from the bound multipliers
(:class:`aerokit.core.results.Parameter`): for a fixed parameter the effect of changing it, for an
optimised one at a bound the effect of moving that bound, and zero (to the solver's tolerance) for
an optimised one inside its bounds.
"""

from __future__ import annotations

import math

from aerokit.core.results.record import Parameter, Result

#: an optimised value closer to a bound than this share of its range (upper - lower; of the
#: bound's size, at least 1, when the range is open) is at that bound: an interior-point solver
#: stops a little inside an active bound, by more than a fixed absolute tolerance allows
BOUND_TOLERANCE = 1e-4


def bound_reached(p: Parameter) -> str | None:
    """``"lower"`` or ``"upper"`` when the optimised parameter ``p`` ended at that bound, else None."""
    if not p.optimised:
        return None
    span = p.upper - p.lower
    for side, bound in (("lower", p.lower), ("upper", p.upper)):
        if not math.isfinite(bound):
            continue
        scale = span if math.isfinite(span) and span > 0 else max(1.0, abs(bound))
        if abs(p.value - bound) <= BOUND_TOLERANCE * scale:
            return side
    return None


def parameter_rows(result: Result) -> list[dict]:
    """One row per design parameter: ``name``, ``value``, ``unit``, ``setting`` (how it was set),
    ``bound`` (the bound it ended at, or None), ``sensitivity`` (s per unit; NaN when it means
    nothing: an optimised parameter inside its bounds, or none was computed) and ``of`` (what the
    sensitivity is of: "the value" or "the upper bound"/"the lower bound")."""
    rows = []
    for p in result.parameters:
        bound = bound_reached(p)
        meaningful = (not p.optimised or bound is not None) and p.sensitivity == p.sensitivity
        rows.append({"name": p.name, "value": p.value, "unit": p.unit, "description": p.description,
                     "setting": f"optimised in [{p.lower:g}, {p.upper:g}]" if p.optimised else "fixed",
                     "bound": bound, "sensitivity": p.sensitivity if meaningful else float("nan"),
                     "of": "" if not meaningful else f"the {bound} bound" if bound else "the value"})
    return rows


def format_value(value: float, unit: str) -> str:
    """A parameter value as the tables show it."""
    return f"{value:.3f}" if unit in ("-", "deg") else f"{value:.4g}"


def sensitivity_text(row: dict) -> str:
    """The sensitivity cell of a :func:`parameter_rows` row (plain text)."""
    if row["sensitivity"] != row["sensitivity"]:
        return "0 (optimum inside the bounds)" if row["setting"] != "fixed" else "not computed"
    per = f"s/{row['unit']}" if row["unit"] and row["unit"] not in ("-", "1") else "s per unit"
    return f"{row['sensitivity']:+.3g} {per} (of {row['of']})"
