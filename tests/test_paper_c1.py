"""The study's configuration C1 on the Circuit de Barcelona-Catalunya (slow: a full 10 m lap)."""

import pytest

from aerokit.core.config.load import load_config
from aerokit.core.studies.run import run
from tests.conftest import CONFIGS, shared_tracks

PAPER_C1_LAPTIME = 120.196  # s, Table 6


@pytest.mark.slow
def test_c1_on_catalunya_converges_within_5_percent_of_the_paper(monkeypatch, session_plugins):
    tracks = shared_tracks()
    if tracks is None:
        pytest.skip("Catalunya.csv not found: set AEROKIT_TRACK_PATH to the shared track folder")
    monkeypatch.setenv("AEROKIT_TRACK_PATH", str(tracks))
    cfg = load_config(CONFIGS / "paper" / "c1.toml", session_plugins.registry)
    res = run(cfg, session_plugins)
    assert res.success and res.solver.return_status == "Solve_Succeeded"
    assert res.laptime == pytest.approx(PAPER_C1_LAPTIME, rel=0.05)
    # the optimised static wings and setup stay physical and inside their bounds
    for p in res.parameters:
        assert p.lower - 1e-6 <= p.value <= p.upper + 1e-6
    assert res.parameter("front_wing.angle").value > 9.0  # paper: 10.000 deg
