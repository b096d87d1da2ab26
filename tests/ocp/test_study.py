"""A short study on the generated circuit: more aerodynamic freedom never makes the lap slower."""

import pytest

from aerokit.core.results.compare import comparison
from aerokit.core.studies.study import run_study
from tests.conftest import C4_DEVICES, wings, write_config

GRID = '[track]\nname = "quickstart"\n[grid]\nstep = 20.0\n'


def test_c4_is_not_slower_than_c1_on_a_short_track(tmp_path, session_plugins):
    c1 = write_config(tmp_path, GRID + wings("{ optimise = true, min = 0.0, max = 10.0, value = 10.0 }",
                                             "{ optimise = true, min = 0.0, max = 30.0, value = 8.0 }"), "c1.toml")
    c4 = write_config(tmp_path, GRID + C4_DEVICES, "c4.toml")
    entries = run_study([c1, c4], session_plugins, tmp_path / "out")
    assert all(e.result is not None and e.result.success for e in entries), [e.error for e in entries]
    assert entries[1].warm_started_from == str(c1)
    r1, r4 = entries[0].result, entries[1].result
    # C4 can reproduce any C1 lap (static wings are a special case of active ones)
    assert r4.laptime <= r1.laptime + 1e-3
    data = comparison([("c1", r1), ("c4", r4)])
    assert data["table6"][1]["delta_s"] == pytest.approx(r4.laptime - r1.laptime)  # run minus the first
    assert data["table6"][1]["devices"]["rear_wing"].startswith("active")
    assert (tmp_path / "out" / "c4.h5").exists()
