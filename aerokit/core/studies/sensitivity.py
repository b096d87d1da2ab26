"""Lap-time sensitivities to configuration values (mass, friction, drag, ...) at the optimum.

By the envelope theorem, at a KKT point (x*, lambda*) of min f(x; theta) s.t. b_lo(theta) <= g(x; theta)
<= b_hi(theta) and bounds on x, the optimal value changes with a model value theta as

    dV/dtheta = df/dtheta + sum_i lam_g,i d(g_i - b_i)/dtheta + sum_j lam_x,j d(x_j - bx_j)/dtheta

with x* and lambda* held fixed and b the active bound of each row. This is what CasADi returns as
``lam_p`` when theta is an NLP parameter. aerokit's config values are plain numbers inside the
plugins (which keeps plugins free of NLP symbols), so the partial derivative is taken here by a
central difference of that Lagrangian: the problem is rebuilt at theta +- eps (configurations
derived in memory, :func:`~aerokit.core.config.load.perturbed_configs`) and evaluated at
the same physical point -- two function evaluations, no re-solve. Coupled values (total mass
with sprung mass) are perturbed together: "vehicle.mass+vehicle.sprung_mass".
"""

from __future__ import annotations

import math

import numpy as np

from ..config.defaults import value_unit
from ..config.load import RunConfig, perturbed_configs
from ..contract.errors import ConfigError
from ..ocp.build import build_problem
from ..results.record import ValueSensitivity


def _lagrangian_terms(prob, w_phys: np.ndarray, lam_x: np.ndarray, lam_g: np.ndarray) -> float:
    """f + sum lam_g (g - active bound) + sum lam_x (x - active bound) of ``prob`` at the physical point."""
    ev = prob.structured.evaluator(compile_code=False)
    w = w_phys / prob.scale
    f, g = ev.f_g(w)
    bg = np.where(lam_g > 0, prob.ubg, prob.lbg)
    bx = np.where(lam_x > 0, prob.ubx, prob.lbx)
    act_g = np.isfinite(bg) & (lam_g != 0)
    act_x = np.isfinite(bx) & (lam_x != 0)
    return float(f + np.sum(lam_g[act_g] * (g[act_g] - bg[act_g])) + np.sum(lam_x[act_x] * (w[act_x] - bx[act_x])))


def value_sensitivities(cfg: RunConfig, plugins, prob, w_phys: np.ndarray, lam_x: np.ndarray,
                        lam_g: np.ndarray) -> tuple[ValueSensitivity, ...]:
    """The sensitivity of every key in ``cfg.sensitivities`` at the solution (w_phys, lam_x, lam_g) of ``prob``."""
    out = []
    for key in cfg.sensitivities:
        try:
            if key.split(".", 1)[0] == "grid":
                raise ConfigError(f"{key} is a setting of the grid: it changes the problem, not a model value")
            value, eps, plus, minus = perturbed_configs(cfg, key)
            terms = []
            for c in (plus, minus):
                p = build_problem(c, plugins, mesh=prob.mesh)  # the solution's own mesh
                if (p.n_w, p.n_g) != (prob.n_w, prob.n_g):
                    raise ConfigError(f"{key} changes the problem's size ({prob.n_w} -> {p.n_w} variables): "
                                      "it is not a model value (e.g. the grid step)")
                terms.append(_lagrangian_terms(p, w_phys, lam_x, lam_g))
            sens = (terms[0] - terms[1]) / (2 * eps)
            out.append(ValueSensitivity(key=key, value=value, sensitivity=sens, step=eps,
                                        unit=value_unit(cfg, key) or ""))
        except ConfigError as exc:
            out.append(ValueSensitivity(key=key, value=math.nan, sensitivity=math.nan, step=math.nan,
                                        error=str(exc)))
    return tuple(out)
