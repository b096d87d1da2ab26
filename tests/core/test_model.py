"""The vehicle model at single points: loads, load transfer, kinematics (hand-checkable)."""

import math

import numpy as np
import pytest

from aerokit.core.config.load import load_config
from aerokit.core.ocp.build import build_model
from tests.conftest import CONFIGS


@pytest.fixture(scope="module")
def model():
    from aerokit.core.host.plugins import make_plugin_manager

    cfg = load_config(CONFIGS / "paper" / "c1.toml", make_plugin_manager().registry)
    return build_model(cfg)


@pytest.fixture(scope="module")
def point(model):
    return model.point_function()


def _eval(model, point, *, vx=40.0, vy=0.5, r=0.2, omega=None, delta=0.03, te=200.0, tb=0.0, gx=1500.0,
          gy=-2500.0, kappa=0.01, params=None):
    x = np.array([vx, vy, r, 0.5, 0.02] + list(omega if omega is not None else [vx / 0.314 * 1.01] * 4))
    u = np.array([delta, te, tb])
    p = np.array(params if params is not None else [0.46, 0.73, 0.68, 10.0, 8.0])
    res = point.function(x, u, np.array([gx, gy]), p, [100.0, kappa, 0.0, 0.0, 0.0, 0.0])
    names = [o.name for o in point.outputs]
    return dict(zip(names, np.array(res[4]).ravel())), res


def test_static_wheel_loads_eq_10(model):
    front, rear = model.static_wheel_loads()
    assert front == pytest.approx(0.5 * 9.81 * (90 + 1375 * 1.393 / 2.786))
    assert rear == pytest.approx(0.5 * 9.81 * (100 + 1375 * 1.393 / 2.786))
    assert 2 * (front + rear) == pytest.approx(1565 * 9.81)


@pytest.mark.parametrize("gx, gy", [(0.0, 0.0), (3000.0, -4000.0), (-5000.0, 6000.0)])
def test_load_transfer_conserves_the_total_load(model, point, gx, gy):
    out, _ = _eval(model, point, gx=gx, gy=gy)
    total = sum(out[f"Fz_{w}"] for w in ("fl", "fr", "rl", "rr"))
    assert total == pytest.approx(1565 * 9.81 - out["F_lift"], rel=1e-12)
    # longitudinal transfer moves load to the rear, lateral to the right
    if gx > 0:
        assert out["Fz_rl"] + out["Fz_rr"] > out["Fz_fl"] + out["Fz_fr"] - 200
    if gy < 0:
        assert out["Fz_fl"] > out["Fz_fr"] and out["Fz_rl"] > out["Fz_rr"]


def test_lateral_transfer_split_eqs_22_to_24_by_hand(model):
    m, ms, tw, l, g, d, k = 1565, 1375, 1.52, 2.786, 9.81, 0.41, 1.146e5
    elastic = k * ms * d / (k - ms * g * d) / (tw * m)
    cf = 0.297 * 90 / (tw * m) + 1.393 * 0.07 * ms / (l * tw * m) + (1 - 0.462) * elastic
    cr = 0.297 * 100 / (tw * m) + 1.393 * 0.11 * ms / (l * tw * m) + 0.462 * elastic
    f, r = model.lateral_transfer_fractions(0.462)
    assert f == pytest.approx(cf / (cf + cr)) and f + r == pytest.approx(1.0)
    assert f == pytest.approx(0.5094, abs=1e-4)


def test_distance_domain_kinematics_eqs_1_to_5(model, point):
    vx, vy, r, n, eps, kappa = 40.0, 0.5, 0.2, 0.5, 0.02, 0.01
    out, res = _eval(model, point, vx=vx, vy=vy, r=r, kappa=kappa)
    sf = (1 - n * kappa) / (vx * math.cos(eps) - vy * math.sin(eps))
    assert out["time_per_metre"] == pytest.approx(sf)
    dx = np.array(res[0]).ravel()
    assert dx[3] == pytest.approx((vx * math.sin(eps) + vy * math.cos(eps)) * sf)  # Eq. (4)
    assert dx[4] == pytest.approx(sf * r - kappa)  # Eq. (5)


def test_wheel_dynamics_eq_9_and_torque_split_eqs_30_31(model, point):
    out, res = _eval(model, point, te=300.0, tb=0.0)
    dx = np.array(res[0]).ravel()
    sf = out["time_per_metre"]
    for i, w in enumerate(("fl", "fr", "rl", "rr")):
        assert dx[5 + i] == pytest.approx((out[f"torque_{w}"] - out[f"Fx_{w}"] * 0.314) * sf / 0.9)
    assert out["torque_fl"] == pytest.approx(0.5 * (1 - 0.73) * 300 * 7.252)
    assert out["torque_rr"] == pytest.approx(0.5 * 0.73 * 300 * 7.252)
    out, _ = _eval(model, point, te=0.0, tb=-4000.0)
    assert out["torque_fl"] == pytest.approx(0.5 * -4000 * 0.68)
    assert out["torque_rl"] == pytest.approx(0.5 * -4000 * 0.32)


def test_rolling_resistance_eq_19(model, point):
    out, _ = _eval(model, point)
    total = sum(out[f"Fz_{w}"] for w in ("fl", "fr", "rl", "rr"))
    assert out["F_roll"] == pytest.approx(0.012 * total)


def test_aero_forces_eq_29(model, point):
    out, _ = _eval(model, point, vx=50.0)
    q = 0.5 * 1.204 * 2.16 * 50.0 ** 2
    assert out["F_drag"] == pytest.approx(q * out["CD"])
    assert out["F_lift"] == pytest.approx(q * out["CL"])
    assert out["CD"] == pytest.approx(0.346 + 2.9e-3 * 8 + 7.87e-5 * 64)
