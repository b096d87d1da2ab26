"""Physics guard rails: re-integration between the nodes finds a wrong state and reports clean ones."""

import numpy as np

from aerokit.core.checks import TOLERANCES, Checks, solution_checks
from aerokit.core.config import load_config
from aerokit.core.run import build_problem
from tests.conftest import wings, write_config


def _problem(tmp_path, plugins):
    cfg_path = write_config(tmp_path, '[track]\nname = "quickstart"\n[grid]\nstep = 20.0\n'
                            + wings("{ optimise = true, min = 0.0, max = 10.0, value = 10.0 }",
                                    "{ optimise = true, min = 0.0, max = 30.0, value = 8.0 }"))
    return build_problem(load_config(cfg_path, plugins.registry), plugins)


def test_checks_are_recorded_and_the_defect_shrinks_with_the_step(tmp_path, session_plugins, quick_result):
    from aerokit.core.run import run

    ch = quick_result.checks  # 20 m step
    assert ch["grip_usage"] <= TOLERANCES["grip_usage"] and ch["min_wheel_load_N"] > 0
    assert ch["integration_failures"] == 0 and ch["edge_violation_m"] < 1e-3
    cfg_path = write_config(tmp_path, '[track]\nname = "quickstart"\n[grid]\nstep = 10.0\n' + wings())
    fine = run(load_config(cfg_path, session_plugins.registry), session_plugins).checks
    assert fine["dynamics_defect"] < 0.6 * ch["dynamics_defect"]
    assert not [w for w in Checks.from_dict(fine).warnings() if "grip" in w or "edge" in w or "load" in w]


def test_a_wrong_mesh_state_is_found_where_it_is(tmp_path, session_plugins, quick_result):
    prob = _problem(tmp_path, session_plugins)
    w = quick_result.warm_start["w"].copy()
    k = 20
    w[prob.layout.x(k, 0)] += 10.0  # 10 m/s too fast at one mesh point
    ch = solution_checks(prob, w, quick_result.s, quick_result.trajectory)
    assert ch.dynamics_defect > 0.15 and ch.dynamics_defect_state in ("vx", "vy")
    # found in the interval that should end at the wrong state, or the one that starts from it
    assert np.isclose(ch.dynamics_defect_s, prob.s_mesh[[k - 1, k]]).any()
    assert any("re-integrated" in msg for msg in ch.warnings())
