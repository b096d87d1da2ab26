"""Lap-time sensitivities to configuration values (mass, friction, drag, ...) at the optimum.

By the envelope theorem, at a KKT point (x*, lambda*) of min f(x; theta) s.t. b_lo(theta) <= g(x; theta)
<= b_hi(theta) and bounds on x, the optimal value changes with a model value theta as

    dV/dtheta = df/dtheta + sum_i lam_g,i d(g_i - b_i)/dtheta + sum_j lam_x,j d(x_j - bx_j)/dtheta

with x* and lambda* held fixed and b the active bound of each row. This is what CasADi returns as
``lam_p`` when theta is an NLP parameter. aerokit's config values are plain numbers inside the
plugins (which keeps plugins free of NLP symbols), so the partial derivative is taken here by a
central difference of that Lagrangian: the problem is rebuilt at theta +- eps and evaluated at
the same physical point -- two function evaluations, no re-solve. Coupled values (total mass
with sprung mass) are perturbed together: "vehicle.mass+vehicle.sprung_mass".
"""

from __future__ import annotations

import copy
import math
import tempfile
from pathlib import Path

import attrs
import numpy as np

from ..config.load import RunConfig, load_config, lookup, set_key
from ..contract.errors import ConfigError
from ..config.tomlwrite import dumps


@attrs.frozen(kw_only=True)
class ValueSensitivity:
    """d(objective)/d(value) at the optimum, in s per unit of the value (objective = lap time + regularisation)."""

    key: str  # config key path ("a+b": both changed by the same amount)
    value: float  # the (first) value at the optimum
    sensitivity: float  # s per unit
    step: float  # the absolute step of the central difference
    error: str = ""  # why it could not be computed (sensitivity is then nan)


def config_value(cfg: RunConfig, key: str):
    """The number at ``key``; ``aero.nominal.X`` falls back to the aero map's body coefficient."""
    val = lookup(cfg.data, key)
    if val is None and key.startswith("aero.nominal.") and cfg.aero_map is not None:
        from ..contract.aero import PolynomialAeroMap

        val = getattr(PolynomialAeroMap.load(cfg.aero_map).nominal, key.rsplit(".", 1)[1], None)
    return val


def perturbed_configs(cfg: RunConfig, registry, key: str, tmp: Path) -> tuple[float, float, RunConfig, RunConfig]:
    """(value, eps, cfg at value + eps, cfg at value - eps); ConfigError if the change is not a valid config."""
    parts = key.split("+")
    values = []
    for part in parts:
        v = config_value(cfg, part)
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ConfigError(f"{cfg.source}: sensitivities.values: {part} is not a number here (got {v!r})",
                              source=cfg.source)
        values.append(float(v))
    eps = cfg.sensitivity_step * max(max(abs(v) for v in values), 1e-3)
    out = []
    for sign in (+1, -1):
        data = copy.deepcopy(cfg.data)
        data.pop("sensitivities", None)
        for part, v in zip(parts, values):
            set_key(data, part, v + sign * eps)
        path = tmp / f"{'plus' if sign > 0 else 'minus'}-{abs(hash(key))}.toml"
        path.write_text(dumps(data), encoding="utf-8")
        try:
            out.append(load_config(path, registry))
        except ConfigError as exc:
            hint = ("; change coupled values together, e.g. vehicle.mass+vehicle.sprung_mass" if len(parts) == 1
                    else "")
            raise ConfigError([f"{cfg.source}: sensitivities.values: changing {key} by {sign * eps:+.3g} makes the "
                               f"configuration invalid{hint}:"] + [p.split(": ", 1)[-1] for p in exc.problems],
                              source=cfg.source) from None
    return values[0], eps, out[0], out[1]


def check_sensitivity_keys(cfg: RunConfig, registry) -> None:
    """Raise ConfigError before any solve if a requested sensitivity cannot be computed."""
    with tempfile.TemporaryDirectory(prefix="aerokit-sens-") as tmp:
        for key in cfg.sensitivities:
            perturbed_configs(cfg, registry, key, Path(tmp))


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
    from .run import build_problem

    out = []
    with tempfile.TemporaryDirectory(prefix="aerokit-sens-") as tmp:
        for key in cfg.sensitivities:
            try:
                value, eps, plus, minus = perturbed_configs(cfg, plugins.registry, key, Path(tmp))
                terms = []
                for c in (plus, minus):
                    p = build_problem(c, plugins)
                    if (p.n_w, p.n_g) != (prob.n_w, prob.n_g):
                        raise ConfigError(f"{key} changes the problem's size ({prob.n_w} -> {p.n_w} variables): "
                                          "it is not a model value (e.g. the grid step)")
                    terms.append(_lagrangian_terms(p, w_phys, lam_x, lam_g))
                sens = (terms[0] - terms[1]) / (2 * eps)
                out.append(ValueSensitivity(key=key, value=value, sensitivity=sens, step=eps))
            except ConfigError as exc:
                out.append(ValueSensitivity(key=key, value=math.nan, sensitivity=math.nan, step=math.nan,
                                            error=str(exc)))
    return tuple(out)
