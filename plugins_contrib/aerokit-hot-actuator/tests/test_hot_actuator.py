"""The hot actuator: its contract, its heat balance and speed limit against hand numbers, and a
quick-start lap on which the derating costs time."""

import math

import casadi as ca
import numpy as np
import pytest

from aerokit.testing import build, check_device

pytest.importorskip("aerokit_hot_actuator", reason="install plugins_contrib/aerokit-hot-actuator to run its tests")
from aerokit_hot_actuator import HotRearWing  # noqa: E402

EXAMPLES = __import__("pathlib").Path(__file__).resolve().parents[1] / "examples"


def test_contract():
    check_device(HotRearWing, {}, symmetric=True)
    check_device(HotRearWing, {"derate": False}, symmetric=True)


def _rates(dev):
    w, t = ca.SX.sym("w"), ca.SX.sym("t")
    r = dev.state_rates({"omega": w, "temperature": t, "angle": 0.0}, None)
    return ca.Function("f", [w, t], [r["angle"], r["temperature"]])


def test_heat_balance_settles_where_heating_meets_cooling():
    dev = build(HotRearWing, {"heating": 0.02, "cooling_time": 20.0})
    f = _rates(dev)
    # the angle follows the actuator's speed
    assert float(f(12.0, 0.0)[0]) == 12.0
    # at a steady speed w the temperature settles at heating * w^2 * cooling_time: 0.02 * 25 * 20 = 10 K
    assert float(f(5.0, 10.0)[1]) == pytest.approx(0.0, abs=1e-12)
    assert float(f(5.0, 0.0)[1]) == pytest.approx(0.5)          # cold: it heats at 0.02 * 25 K/s
    assert float(f(0.0, 10.0)[1]) == pytest.approx(-0.5)        # at rest: it cools at T / 20 s
    # integrated in time from cold at 5 deg/s: T(t) = 10 (1 - exp(-t / 20)), checked at 20 s
    t, dt = 0.0, 1e-3
    for _ in range(20000):
        t += dt * float(f(5.0, t)[1])
    assert t == pytest.approx(10.0 * (1 - math.exp(-1.0)), rel=1e-3)


def test_top_speed_falls_with_temperature():
    dev = build(HotRearWing, {"max_rate": 60.0, "max_temperature": 20.0})
    w, t = ca.SX.sym("w"), ca.SX.sym("t")
    (con,) = dev.constraints({"omega": w, "temperature": t}, None)
    g = ca.Function("g", [w, t], [con.expr])
    assert float(g(60.0, 0.0)) == pytest.approx(0.0)                    # cold: the full 60 deg/s
    assert float(g(60.0 / math.sqrt(2), 10.0)) == pytest.approx(0.0)    # half-way: 1/sqrt(2) of it
    assert float(g(1.0, 20.0)) > 0.0 and float(g(0.0, 20.0)) == 0.0    # at the limit it cannot move
    assert build(HotRearWing, {"derate": False}).constraints({"omega": w, "temperature": t}, None) == ()


def test_the_derating_costs_lap_time_on_the_quick_start(tmp_path):
    from aerokit.core.config.load import load_config
    from aerokit.core.host.plugins import make_plugin_manager
    from aerokit.core.studies.run import run

    plugins = make_plugin_manager()
    laps = {}
    for name in ("quickstart-hot-wing", "quickstart-hot-wing-cool"):
        path = tmp_path / f"{name}.toml"
        path.write_text(f'extends = "{(EXAMPLES / (name + ".toml")).as_posix()}"\n[grid]\nstep = 20.0\n')
        laps[name] = run(load_config(path, plugins.registry), plugins)
    hot, cool = laps["quickstart-hot-wing"], laps["quickstart-hot-wing-cool"]
    assert hot.success and cool.success
    assert hot.laptime > cool.laptime + 5e-3  # the actuator slowed by its heat costs time
    temp = hot.mesh["rear_wing.temperature"]
    assert temp.max() <= 20.0 + 1e-6 and temp[0] == pytest.approx(temp[-1], abs=1e-6)  # bounded, periodic
    assert cool.mesh["rear_wing.temperature"].max() > 20.0  # the ideal actuator runs hotter
    # the states and the declared figures reach the result
    peak = {s.name: s.value for s in hot.summaries if s.component == "rear_wing"}["peak_temperature"]
    assert peak == pytest.approx(max(np.max(hot["rear_wing.temperature"]), temp.max()), rel=1e-9)
