"""The quick examples (configs/quick): each feature on the 1.2 km quick-start circuit, no download.

The fast tests check that each builds the feature it names; the slow ones solve each as shipped
and check that the lap shows it (the budget is met, the road is 3-D, the mesh is not uniform,
the wings move).
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.conftest import CONFIGS

QUICK = CONFIGS / "quick"
NAMES = ["energy", "3d", "adaptive", "active"]


def _config(name: str, plugins):
    from aerokit.core.config.load import load_config

    return load_config(QUICK / f"quickstart-{name}.toml", plugins.registry)


def test_every_quick_example_is_listed_here():
    assert sorted(p.stem for p in QUICK.glob("*.toml")) == sorted(f"quickstart-{n}" for n in NAMES)


@pytest.mark.parametrize("name", NAMES)
def test_each_quick_example_builds_its_feature_on_the_quick_start_circuit(name, session_plugins):
    from aerokit.core.ocp.build import build_problem

    cfg = _config(name, session_plugins)
    prob = build_problem(cfg, session_plugins)
    assert prob.track.name.startswith("quickstart")
    assert 1100 < prob.track.length < 1300
    if name == "energy":
        assert cfg.powertrain.config.regeneration and cfg.powertrain.config.energy_budget == pytest.approx(1.35)
    elif name == "3d":
        tr = prob.track
        s = np.linspace(0.0, tr.length, 600, endpoint=False)
        z = np.asarray(tr.elevation(s), float)
        assert not tr.is_flat() and np.ptp(z) > 10.0  # a crest 12 m up
        assert np.min(z) < z[0] - 0.5  # and a dip below the start line
        assert np.max(np.abs(tr.banking(s))) > np.radians(3.0)
    elif name == "adaptive":
        assert cfg.grid.mesh == "adaptive" and cfg.grid.max_rounds == 1
    else:
        assert {d.plugin for d in cfg.devices} == {"split_front_wing", "tilt_rear_wing"}


@pytest.mark.slow
@pytest.mark.parametrize("name", NAMES)
def test_each_quick_example_solves_and_shows_its_feature(name, session_plugins, tmp_path):
    import aerokit

    r = aerokit.solve(QUICK / f"quickstart-{name}.toml")
    assert r.success and r.valid, r.solver.return_status
    assert 30.0 < r.laptime < 34.0
    if name == "energy":
        net = r.summary()["summaries"]["powertrain"]["energy_net"]["value"]
        assert net == pytest.approx(1.35, abs=2e-3)  # the budget binds: the free lap uses 1.69 kWh
    elif name == "3d":
        assert r.track.three_dimensional
    elif name == "adaptive":
        g = r.grid
        assert g["mesh"] == "adaptive" and g["max_step"] > 2 * g["min_step"] >= 2 * 2.5 - 1e-9
    else:
        assert np.ptp(np.asarray(r["rear_wing.aoa"], float)) > 1.0  # the rear wing moves over the lap
