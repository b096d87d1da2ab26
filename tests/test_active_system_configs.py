"""The study of active systems (configs/systems, docs/active-systems.md) in its quick-start version:
every configuration on the generated quick start at 40 m, solved, compared by `aerokit compare`
with the table of whether the gains add up."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

ROOT = Path(__file__).resolve().parents[1]
SYSTEMS = ("brake-balance", "torque-split", "roll-split", "rear-steer", "torque-vectoring")
QUICK = {"track.name": "quickstart", "track.sectors": [], "grid.step": 40.0}


def _configs() -> list[tuple[str, Path]]:
    paper, sy = ROOT / "configs" / "paper", ROOT / "configs" / "systems"
    out = [("c1", paper / "c1.toml")] + [(f"c1-{s}", sy / f"c1-{s}.toml") for s in SYSTEMS]
    out += [("c4", paper / "c4.toml")] + [(f"c4-{s}", sy / f"c4-{s}.toml") for s in SYSTEMS]
    return out + [("c4-all", sy / "c4-all.toml")]


def test_every_configuration_of_the_study_is_listed():
    listed = {p.name for _, p in _configs() if p.parent.name == "systems"}
    assert listed == {p.name for p in (ROOT / "configs" / "systems").glob("*.toml")}


@pytest.fixture(scope="module")
def quick_study(tmp_path_factory):
    import aerokit

    out = tmp_path_factory.mktemp("systems")
    runs = {}
    for name, path in _configs():
        res = aerokit.solve(path, QUICK, raise_on_failure=False)
        assert res.success, (name, res.solver.return_status)
        res.save(out / f"{name}.h5")
        runs[name] = res
    return out, runs


def test_each_system_is_at_least_the_car_without_it(quick_study):
    _, runs = quick_study
    for name, res in runs.items():
        car = name.split("-", 1)[0]
        if name != car:  # a control more cannot make the optimum slower (to the solver's tolerance)
            assert res.laptime <= runs[car].laptime + 1e-3, name
    # the setting an active system drives is no longer a design parameter of the car
    assert not runs["c1-brake-balance"].parameter("brake_balance").optimise
    assert runs["c1"].parameter("brake_balance").optimise


def test_compare_says_whether_the_gains_add_up(quick_study):
    from aerokit.analysis.additivity import additivity
    from aerokit.cli import cli

    out, runs = quick_study
    order = [n for n, _ in _configs()]
    rows = {r["configuration"]: r for r in additivity([(n, runs[n]) for n in order])}
    # C4 plus one system is made of C4 and that system on C1; C4 plus all of the five and C4
    assert rows["c4-rear-steer"]["parts"] == ["c1-rear-steer", "c4"]
    assert sorted(rows["c4-all"]["parts"]) == sorted([f"c1-{s}" for s in SYSTEMS] + ["c4"])
    c1 = runs["c1"].laptime
    x = rows["c4-torque-vectoring"]
    assert x["sum_s"] == pytest.approx((c1 - runs["c1-torque-vectoring"].laptime) + (c1 - runs["c4"].laptime))
    assert x["combined_s"] == pytest.approx(c1 - runs["c4-torque-vectoring"].laptime)
    assert x["interaction_s"] == pytest.approx(x["combined_s"] - x["sum_s"])
    got = CliRunner().invoke(cli, ["compare", *[str(out / f"{n}.h5") for n in order], "--json"])
    assert got.exit_code == 0, got.output
    data = json.loads(got.output)
    assert {r["configuration"] for r in data["additivity"]} == set(rows)
    # Table 7 shows no setting where an active system sets it over the lap
    setup = {r["configuration"]: r for r in data["table7"]}
    assert setup["c1-brake-balance"]["brake_balance"] is None and setup["c1"]["brake_balance"] is not None
    shown = CliRunner().invoke(cli, ["compare", *[str(out / f"{n}.h5") for n in order]])
    assert "do the gains add up?" in shown.output
