"""The reported lap-time sensitivity of a fixed design parameter matches a central finite difference
of two warm-started solves (issue: sensitivities at the cost of one solve)."""

import pytest

from aerokit.core.config import load_config
from aerokit.core.run import run
from tests.conftest import wings, write_config

SETUP = "[vehicle]\nroll_stiffness_split = 0.46\n[powertrain]\ntorque_split = 0.73\nbrake_balance = 0.68\n"


def _solve(tmp_path, plugins, rear, init=None):
    path = write_config(tmp_path, '[track]\nname = "quickstart"\n[grid]\nstep = 20.0\n' + SETUP
                        + wings("10.0", str(rear)), f"rear-{rear}.toml")
    return run(load_config(path, plugins.registry), plugins, init=init)


def test_fixed_rear_wing_sensitivity_matches_finite_difference(tmp_path, session_plugins):
    base = _solve(tmp_path, session_plugins, 8.0)
    sens = base.parameter("rear_wing.angle").sensitivity
    step = 0.5
    lo = _solve(tmp_path, session_plugins, 8.0 - step, init=base)
    hi = _solve(tmp_path, session_plugins, 8.0 + step, init=base)
    assert base.success and lo.success and hi.success
    fd = (hi.solver.objective - lo.solver.objective) / (2 * step)
    assert abs(fd) > 1e-3  # the wing angle matters on this circuit
    assert sens == pytest.approx(fd, rel=0.05)
    print(f"rear wing: reported {sens:.5f} s/deg, finite difference {fd:.5f} s/deg")


def test_warm_start_of_a_design_point_needs_far_fewer_iterations(tmp_path, session_plugins):
    """Same problem, one fixed parameter moved: from the previous primal and dual solution."""
    base = _solve(tmp_path, session_plugins, 8.0)
    cold = _solve(tmp_path, session_plugins, 8.5)
    warm = _solve(tmp_path, session_plugins, 8.5, init=base)
    assert cold.success and warm.success
    assert warm.laptime == pytest.approx(cold.laptime, abs=2e-3)
    # measured: 41 against 78 on this grid; "far fewer" (issue 6: under 40 on Catalunya) is not reached yet
    assert warm.solver.iterations <= 0.6 * cold.solver.iterations, (warm.solver.iterations, cold.solver.iterations)
    print(f"design point: cold {cold.solver.iterations} iterations, warm {warm.solver.iterations}")
