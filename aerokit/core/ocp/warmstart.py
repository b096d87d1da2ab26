"""Starting a solve from a previous result (``aerokit run --init``).

Same problem structure (same mesh points and variables): the previous decision vector and
multipliers are used as they are. Otherwise states, controls and algebraics are interpolated over distance
(as a fraction of the lap, so a different track length works too) and the solve starts cold
from that primal point.
"""

from __future__ import annotations

import numpy as np

from .assembler import NLPProblem
from .states import integrate_free_states
from ..contract.errors import ResultFileError
from ..results.record import Result


def warm_start_vector(prob: NLPProblem, init: Result):
    """(w0 scaled, lam_x0 or None, lam_g0 or None) for ``prob`` from ``init``. A result whose
    file cannot be verified (format 1.0: no checksum covers its attributes) is refused."""
    if getattr(init, "unverified", ""):
        raise ResultFileError(f"{init.source}: cannot be verified ({init.unverified}); --init needs a result "
                              "file of format 1.1 or later: solve that run again with this aerokit")
    ws = init.warm_start
    w, lam_x, lam_g = ws.get("w"), ws.get("lam_x"), ws.get("lam_g")
    mesh_old = np.asarray(init.mesh.get("s", ()), float)
    same_mesh = mesh_old.shape == prob.s_mesh.shape and np.allclose(mesh_old, prob.s_mesh, rtol=0, atol=1e-6)
    if (w is not None and w.size == prob.n_w and same_mesh and lam_x is not None and lam_x.size == prob.n_w
            and lam_g is not None and lam_g.size == prob.n_g):
        return (np.clip(w / prob.scale, prob.lbx, prob.ubx), lam_x, lam_g)
    model, lay = prob.model, prob.layout
    L_old, L_new = init.track.length, prob.mesh.length
    s_old = init.s / L_old

    def interp(name, s_new, fallback):
        if name not in init.trajectory:
            return np.full(np.shape(s_new), fallback)
        return np.interp(s_new / L_new, s_old, init.trajectory[name].values, period=1.0)

    N, d = lay.N, lay.d
    xm = np.vstack([interp(v.name, prob.s_mesh[:N], v.initial) for v in model.states])
    xc = np.stack([np.vstack([interp(v.name, prob.s_colloc[j], v.initial) for v in model.states])
                   for j in range(d)])
    zc = np.stack([np.vstack([interp(a.name, prob.s_colloc[j], 0.0) for a in model.algebraics]) for j in range(d)])
    # a constant control stands for its interval (sample it mid-interval); a linear one is a mesh-point value
    s_u = prob.s_mesh[:N] if prob.controls == "linear" else prob.mesh.points([0.5])[0]
    u = np.vstack([interp(c.name, s_u, c.initial) for c in model.controls])
    old = {p.name: p.value for p in init.parameters}
    p = np.array([old.get(q.name, q.value) for q in model.parameters], float)
    for i, q in enumerate(model.parameters):
        if not q.optimise:
            p[i] = q.value
    missing = [v.name for v in model.states if v.name not in init.trajectory]
    if len(missing) == len(model.states):
        raise ResultFileError("the --init result shares no states with this problem")
    w_phys = lay.pack(xm, xc, zc, u, p)
    # a free state the older result lacks (e.g. a battery's energy): integrated from its start
    w_phys = integrate_free_states(prob, w_phys, only=set(missing))
    return np.clip(w_phys / prob.scale, prob.lbx, prob.ubx), None, None
