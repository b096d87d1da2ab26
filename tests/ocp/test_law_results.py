"""What a run records and shows of its control laws (docs/control-laws.md): the demand and state
signals a law reads, the law drawn in the result file, `aerokit law show` with the share of the
open-loop gain, and the report's law section."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

from tests.conftest import quickstart_config
from tests.ocp.test_control_laws import C2_REAR as REAR

STEP = 40.0


@pytest.fixture(scope="module")
def laps(tmp_path_factory, session_plugins):
    """The quick start at 40 m: static (C1), the rear wing open loop, and a linear law in vx^2 and
    the drive and brake demands; each solved and saved."""
    import aerokit

    tmp = tmp_path_factory.mktemp("laps")
    out = {}
    for name, body in (("c1", ""), ("open", REAR.format(law="")),
                       ("law", REAR.format(law='law = { form = "linear", inputs = ["vx^2", "drive", "brake"] }'))):
        res = aerokit.solve(quickstart_config(tmp, session_plugins, name, body, step=STEP))
        assert res.success, name
        res.save(tmp / f"{name}.h5")
        out[name] = tmp / f"{name}.h5"
    return out


def test_the_electric_drive_gives_its_demands_as_shares_of_its_torques():
    import casadi as ca

    from aerokit.plugins.electric_4wd import Electric4WD
    from aerokit.testing import build

    pt = build(Electric4WD, {"max_power": 2e5, "max_torque": 400.0, "max_speed_rpm": 12000.0, "gear_ratio": 8.0,
                             "max_brake_torque": 8000.0, "torque_split": 0.5, "brake_balance": 0.6})
    te, tb = ca.SX.sym("Te"), ca.SX.sym("Tb")
    d = pt.demands({"Te": te, "Tb": tb, "torque_split": 0.5, "brake_balance": 0.6})
    f = ca.Function("d", [te, tb], [d["drive"], d["brake"]])
    drive, brake = (float(x) for x in f(pt.config.max_torque / 2, -pt.config.max_brake_torque))
    assert (drive, brake) == pytest.approx((0.5, 1.0))


def test_a_law_of_a_signal_the_car_does_not_give_is_refused_naming_the_key(tmp_path, session_plugins):
    from aerokit.core.contract.errors import ConfigError
    from aerokit.core.ocp.build import build_model
    from aerokit.core.ocp.governed import govern

    cfg = quickstart_config(tmp_path, session_plugins, "state", REAR.format(
        law='law = { form = "linear", inputs = ["state.angle"] }'))
    with pytest.raises(ConfigError) as info:
        build_model(cfg)
    assert "devices.rear_wing.law.inputs: state.angle is not a state of the device" in str(info.value)
    cfg = quickstart_config(tmp_path, session_plugins, "drive", REAR.format(
        law='law = { form = "linear", inputs = ["drive"] }'))
    device = next(d for d in cfg.devices if d.name == "rear_wing")
    built = device.cls(name="rear_wing", config=device.config, context=build_model(cfg).devices[0].context)
    with pytest.raises(ConfigError, match="the powertrain gives no drive demand"):
        govern(built, device.law, "devices.rear_wing", "run.toml", demands=())


def test_the_result_draws_the_law_as_its_weights_give_it_and_keeps_it_in_the_file(laps):
    from aerokit import VarSpec
    from aerokit.core.contract.laws import basis_matrix
    from aerokit.core.results.hdf5 import read_result
    from aerokit.plugins.control_laws import LinearConfig, LinearLaw

    res = read_result(laps["law"])
    (law,) = res.laws
    assert (law["device"], law["control"], law["form"], law["weights"], law["fixed"]) == (
        "rear_wing", "aoa", "linear", 4, False)
    assert law["inputs"] == ["vx", "drive", "brake"] and len(law["axes"]) == 2
    # the drawing is the law: re-evaluate the family with the solved weights on its grid
    fam = LinearLaw(config=LinearConfig(inputs=("vx^2", "drive", "brake")), control=VarSpec(name="aoa", unit="deg"))
    w = np.array([res.parameter(f"rear_wing.law.aoa.{c.name}").value for c in fam.coefficients()])
    held = {k: float(np.median(res[f"rear_wing.law.{k}"])) for k in law["inputs"]}
    a0, a1 = law["axes"]
    m0, m1 = np.meshgrid(law["grid_0"], law["grid_1"], indexing="ij")
    grid = {**{k: np.full(m0.size, v) for k, v in held.items()}, a0: m0.ravel(), a1: m1.ravel()}
    assert np.allclose(basis_matrix(fam, grid) @ w, law["values"].ravel(), atol=1e-9)
    # the law's signals are the chassis's and the powertrain's: vx itself, and the drive demand Te / max torque
    assert np.array_equal(res["rear_wing.law.vx"], res["vx"])
    for demand, torque, sign in (("drive", "Te", 1.0), ("brake", "Tb", -1.0)):  # a fixed share of the torque
        x, t = res[f"rear_wing.law.{demand}"], sign * res[torque]
        on = np.abs(x) > 1e-3
        ratio = t[on] / x[on]
        assert on.any() and np.all(ratio > 0) and np.ptp(ratio) < 1e-6 * ratio.mean(), demand
    # the control meets the law at the first collocation point of each interval
    first = np.arange(0, res["vx"].size, 3)
    assert np.max(np.abs(res["rear_wing.aoa"][first] - res["rear_wing.law.aoa"][first])) < 1e-5
    assert law["follow_max"] >= law["follow_rms"] >= 0.0
    assert res.summary()["laws"][0]["form"] == "linear"


def test_law_show_gives_the_share_of_the_open_loop_gain(laps):
    from aerokit.cli import cli
    from aerokit.core.results.hdf5 import read_result

    runner = CliRunner()
    got = runner.invoke(cli, ["law", "show", str(laps["law"]), "--static", str(laps["c1"]),
                              "--open-loop", str(laps["open"]), "--json"])
    assert got.exit_code == 0, got.output
    share = json.loads(got.output)["share"]
    c1, open_, law = (read_result(laps[k]).laptime for k in ("c1", "open", "law"))
    assert share["share"] == pytest.approx((c1 - law) / (c1 - open_))
    assert open_ <= law + 1e-4 and law <= c1 + 1e-3  # a law lies between the free schedule and the static wing
    shown = runner.invoke(cli, ["law", "show", str(laps["law"]), "--static", str(laps["c1"]),
                                "--open-loop", str(laps["open"])])
    assert "share kept" in shown.output and "rear_wing.aoa" in shown.output
    # the wrong way round: the open loop has no law, so it is not a law run
    wrong = runner.invoke(cli, ["law", "show", str(laps["open"])])
    assert wrong.exit_code == 2 and "has no control law" in wrong.output
    half = runner.invoke(cli, ["law", "show", str(laps["law"]), "--static", str(laps["c1"])])
    assert half.exit_code == 2 and "give both" in half.output


def test_the_report_draws_each_law_and_the_share_when_it_holds_the_static_and_open_loop_runs(laps):
    pytest.importorskip("bokeh")
    from aerokit.core.results.hdf5 import read_result
    from aerokit.presentation.html_report import build_report

    runs = [(k, read_result(laps[k])) for k in ("c1", "open", "law")]
    html = build_report(runs)
    assert "<h2>Control laws</h2>" in html and 'id="fig-laws"' in html
    assert "law (open loop open, static c1)" in html
    alone = build_report([runs[2]])
    assert "No share of the open-loop gain for law" in alone
