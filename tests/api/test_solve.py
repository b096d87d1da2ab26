"""aerokit.solve and aerokit.load_config: configurations from a path, a TOML string or a dict,
key-path overrides, a session that reuses the built functions, failures and progress."""

from __future__ import annotations

import re

import pytest

import aerokit
from aerokit.core.studies.run import run

from ..conftest import CONFIGS

QUICK = str(CONFIGS / "quickstart.toml")
COARSE = {"grid.step": 25.0}


def test_load_config_from_a_path_a_toml_string_and_a_dict_gives_the_same_configuration():
    by_path = aerokit.load_config(QUICK)
    text = f'extends = "{CONFIGS.as_posix()}/quickstart.toml"\n'
    by_text = aerokit.load_config(text)
    data = {"extends": QUICK, "grid": {"step": 20.0}}
    by_dict = aerokit.load_config(data)
    assert by_text.data == by_path.data
    assert by_dict.grid.step == 20.0 and by_path.grid.step == 10.0
    assert data == {"extends": QUICK, "grid": {"step": 20.0}}  # the caller's dict is left as it was
    assert (by_text.source, by_dict.source) == ("<string>", "<dict>")
    assert isinstance(by_path, aerokit.RunConfig)
    assert aerokit.load_config(by_path) is by_path


def test_overrides_as_a_dict_and_as_keywords_are_validated_and_named_in_messages():
    cfg = aerokit.load_config(QUICK, {"grid.step": 20.0}, **{"devices.rear_wing.angle": 6.0})
    assert cfg.grid.step == 20.0
    rear = next(d for d in cfg.devices if d.name == "rear_wing")
    assert (rear.config.angle.value, rear.config.angle.optimise) == (6.0, False)
    with pytest.raises(aerokit.ConfigError) as exc:
        aerokit.load_config(QUICK, **{"vehicle.mass": -3.0})
    # the key was set by the call, not by the car file that set it before
    assert exc.value.problems == ["override: vehicle.mass: must be > 0 (got -3)"]
    with pytest.raises(aerokit.ConfigError, match="no device named 'nowing'"):
        aerokit.load_config(QUICK, **{"devices.nowing.angle": 3.0})
    with pytest.raises(TypeError, match="unexpected keyword argument 'mass'.*key path"):
        aerokit.solve(QUICK, mass=3.0)


def test_bad_toml_text_and_a_bad_dict_name_what_they_are():
    with pytest.raises(aerokit.ConfigError, match="<string>: not valid TOML"):
        aerokit.load_config("[grid\nstep = 3\n")
    with pytest.raises(aerokit.ConfigError, match="<string>: not valid TOML"):  # one line with "=": TOML
        aerokit.load_config("extends = configs/quickstart.toml")
    with pytest.raises(aerokit.ConfigError, match="nothere.toml: file not found"):
        aerokit.load_config("nothere.toml")
    with pytest.raises(aerokit.ConfigError) as exc:
        aerokit.load_config({"extends": QUICK, "grid": {"step": -1.0}})
    assert exc.value.problems == ["<dict>: grid.step: must be between 0.5 and 100 (got -1)"]
    with pytest.raises(TypeError, match="a path, a TOML string, a dict or a RunConfig"):
        aerokit.load_config(42)


def test_a_session_reuses_the_built_functions_and_the_numbers_do_not_change(session_plugins):
    session = aerokit.Session()
    first = session.solve(QUICK, COARSE)
    assert (session.cache.misses, session.cache.hits) == (1, 0)
    fixed = session.solve(QUICK, COARSE, **{"devices.rear_wing.angle": 6.0})  # only a bound differs
    assert (session.cache.misses, session.cache.hits) == (1, 1)
    assert fixed.success and fixed.parameter("rear_wing.angle").value == pytest.approx(6.0, abs=1e-9)
    assert not fixed.parameter("rear_wing.angle").optimise
    # fixing the wing away from its optimum cannot be faster
    assert fixed.laptime > first.laptime
    # the same problem solved without the cache: the same lap
    alone = run(aerokit.load_config(QUICK, COARSE, **{"devices.rear_wing.angle": 6.0}), session_plugins)
    assert fixed.laptime == pytest.approx(alone.laptime, rel=1e-9)
    assert "2 solves" in repr(session) and "1 reused, 1 built" in repr(session)


def test_the_process_session_is_one_object_that_solve_uses():
    session = aerokit.default_session()
    assert aerokit.default_session() is session
    before = session.solves
    aerokit.solve(QUICK, COARSE, max_iter=2, raise_on_failure=False)
    assert session.solves == before + 1


def test_a_failed_solve_raises_with_its_result_unless_asked_not_to():
    session = aerokit.Session()
    with pytest.raises(aerokit.SolveFailed) as exc:
        session.solve(QUICK, COARSE, max_iter=3)
    assert exc.value.result is not None and not exc.value.result.success
    res = session.solve(QUICK, COARSE, max_iter=3, raise_on_failure=False)
    assert not res.success and res.solver.iterations <= 3
    assert "not converged" in repr(res)


def test_progress_true_prints_stages_and_every_tenth_iteration_on_stderr(capsys):
    res = aerokit.Session().solve(QUICK, COARSE, progress=True)
    err = capsys.readouterr().err
    assert "building the problem" in err and "checking the solution" in err
    shown = [int(n) for n in re.findall(r"iteration (\d+), objective", err)]
    assert shown == list(range(0, res.solver.iterations + 1, 10))
    assert f"lap {res.laptime:.3f} s" in err.splitlines()[-1]


def test_progress_as_a_callable_sees_every_iteration():
    seen = []
    res = aerokit.Session().solve(QUICK, COARSE, progress=seen.append)
    assert [p.iteration for p in seen] == list(range(res.solver.iterations + 1))
    assert seen[-1].objective == pytest.approx(res.solver.objective, rel=1e-6)
