"""Physics guard rails: re-integration between the nodes finds a wrong state and reports clean ones."""

import numpy as np

from aerokit.core.ocp.checks import solution_checks
from aerokit.core.results.checks import TOLERANCES, Checks
from aerokit.core.config.load import load_config
from aerokit.core.ocp.build import build_problem
from tests.conftest import wings, write_config


def _problem(tmp_path, plugins):
    cfg_path = write_config(tmp_path, '[track]\nname = "quickstart"\n[grid]\nstep = 20.0\n'
                            + wings("{ optimise = true, min = 0.0, max = 10.0, value = 10.0 }",
                                    "{ optimise = true, min = 0.0, max = 30.0, value = 8.0 }"))
    return build_problem(load_config(cfg_path, plugins.registry), plugins)


def test_checks_are_recorded_and_the_defect_shrinks_with_the_step(tmp_path, session_plugins, quick_result):
    from aerokit.core.studies.run import run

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


def test_every_interval_failing_is_an_unknown_defect_and_no_valid_solution(tmp_path, session_plugins, quick_result,
                                                                            capsys, caplog):
    import logging
    import math

    prob = _problem(tmp_path, session_plugins)
    w = quick_result.warm_start["w"].copy()
    for k in range(prob.layout.N):
        w[prob.layout.x(k, 0)] = math.nan  # no interval can start
    with caplog.at_level(logging.DEBUG, logger="aerokit"):
        ch = solution_checks(prob, w, quick_result.s, quick_result.trajectory)
    assert ch.integration_failures == ch.intervals == prob.layout.N
    assert math.isnan(ch.dynamics_defect)  # unknown, not 0
    (reason,) = ch.invalid_reasons()
    assert reason.startswith(f"{prob.layout.N} of {prob.layout.N} intervals could not be re-integrated")
    assert not ch.valid and not any("re-integrated" in msg for msg in ch.warnings())
    # CasADi's complaint about each interval went to the log, not to the terminal
    err = capsys.readouterr().err
    assert "CasADi" not in err and "NaN detected" not in err
    logged = [r.getMessage() for r in caplog.records if r.name == "aerokit.checks"]
    assert sum("NaN detected" in m for m in logged) == prob.layout.N


def test_a_few_failing_intervals_are_a_warning_and_the_defect_is_that_of_the_others(tmp_path, session_plugins,
                                                                                    quick_result, capsys):
    prob = _problem(tmp_path, session_plugins)
    w = quick_result.warm_start["w"].copy()
    for k in range(10, 16):
        w[prob.layout.x(k, 0)] = -5.0  # driving backwards at six mesh points
    ch = solution_checks(prob, w, quick_result.s, quick_result.trajectory)
    assert 0 < ch.integration_failures <= 0.1 * ch.intervals
    assert ch.valid and f"{ch.integration_failures} interval(s) could not be re-integrated" in ch.warnings()
    assert 0.5 < ch.dynamics_defect < 10  # the intervals next to the failing ones
    err = capsys.readouterr().err
    assert "Newton" not in err and "At t" not in err and "CasADi" not in err


def test_the_study_car_on_the_quick_start_circuit_is_valid(quick_result):
    ch = Checks.from_dict(quick_result.checks)
    assert ch.valid and quick_result.valid and quick_result.success
    assert ch.intervals == quick_result.grid["intervals"]
    assert 0 < ch.min_wheel_load_N < ch.max_wheel_load_N < ch.tyre_load_max_N
    assert 1.0 < ch.min_friction < 1.41 + 0.6  # Eq. (14) between the heaviest and the lightest load
    assert 0 <= ch.min_grip_usage <= ch.grip_usage


def test_what_makes_a_solution_invalid():
    ok = dict(dynamics_defect=1e-3, dynamics_defect_state="vx", dynamics_defect_s=0.0, integration_failures=0,
              grip_usage=1.0, grip_usage_s=0.0, min_wheel_load_N=700.0, min_wheel_load_s=0.0, edge_violation_m=0.0,
              edge_violation_s=0.0, intervals=121, min_grip_usage=0.1, min_grip_usage_s=0.0,
              max_wheel_load_N=7500.0, max_wheel_load_s=0.0, min_friction=1.1, min_friction_s=0.0,
              tyre_load_min_N=0.0, tyre_load_max_N=8216.0)
    assert Checks(**ok).invalid_reasons() == []
    # the mass x10 car: friction negative, loads far beyond the range, grip usage negative everywhere
    heavy = Checks(**{**ok, "min_friction": -5.6, "max_wheel_load_N": 61878.0, "min_wheel_load_N": 17295.0,
                      "grip_usage": -0.007, "min_grip_usage": -0.99, "integration_failures": 121,
                      "dynamics_defect": float("nan")})
    reasons = heavy.invalid_reasons()
    assert len(reasons) == 3
    assert "friction coefficient falls to -5.6" in reasons[0] and "61.9 kN" in reasons[0]
    assert "grip usage is negative (-0.99)" in reasons[1] and "121 of 121 intervals" in reasons[2]
    # loads beyond the tyre's fitted range are a warning with where and by how much, not a reason
    assert any("61.9 kN at s = 0 m, 53.7 kN" in w and "extrapolated" in w for w in heavy.warnings())
    assert "a wheel load is negative (-20 N)" in Checks(**{**ok, "min_wheel_load_N": -20.0}).invalid_reasons()[0]
    # the grip limit of Eq. (40) broken at a collocation point by more than 0.1 % is not a lap
    assert Checks(**{**ok, "grip_usage": 1.0009}).valid
    assert "grip usage reaches 1.002" in Checks(**{**ok, "grip_usage": 1.002}).invalid_reasons()[0]
    # twelve of 121 intervals (just under a tenth) failing is a warning, thirteen make it invalid
    assert Checks(**{**ok, "integration_failures": 12}).valid
    assert not Checks(**{**ok, "integration_failures": 13}).valid
    # a result written before these checks existed is not judged
    old = {k: v for k, v in ok.items() if k in ("dynamics_defect", "dynamics_defect_state", "dynamics_defect_s",
                                                "integration_failures", "grip_usage", "grip_usage_s",
                                                "min_wheel_load_N", "min_wheel_load_s", "edge_violation_m",
                                                "edge_violation_s")}
    assert Checks.from_dict({**old, "integration_failures": 60}).valid


def test_the_intervals_reintegrate_the_same_in_one_thread_or_several(tmp_path, session_plugins, quick_result,
                                                                      monkeypatch):
    import math

    from aerokit.core.ocp.checks import reintegrate

    prob = _problem(tmp_path, session_plugins)
    w = quick_result.warm_start["w"].copy()
    ends = {}
    for n in ("1", "3"):
        monkeypatch.setenv("AEROKIT_THREADS", n)
        ends[n], failed = reintegrate(prob, w)
        assert not failed.any()
    assert np.array_equal(ends["1"], ends["3"])
    # one interval that cannot start: in threads too, it alone is found and the others are the same
    w[prob.layout.x(7, 0)] = math.nan
    bad_ends, failed = reintegrate(prob, w)
    assert np.flatnonzero(failed).tolist() == [7]
    keep = np.arange(prob.layout.N) != 7
    assert np.array_equal(bad_ends[:, keep], ends["3"][:, keep])


def test_the_thread_count_is_the_cores_or_what_aerokit_threads_says():
    import os

    import pytest

    from aerokit.core.config.local_options import LocalOptions
    from aerokit.core.config.threads import MAX_THREADS, threads
    from aerokit.core.contract.errors import LocalOptionError

    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    assert threads({}) == min(cores, MAX_THREADS)
    assert threads({"AEROKIT_THREADS": " 3 "}) == 3
    for bad in ("0", "-1", "two", "1.5", "257"):
        with pytest.raises(LocalOptionError, match="AEROKIT_THREADS=.*whole number of threads from 1 to 256"):
            threads({"AEROKIT_THREADS": bad})
        with pytest.raises(LocalOptionError, match="AEROKIT_THREADS"):  # said before a run starts
            LocalOptions.create(environ={"AEROKIT_THREADS": bad})
