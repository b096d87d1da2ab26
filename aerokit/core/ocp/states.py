"""Component states (a battery's energy, an actuator's temperature) in the transcribed problem:
how each closes over the lap, its end bounds, the checks before a solve, its part of the initial
guess, and what a failed solve says about it.

A component declares its states as :class:`~aerokit.core.contract.variables.StateSpec` records
and their time derivatives through ``state_rates``; the model appends them to the chassis
states (:class:`~.model.VehicleModel`). A periodic state ends where it starts, like the chassis
states. A free state starts at ``start`` (fixed at the first mesh point) and ends within
[``end_lower``, ``end_upper``]: the transcription gives it an end-value row in place of the
lap's last continuity row (:meth:`~.transcription.DirectCollocation.end_rows`), bounded here.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from ..contract.errors import InfeasibleProblem
from ..contract.variables import StateSpec

if TYPE_CHECKING:
    from .assembler import NLPProblem
    from .layout import Layout
    from .model import VehicleModel


def shown(x: StateSpec, value: float) -> str:
    """A value of state ``x`` as reports show it (its display unit and scale)."""
    if x.display_unit:
        return f"{value * x.display_scale:.4g} {x.display_unit}"
    return f"{value:.4g} {x.unit}"


def free_states(model: "VehicleModel") -> dict[int, StateSpec]:
    """{state index: spec} of the free component states."""
    return {model.variables.index("x", x.name): x for x in model.component_states if not x.periodic}


def periodic_mask(model: "VehicleModel") -> np.ndarray:
    """(nx,) which states close periodically: the chassis states and the periodic component states."""
    mask = np.ones(model.variables.size("x"), bool)
    mask[list(free_states(model))] = False
    return mask


def check_end_bounds(model: "VehicleModel", length: float) -> None:
    """Refuse a free state whose end bound no lap can meet (its least rise over the lap), before any solve."""
    for x in free_states(model).values():
        least = x.start + x.least_rise_per_metre * length
        if least > x.end_upper:
            raise InfeasibleProblem(
                f"no lap can meet the end bound of {x.name} ({x.description or 'a component state'}): it ends at "
                f"most at {shown(x, x.end_upper)}" + (f" ({x.bound_key})" if x.bound_key else "")
                + f", but any lap of this {length:.0f} m track needs at least {shown(x, least - x.start)} "
                "(nothing was solved)")


def close_free_states(lbx: np.ndarray, ubx: np.ndarray, lbg: np.ndarray, ubg: np.ndarray, lay: "Layout",
                      model: "VehicleModel", end_rows: Mapping[int, int], scale: np.ndarray) -> None:
    """Bound, in place, each free component state: its start value at the first mesh point, its end
    value (the row -X_end / scale of :meth:`DirectCollocation.end_rows`) within its end bounds."""
    for i, spec in free_states(model).items():
        j = lay.x(0, i)
        lbx[j] = ubx[j] = spec.start
        row = end_rows[i]
        lbg[row], ubg[row] = -spec.end_upper / scale[j], -spec.end_lower / scale[j]


def integrate_free_states(prob: "NLPProblem", w_phys: np.ndarray, passes: int = 2,
                          only: set[str] | None = None) -> np.ndarray:
    """``w_phys`` (physical) with each free component state (or those named in ``only``)
    integrated along the lap from its start value, through the model's own rates at the rest of
    ``w_phys``: per interval X_k+1 = X_k + h sum_j B_j x'_j and Xc_j = X_k + h sum_r A_jr x'_r (the
    collocation quadrature). ``passes`` > 1 re-evaluates rates that depend on the state itself."""
    lay, col = prob.layout, prob.collocation
    free = [(i, x) for i, x in free_states(prob.model).items() if only is None or x.name in only]
    if not free:
        return w_phys
    N, d, nx, nz, nu = lay.N, lay.d, lay.nx, lay.nz, lay.nu
    data = prob.colloc_data()
    fn = prob.point.mapped(N * d)
    h = prob.mesh.h
    for _ in range(passes):
        parts = lay.unpack(w_phys)
        xc = parts["xc"].transpose(1, 2, 0).reshape(nx, N * d)  # interval-major: (k, j)
        zc = parts["z"].transpose(1, 2, 0).reshape(nz, N * d)
        uc = prob.controls_at_colloc(parts["u"]).reshape(nu, N * d)
        rates = np.array(fn(xc, uc, zc, np.tile(parts["p"][:, None], (1, N * d)), data)[0]).reshape(nx, N, d)
        for i, spec in free:
            f = rates[i]  # (N, d) per metre
            x0 = spec.start + np.concatenate([[0.0], np.cumsum(h * (f @ col.B))[:-1]])
            parts["x"][i] = x0
            parts["xc"][:, i, :] = x0[None, :] + h[None, :] * (col.A @ f.T)
        w_phys = lay.pack(parts["x"], parts["xc"], parts["z"], parts["u"], parts["p"])
    return w_phys


def end_bound_violations(model: "VehicleModel", mesh: Mapping[str, np.ndarray]) -> list[str]:
    """For a failed solve: each free component state that ends outside its end bounds, in words
    (``mesh``: the states at the mesh points, the lap's end last)."""
    out = []
    for x in free_states(model).values():
        end = float(mesh[x.name][-1])
        tol = 1e-3 * x.scale
        if end > x.end_upper + tol or end < x.end_lower - tol:
            bound = x.end_upper if end > x.end_upper else x.end_lower
            out.append(f"{x.name} ({x.description}) ends at {shown(x, end)}, beyond its end bound "
                       f"{shown(x, bound)}" + (f" ({x.bound_key})" if x.bound_key else "")
                       + ": the bound may be out of reach of any lap")
    return out


def state_records(model: "VehicleModel") -> tuple[dict, ...]:
    """What the result file keeps of each component state: its closure, start, bounds and end
    bounds, and the configuration key that set the end bounds."""
    return tuple({"name": x.name, "unit": x.unit, "closure": x.closure, "start": x.start, "lower": x.lower,
                  "upper": x.upper, "end_lower": x.end_lower, "end_upper": x.end_upper, "bound_key": x.bound_key,
                  "display_unit": x.display_unit, "display_scale": x.display_scale, "description": x.description}
                 for x in model.component_states)
