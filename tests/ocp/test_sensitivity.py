"""The reported lap-time sensitivity of a fixed design parameter matches a central finite difference
of two warm-started solves (issue: sensitivities at the cost of one solve)."""

import pytest

from aerokit.core.config.load import load_config
from aerokit.core.studies.run import run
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


@pytest.mark.slow
def test_warm_start_of_a_design_point_needs_far_fewer_iterations(tmp_path, session_plugins):
    """Same problem, one fixed parameter moved: from the previous primal and dual solution."""
    base = _solve(tmp_path, session_plugins, 8.0)
    cold = _solve(tmp_path, session_plugins, 8.5)
    warm = _solve(tmp_path, session_plugins, 8.5, init=base)
    assert cold.success and warm.success
    assert warm.laptime == pytest.approx(cold.laptime, abs=2e-3)
    # about half the iterations on this grid (BENCHMARKS.md, warm start, has Catalunya's figures)
    assert warm.solver.iterations <= 0.6 * cold.solver.iterations, (warm.solver.iterations, cold.solver.iterations)
    print(f"design point: cold {cold.solver.iterations} iterations, warm {warm.solver.iterations}")


VALUE_KEYS = {  # key: (step of the finite difference, TOML that sets the perturbed value)
    "tyre.mu0": (0.02, lambda v: f"[tyre]\nmu0 = {v}\n"),
    "aero.nominal.CD": (0.02, lambda v: f"[aero]\nnominal = {{ CD = {v} }}\n"),
    "vehicle.mass+vehicle.sprung_mass": (15.0, lambda v: f"mass = {v}\nsprung_mass = {v - 190.0}\n"),
}


@pytest.mark.slow
def test_config_value_sensitivities_match_finite_differences(tmp_path, session_plugins):
    """Friction, drag and mass: d(objective)/d(value) from the multipliers (no re-solve) against a
    central difference of two warm-started solves at value -/+ step."""
    body = '[track]\nname = "quickstart"\n[grid]\nstep = 20.0\n' + SETUP + wings("10.0", "8.0")
    sens_toml = "[sensitivities]\nvalues = [" + ", ".join(f'"{k}"' for k in VALUE_KEYS) + "]\n"
    base = run(load_config(write_config(tmp_path, body + sens_toml, "base.toml"), session_plugins.registry),
               session_plugins)
    assert base.success
    reported = {v.key: v for v in base.value_sensitivities}
    assert set(reported) == set(VALUE_KEYS)
    base_values = {"tyre.mu0": 1.41, "aero.nominal.CD": 0.346, "vehicle.mass+vehicle.sprung_mass": 1565.0}
    for key, (step, toml) in VALUE_KEYS.items():
        v = reported[key]
        assert v.error == "" and v.value == pytest.approx(base_values[key])
        obj = []
        for sign in (-1, 1):
            extra = toml(base_values[key] + sign * step)
            text = body.replace("[vehicle]\n", "[vehicle]\n" + extra) if key.startswith("vehicle.") else body + extra
            path = write_config(tmp_path, text, f"{key.replace('+', '_')}{sign:+d}.toml")
            r = run(load_config(path, session_plugins.registry), session_plugins, init=base)
            assert r.success
            obj.append(r.solver.objective)
        fd = (obj[1] - obj[0]) / (2 * step)
        print(f"{key}: reported {v.sensitivity:.5g} s/unit, finite difference {fd:.5g} s/unit")
        assert v.sensitivity == pytest.approx(fd, rel=0.05)
    # signs a vehicle-dynamics engineer expects: more grip faster, more drag and mass slower
    assert reported["tyre.mu0"].sensitivity < 0 < reported["aero.nominal.CD"].sensitivity
    assert reported["vehicle.mass+vehicle.sprung_mass"].sensitivity > 0
