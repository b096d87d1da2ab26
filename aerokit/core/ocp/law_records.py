"""What a solved lap records of each control law (docs/control-laws.md): the law, drawn over the
one or two signals that move it most across the lap (the others held at their lap medians), with
how closely the control follows it, so that a result file shows the law without its plugin.

The drawing is sampled here, from the law's own basis and the solved weights; the operating
points are the result's channels ``<device>.law.<signal>`` (the signals as the law read them).
"""

from __future__ import annotations

import numpy as np

from ..contract.laws import basis_matrix
from .governed import PREFIX, Governed

#: points of a drawn curve, and per axis of a drawn surface
CURVE_POINTS, SURFACE_POINTS = 61, 31


def law_records(devices, trajectory, parameters) -> tuple[dict, ...]:
    """One record per commanded control of each governed device in ``devices``: ``device``,
    ``control``, ``form``, ``unit``, ``inputs``, ``weights`` (count), ``fixed``, ``axes`` (the
    drawn signals), ``held`` (the others at their medians, text), ``grid_0``/``grid_1`` and
    ``values`` (the law over them), and ``follow_rms``/``follow_max``: the gap between the control
    and the law's command over every point (zero where the law holds, at the first point of each
    interval; between them the control keeps its own interpolation)."""
    values = {p.name: p.value for p in parameters}
    out = []
    for dev in devices:
        if not isinstance(dev, Governed):
            continue
        for control, law in dev.laws.items():
            w = np.array([values[f"{dev.name}.{n}"] for n in dev.weight_names(control)])
            signals = {k: np.asarray(trajectory[f"{dev.name}.{PREFIX}.{k}"].values, float) for k in law.inputs()}
            gap = (np.asarray(trajectory[f"{dev.name}.{control}"].values, float)
                   - np.asarray(trajectory[f"{dev.name}.{PREFIX}.{control}"].values, float))
            rec = {"device": dev.name, "control": control, "form": dev.law_config.form, "unit": law.control.unit,
                   "inputs": list(law.inputs()), "weights": int(w.size), "fixed": bool(dev.law_config.fixed),
                   "follow_rms": float(np.sqrt(np.mean(gap ** 2))), "follow_max": float(np.max(np.abs(gap)))}
            rec.update(_drawing(law, signals, w))
            out.append(rec)
    return tuple(out)


def _drawing(law, signals: dict[str, np.ndarray], w: np.ndarray) -> dict:
    """The law over its one or two most effective signals, the rest at their lap medians."""
    names = list(signals)
    if not names:
        return {"axes": [], "held": "", "values": np.array([float(basis_matrix(law, {})[0] @ w)])}
    median = {k: float(np.median(v)) for k, v in signals.items()}
    span = {k: (float(np.min(v)), float(np.max(v)) if np.ptp(v) > 0 else float(np.min(v)) + 1e-6)
            for k, v in signals.items()}

    def evaluate(grids: dict[str, np.ndarray]) -> np.ndarray:
        n = next(iter(grids.values())).size
        full = {k: grids.get(k, np.full(n, median[k])) for k in names}
        return basis_matrix(law, full) @ w

    effect = {k: float(np.ptp(evaluate({k: np.linspace(*span[k], CURVE_POINTS)}))) for k in names}
    axes = sorted(names, key=lambda k: -effect[k])[:2]
    held = ", ".join(f"{k} = {median[k]:.4g}" for k in names if k not in axes)
    if len(axes) == 1:
        g0 = np.linspace(*span[axes[0]], CURVE_POINTS)
        return {"axes": axes, "held": held, "grid_0": g0, "values": evaluate({axes[0]: g0})}
    g0, g1 = (np.linspace(*span[k], SURFACE_POINTS) for k in axes)
    m0, m1 = np.meshgrid(g0, g1, indexing="ij")
    vals = evaluate({axes[0]: m0.ravel(), axes[1]: m1.ravel()}).reshape(m0.shape)
    return {"axes": axes, "held": held, "grid_0": g0, "grid_1": g1, "values": vals}
