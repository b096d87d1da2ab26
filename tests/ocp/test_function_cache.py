"""Re-solving without rebuilding: problems that differ only in bounds share their NLP functions,
and a re-solve through the cache reaches the same lap as a fresh build."""

import pytest

from aerokit.core.ocp.build import build_problem
from aerokit.core.studies.run import run
from aerokit.core.ocp.structured import FunctionCache
from tests.conftest import quickstart_config as _cfg


def test_fingerprint_ignores_bounds_and_sees_model_values(tmp_path, session_plugins):
    ps = session_plugins
    a = build_problem(_cfg(tmp_path, ps, "a", "[powertrain]\nbrake_balance = 0.70\n"), ps)
    b = build_problem(_cfg(tmp_path, ps, "b", "[powertrain]\nbrake_balance = 0.72\n"), ps)
    rate = build_problem(_cfg(tmp_path, ps, "r", "[powertrain]\nbrake_balance = 0.70\n"
                              "[vehicle.steering]\nrate_limit = 0.2\n"), ps)
    heavy = build_problem(_cfg(tmp_path, ps, "m", "[powertrain]\nbrake_balance = 0.70\n"
                               "[vehicle]\nmass = 1665.0\nsprung_mass = 1475.0\n"), ps)
    assert (a.lbx != b.lbx).any()  # a fixed design parameter is a bound ...
    assert a.structured.fingerprint() == b.structured.fingerprint()  # ... so the functions are shared
    assert a.structured.fingerprint() == rate.structured.fingerprint()  # a rate limit is a bound too
    assert a.structured.fingerprint() != heavy.structured.fingerprint()  # the mass is in the equations


@pytest.mark.slow
def test_resolve_through_the_cache_matches_a_fresh_build(tmp_path, session_plugins):
    ps = session_plugins
    cache = FunctionCache()
    first = run(_cfg(tmp_path, ps, "a", "[powertrain]\nbrake_balance = 0.70\n"), ps, cache=cache)
    cfg_b = _cfg(tmp_path, ps, "b", "[powertrain]\nbrake_balance = 0.72\n")
    reused = run(cfg_b, ps, init=first, cache=cache)
    assert (cache.misses, cache.hits) == (1, 1)
    fresh = run(cfg_b, ps, init=first)
    assert reused.parameter("brake_balance").value == pytest.approx(0.72)
    assert reused.laptime == pytest.approx(fresh.laptime, abs=1e-6)
    assert reused.solver.iterations == fresh.solver.iterations
