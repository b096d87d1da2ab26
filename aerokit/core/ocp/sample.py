"""A solution evaluated along the lap: states, controls, algebraics and the model's outputs at
the collocation points, the time at each (the exact quadrature of S_f, Eq. 32), the sector
times, the lap integrals and the components' lap summaries, as the result records them."""

from __future__ import annotations

import numpy as np

from ..results.record import Parameter, Series, Solution
from .assembler import NLPProblem
from .law_records import law_records
from .states import state_records
from .summaries import integral_unit, lap_summaries


def sample_solution(prob: NLPProblem, w_phys: np.ndarray, lam_x: np.ndarray | None = None,
                    lam_g: np.ndarray | None = None) -> Solution:
    """The lap of the decision vector ``w_phys`` (physical): every channel at the collocation
    points ordered along the lap, the mesh states, the design parameters (with their lap-time
    sensitivities, -lam_x of each bound per physical unit, when the multipliers are given), the
    lap integrals and summaries. Its checks are the caller's (:mod:`.checks`)."""
    lay, model = prob.layout, prob.model
    parts = lay.unpack(w_phys)
    N, d = lay.N, lay.d
    xc = parts["xc"].transpose(1, 2, 0).reshape(lay.nx, N * d)  # interval-major: (k, j)
    zc = parts["z"].transpose(1, 2, 0).reshape(lay.nz, N * d)
    uc = prob.controls_at_colloc(parts["u"]).reshape(lay.nu, N * d)  # interval-major, like xc
    s = prob.s_colloc.T.reshape(-1)
    res = prob.point.mapped(N * d)(xc, uc, zc, np.tile(parts["p"][:, None], (1, N * d)), prob.colloc_data())
    outs = np.array(res[4])
    sf = np.array(res[1]).reshape(N, d)
    # time: exact quadrature of S_f inside each interval (Eq. 32), cumulative over the lap
    col = prob.collocation
    h = prob.mesh.h[:, None]
    t_int = h * sf @ col.B  # interval durations
    t_start = np.concatenate([[0.0], np.cumsum(t_int)])
    t = (t_start[:-1, None] + h * sf @ col.A.T).reshape(-1)
    traj: dict[str, Series] = {}
    groups: dict[str, list[str]] = {"states": [], "controls": [], "algebraics": [], "outputs": []}
    for i, sp in enumerate(model.states):
        traj[sp.name] = Series(values=xc[i], unit=sp.unit, description=sp.description)
        groups["states"].append(sp.name)
    for i, sp in enumerate(model.controls):
        traj[sp.name] = Series(values=uc[i], unit=sp.unit, description=sp.description)
        groups["controls"].append(sp.name)
    for i, sp in enumerate(model.algebraics):
        traj[sp.name] = Series(values=zc[i], unit=sp.unit, description=sp.description)
        groups["algebraics"].append(sp.name)
    for i, o in enumerate(prob.point.outputs):
        traj[o.name] = Series(values=outs[i], unit=o.unit, description=o.description)
        groups["outputs"].append(o.name)
    laptime = float(t_start[-1])
    mesh = {"s": prob.s_mesh.copy()}
    ends = prob.next_mesh_states(parts)[:, -1]  # the lap's end: the start again, or a free state's end
    for i, sp in enumerate(model.states):
        mesh[sp.name] = np.concatenate([parts["x"][i], ends[i:i + 1]])
    p_idx = [lay.p(i) for i in range(len(model.parameters))]
    sens = [float(-lam_x[j] / prob.scale[j]) if lam_x is not None else float("nan") for j in p_idx]
    params = tuple(Parameter.at_optimum(p, float(v), sv) for p, v, sv in zip(model.parameters, parts["p"], sens))
    integrals = lap_integrals(prob, traj)
    dt = prob.laptime_weights.T.reshape(-1) * traj["time_per_metre"].values
    return Solution(s=s, t=t, laptime=laptime, sector_times=sector_times(s, t, laptime, prob.track.length,
                                                                         tuple(prob.track.sectors)),
                    trajectory=traj, groups={k: tuple(v) for k, v in groups.items()}, mesh=mesh, parameters=params,
                    integrals=integrals, summaries=lap_summaries(prob.point.summaries, traj, integrals, mesh, dt),
                    component_states=state_records(model), laws=law_records(model.devices, traj, params),
                    warm_start={"w": w_phys, "lam_x": lam_x, "lam_g": lam_g, "scale": prob.scale})


def sector_times(s: np.ndarray, t: np.ndarray, laptime: float, length: float, sectors: tuple[float, ...]):
    """The time of each sector from the times ``t`` at the distances ``s`` (one sector: the lap)."""
    if not sectors:
        return (laptime,)
    ss = np.concatenate([[0.0], s, [length]])
    tt = np.concatenate([[0.0], t, [laptime]])
    marks = np.interp(np.array(sectors), ss, tt)
    edges = np.concatenate([[0.0], marks, [laptime]])
    return tuple(float(x) for x in np.diff(edges))


def lap_integrals(prob: NLPProblem, trajectory) -> dict[str, dict]:
    """The time integral over the lap of each output declared ``integrate``: the collocation quadrature
    of value * S_f over distance (exact for the collocation polynomials, as the lap time), and of its
    positive and negative parts. {name: {"net", "positive", "negative", "unit"}}."""
    weights = prob.laptime_weights.T.reshape(-1) * trajectory["time_per_metre"].values  # dt at each point
    out = {}
    for o in prob.point.outputs:
        if not o.integrate:
            continue
        y = trajectory[o.name].values
        out[o.name] = {"net": float(weights @ y), "positive": float(weights @ np.maximum(y, 0.0)),
                       "negative": float(weights @ np.minimum(y, 0.0)), "unit": integral_unit(o.unit),
                       "description": o.description}
    return out
