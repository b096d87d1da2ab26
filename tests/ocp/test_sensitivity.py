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
