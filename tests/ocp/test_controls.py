"""Control parametrisation inside an interval: piecewise constant (U_k) or linear (U_k -> U_k+1).

With constant controls the lap time converges only to first order in the step; linear controls
remove most of that error at the same grid (the figures: BENCHMARKS.md, grid study).
"""

import numpy as np
import pytest

from aerokit.core.ocp.build import build_problem
from aerokit.core.studies.run import run
from tests.conftest import quickstart_config


def _cfg(tmp_path, plugins, controls, step=20.0):
    return quickstart_config(tmp_path, plugins, controls, f'controls = "{controls}"\n', step=step)


def test_linear_controls_interpolate_between_mesh_values(tmp_path, plugins):
    prob = build_problem(_cfg(tmp_path, plugins, "linear"), plugins)
    N, nu, tau = prob.layout.N, prob.layout.nu, prob.collocation.tau
    u = np.arange(nu * N, dtype=float).reshape(nu, N) ** 2
    uc = prob.controls_at_colloc(u)
    k = 3
    assert uc[:, k, 1] == pytest.approx((1 - tau[1]) * u[:, k] + tau[1] * u[:, k + 1])
    assert uc[:, N - 1, 0] == pytest.approx((1 - tau[0]) * u[:, N - 1] + tau[0] * u[:, 0])  # periodic lap
    const = build_problem(_cfg(tmp_path, plugins, "constant"), plugins)
    assert np.array_equal(const.controls_at_colloc(u)[:, k, 2], u[:, k])
    # controls-only path rows (drive/brake exclusivity) now vary inside the interval: one row per point
    assert prob.n_g - const.n_g == 2 * N


def test_linear_controls_cut_the_discretisation_error(tmp_path, session_plugins):
    """Same grid, same model: the re-integrated dynamics (IDAS, same control interpolation) agree
    far better with the collocation solution, and the lap is faster (both converge from above)."""
    res = {c: run(_cfg(tmp_path, session_plugins, c), session_plugins) for c in ("constant", "linear")}
    assert all(r.success for r in res.values())
    lin, con = res["linear"], res["constant"]
    assert lin.checks["dynamics_defect"] < 0.3 * con.checks["dynamics_defect"]
    assert lin.laptime < con.laptime - 0.2  # BENCHMARKS.md, grid study: over half a second at 20 m
    # linear controls really vary inside an interval: the steering at collocation points is not stepwise
    delta = lin["delta"].reshape(-1, 3)
    assert np.mean(np.ptp(delta, axis=1) > 1e-6) > 0.5
    print(f"20 m: constant {con.laptime:.3f} s (defect {con.checks['dynamics_defect']:.3g}), "
          f"linear {lin.laptime:.3f} s (defect {lin.checks['dynamics_defect']:.3g})")
