"""Every combination of the features that enter through their own seams goes through every stage
that touches them: {flat, 3-D road} x {uniform, adaptive mesh} x {no component state, a device
with a periodic state, a powertrain with a free state and an end bound} x {static devices, active
devices (C4's wings with the active chassis systems: torque vectoring with motor limits, rear
steer, an active brake balance), active devices whose controls follow control laws}.

Each cell builds the problem, guesses, samples the guess (IPOPT stopped at iteration 0), runs the
checks, writes and reads the result file, prints the summary (console and JSON), builds the HTML
report (half of the cells: ``REPORTED``) and warm-starts from its own result and from its
no-state sibling's (which lacks the state). A few cells solve, on a coarse mesh, and check what the feature promises. The 3-D road is the
generated ``quickstart-3d``, so nothing here needs a download.
"""

from __future__ import annotations

import itertools
import json

import numpy as np
import pytest
from rich.console import Console

from aerokit.core.config.load import load_config
from aerokit.core.contract.errors import SolveFailed
from aerokit.core.host.plugins import make_plugin_manager
from aerokit.core.ocp.structured import FunctionCache
from aerokit.core.results.hdf5 import read_result, write_result
from aerokit.core.studies.run import run
from tests.conftest import C4_DEVICES, CONFIGS, wings, write_config
from tests.lagged_flap import PLUGIN

ROADS = {"flat": "quickstart", "3d": "quickstart-3d"}
MESHES = {"uniform": "[grid]\nstep = 40.0\n",
          "adaptive": '[grid]\nstep = 40.0\nmesh = "adaptive"\nmin_step = 10.0\nmax_step = 40.0\nmax_rounds = 1\n'}
BUDGET_KWH = 0.9
#: the active chassis systems of the active cells: every kind of chassis input a device may set
SYSTEMS = """
[[devices]]
name = "tv"
plugin = "torque_vectoring"
motor_torque = 1800.0
motor_power = 1.5e5

[[devices]]
name = "rs"
plugin = "rear_steer"

[[devices]]
name = "abb"
plugin = "active_brake_balance"
"""
STATES = {"none": "",
          "device": '[[devices]]\nname = "flap"\nplugin = "lagged_flap"\n',
          "powertrain": f"[powertrain]\nregeneration = true\nenergy_budget = {BUDGET_KWH}\n"}
DEVICES = {"static": wings("{ optimise = true, min = 0.0, max = 10.0, value = 10.0 }",
                           "{ optimise = true, min = 0.0, max = 30.0, value = 8.0 }"),
           "active": C4_DEVICES + SYSTEMS,
           # the rear wing's angles follow a linear law, the front wing's a table in speed, the rear
           # steer a speed-dependent ratio to the front
           "law": SYSTEMS.replace('plugin = "rear_steer"\n', 'plugin = "rear_steer"\n'
                                  'law = { form = "linear", inputs = ["steer", "vx"] }\n') + C4_DEVICES.replace('tilt = "active"\n', 'tilt = "active"\n'
                                     'law = { form = "linear", inputs = ["vx^2", "ay"] }\n')
                            .replace('initial = 10.0\n', 'initial = 10.0\n'
                                     'law = { form = "table", inputs = ["vx"], knots = [4] }\n')}
CELLS = list(itertools.product(ROADS, MESHES, STATES, DEVICES))
#: the (road, mesh) pairs whose cells also build the HTML report (several seconds each): every kind
#: of state and device twice, each road and each mesh once; the report reads no mesh or road part
#: that the console summary of every cell does not
REPORTED = {("flat", "uniform"), ("3d", "adaptive")}
#: the state each kind of cell adds, as the result names it
STATE_NAME = {"none": None, "device": "flap.angle", "powertrain": "battery_energy_used"}


@pytest.fixture(scope="module")
def registry():
    return make_plugin_manager(extra=[PLUGIN])


#: the flap's law where a law cell has the flap: feedback from its own angle and the driver's demands
FLAP_LAW = 'law = { form = "linear", inputs = ["state.angle", "drive", "brake"] }\n'


def _config(tmp_path, registry, road, mesh, states, devices):
    body = f'[track]\nname = "{ROADS[road]}"\n' + MESHES[mesh] + DEVICES[devices] + STATES[states]
    if devices == "law" and states == "device":
        body += FLAP_LAW
    return load_config(write_config(tmp_path, body, f"{road}-{mesh}-{states}-{devices}.toml"), registry.registry)


#: the functions of problems built before, shared by problems of one structure (the warm starts)
_CACHE = FunctionCache()


def _unsolved(cfg, registry, init=None):
    """The run stopped before IPOPT's first step: everything but the solve."""
    with pytest.raises(SolveFailed) as info:
        run(cfg, registry, max_iter=0, init=init, command="pytest", cache=_CACHE)
    assert info.value.result is not None, str(info.value)
    return info.value.result


@pytest.fixture(scope="module")
def stateless(tmp_path_factory, registry):
    """The no-state result of each (road, mesh, devices), the warm start that lacks the state."""
    out = {}

    def get(road, mesh, devices):
        key = (road, mesh, devices)
        if key not in out:
            cfg = _config(tmp_path_factory.mktemp("stateless"), registry, road, mesh, "none", devices)
            out[key] = _unsolved(cfg, registry)
        return out[key]

    return get


@pytest.mark.parametrize(("road", "mesh", "states", "devices"), CELLS, ids=["-".join(c) for c in CELLS])
def test_every_stage_of_every_combination(tmp_path, registry, stateless, road, mesh, states, devices):
    cfg = _config(tmp_path, registry, road, mesh, states, devices)
    res = _unsolved(cfg, registry)
    # the road reached the result: the normal load differs from the weight's only on the 3-D road
    assert res.track.three_dimensional == (road == "3d")
    assert np.all(res["normal_load_factor"] == 1.0) == (road == "flat")
    assert res.grid["mesh"] == mesh
    # the state: sampled, recorded with its closure, summarised by its defaults
    name = STATE_NAME[states]
    records = {x["name"]: x for x in res.component_states}
    if name is None:
        assert not records
    else:
        assert name in res.trajectory and name in res.mesh
        assert records[name]["closure"] == ("free" if states == "powertrain" else "periodic")
        own = {s.name for s in res.summaries if s.channel == name}
        assert {f"{name.split('.')[-1]}_{t}" for t in ("start", "end", "min", "max")} <= own
    if states == "powertrain":
        assert records[name]["end_upper"] == pytest.approx(BUDGET_KWH * 3.6e6)
        assert records[name]["bound_key"] == "powertrain.energy_budget"
    if states == "device":  # the device's integrated output: integrated, and summarised as flap's
        assert "flap.drag_power" in res.integrals
        assert any(s.component == "flap" and s.channel == "flap.drag_power" for s in res.summaries)
    assert np.all(np.isfinite(res["vx"])) and np.isfinite(res.laptime)
    assert res.checks, "the checks ran"
    laws = _law_channels(states) if devices == "law" else {}
    for channel in laws:  # the law's signals and commands reached the result, its weights the setup
        assert np.all(np.isfinite(res[channel])), channel
    assert any(p.name.startswith("rear_wing.law.aoa.") for p in res.parameters) == (devices == "law")
    if devices != "static":  # the systems' controls reached the result; the balance they set is no longer optimised
        for channel in ("tv.front", "tv.rear", "rs.angle", "abb.brake_balance", "tv.yaw_moment"):
            assert np.all(np.isfinite(res[channel])), channel
        assert not res.parameter("brake_balance").optimise
    # the result file: written, read back, the same summary (JSON without NaN or infinities in the states)
    back = read_result(write_result(res, tmp_path / "r.h5"))
    assert back.summary() == res.summary()
    text = json.dumps(back.summary()["component_states"], allow_nan=False)
    assert (name or "[]") in text
    assert {(s.component, s.name) for s in back.summaries} == {(s.component, s.name) for s in res.summaries}
    for channel in laws:
        assert np.array_equal(back[channel], res[channel]), channel
    assert [p.name for p in back.parameters] == [p.name for p in res.parameters]
    # the console summary and the report show the state and the summaries
    from aerokit.presentation.console import summary
    from aerokit.presentation.html_report import build_report

    console = Console(record=True, width=160)
    console.print(summary(back))
    shown = console.export_text()
    assert "lap summaries" in shown  # electric_4wd always declares its energy
    if name is not None:
        assert "component states" in shown and name in shown
    if (road, mesh) in REPORTED:
        html = build_report([("cell", back)])
        assert "Lap summaries" in html and (name is None or "Component states" in html)
        assert ("Control laws" in html) == (devices == "law")
    # warm starts: from its own result, and from a result that lacks the state
    again = _unsolved(cfg, registry, init=back)
    assert again.laptime == pytest.approx(res.laptime, rel=0.05)
    if name is not None:
        other = _unsolved(cfg, registry, init=stateless(road, mesh, devices))
        assert name in other.trajectory and np.all(np.isfinite(other[name]))


def _law_channels(states):
    out = ["rs.law.steer", "rs.law.vx", "rs.law.angle","rear_wing.law.vx", "rear_wing.law.ay", "rear_wing.law.aoa", "rear_wing.law.tilt",
           "front_wing.law.vx", "front_wing.law.angle_left", "front_wing.law.angle_right"]
    if states == "device":
        out += ["flap.law.state.angle", "flap.law.drive", "flap.law.brake", "flap.law.command"]
    return out


SOLVED = [("3d", "uniform", "powertrain", "active"), ("3d", "adaptive", "device", "static"),
          ("flat", "adaptive", "powertrain", "static"), ("flat", "uniform", "device", "active"),
          ("3d", "adaptive", "device", "law"), ("flat", "uniform", "powertrain", "law")]


@pytest.mark.parametrize(("road", "mesh", "states", "devices"), SOLVED, ids=["-".join(c) for c in SOLVED])
def test_combinations_solve_and_keep_their_promises(tmp_path, registry, road, mesh, states, devices):
    cfg = _config(tmp_path, registry, road, mesh, states, devices)
    res = run(cfg, registry, command="pytest")
    assert res.success, res.solver.return_status
    # regeneration enters Eq. (39) relaxed on the cold start (the first mesh's), and only regeneration does
    stages = [st.name for st in res.solver.stages]
    assert any(n.endswith("relaxed") for n in stages) == (states == "powertrain"), stages
    name = STATE_NAME[states]
    if states == "powertrain":  # the budget binds: the lap ends on it, and the integral agrees with the state
        end = res.mesh[name][-1]
        assert end <= BUDGET_KWH * 3.6e6 * (1 + 1e-6)
        assert end == pytest.approx(res.integrals["battery_power"]["net"], rel=2e-3)
    else:  # the lag: the angle closes over the lap and trails its command
        angle, command = res.mesh[name], res["flap.command"]
        assert angle[0] == pytest.approx(angle[-1], abs=1e-6)
        assert np.all(angle >= -1e-6) and np.all(angle <= 10.0 + 1e-6)
        assert res.integrals["flap.drag_power"]["net"] > 0.0
        assert np.ptp(command) > 0.0
    assert res.track.three_dimensional == (road == "3d")
    if devices != "static":  # each motor within its torque and power at every point; the rear steer within range
        for w in ("fl", "fr", "rl", "rr"):
            torque = res[f"torque_{w}"]
            assert np.all(torque <= 1800.0 * (1 + 1e-6)) and np.all(torque * res[f"omega_{w}"] <= 1.5e5 * (1 + 1e-6))
        assert np.all(np.abs(res["rs.angle"]) <= 3.0 + 1e-6)
    if devices == "law":  # each control is what its law commands, at the first collocation point of each interval
        first = np.arange(0, res["vx"].size, 3)
        for dev, control in [("rear_wing", "aoa"), ("rear_wing", "tilt"), ("front_wing", "angle_left"),
                             ("flap", "command")][:4 if states == "device" else 3]:
            gap = res[f"{dev}.{control}"][first] - res[f"{dev}.law.{control}"][first]
            assert np.max(np.abs(gap)) < 1e-5, (dev, control, np.max(np.abs(gap)))


@pytest.mark.skipif(not (CONFIGS / "tracks3d" / "c1-mugello-3d.toml").is_file(), reason="no 3-D configs")
def test_an_energy_budget_on_a_3d_circuit_builds_from_the_command_line(tmp_path):
    """The case that stopped with an internal error: a budget on Mugello in 3-D, stopped at iteration 0."""
    from click.testing import CliRunner

    from aerokit.cli import cli
    from aerokit.core.host.tracks import search_path

    if not any((p / "mugello_3d.xml").is_file() for p in search_path()):
        pytest.skip("the 3-D circuits are not on the track search path")
    path = tmp_path / "budget-3d.toml"
    path.write_text(f'extends = "{(CONFIGS / "tracks3d" / "c1-mugello-3d.toml").as_posix()}"\n[grid]\nstep = 40.0\n'
                    "[powertrain]\nregeneration = true\nenergy_budget = 3.0\n")
    out = tmp_path / "budget-3d.h5"
    res = CliRunner().invoke(cli, ["run", str(path), "--max-iter", "0", "-o", str(out)])
    assert "internal error" not in res.output, res.output
    assert res.exit_code == 3, res.output  # not converged (0 iterations), and said so
    assert "battery_energy_used" in {x["name"] for x in read_result(out).component_states}
