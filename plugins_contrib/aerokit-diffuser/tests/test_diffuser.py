"""The diffuser keeps aerokit's plugin contract and gives the coefficients, heights and outputs it says."""

import casadi as ca
import pytest

from aerokit import ConfigError, PointState
from aerokit.testing import build, check_device

pytest.importorskip("aerokit_diffuser", reason="install plugins_contrib/aerokit-diffuser to run its tests")
from aerokit_diffuser import Diffuser  # noqa: E402

STATIC = {"mode": "static", "static_angle": {"optimise": True, "min": 0.0, "max": 12.0, "value": 6.0}}


def test_contract_active_and_static():
    check_device(Diffuser, symmetric=True)
    check_device(Diffuser, {"mode": "static", "static_angle": 10.0}, symmetric=True)
    check_device(Diffuser, STATIC, symmetric=True)


def test_active_is_a_control_static_a_design_parameter_of_the_same_name():
    active, static = build(Diffuser), build(Diffuser, STATIC)
    (c,) = active.controls()
    assert (c.name, c.unit, c.lower, c.upper, c.rate_limit) == ("angle", "deg", 0.0, 15.0, 30.0)
    assert active.parameters() == () and static.controls() == ()
    (p,) = static.parameters()
    assert (p.name, p.optimise, p.lower, p.upper, p.value) == ("angle", True, 0.0, 12.0, 6.0)


def test_coefficients_at_ten_degrees():
    a = ca.SX.sym("a")
    coeff = build(Diffuser).aero({"angle": a})
    f = ca.Function("f", [a], [coeff.CL_front, coeff.CL_rear, coeff.CL_left, coeff.CL_right, coeff.CD])
    front, rear, left, right, drag = (float(v) for v in f(10.0))
    lift = -4.0e-3 * 10 + 1.0e-4 * 100  # Eq. (25) with the default polynomial
    assert front == pytest.approx(0.4 * lift) and rear == pytest.approx(0.6 * lift)
    assert left == right == pytest.approx(0.5 * lift)
    assert drag == pytest.approx(6.0e-4 * 10 + 2.0e-5 * 100)


def test_its_drag_acts_at_the_ride_height_unless_set():
    assert build(Diffuser).force_height() == pytest.approx(0.130)  # the study car's ride height
    assert build(Diffuser, {"height": 0.2}).force_height() == 0.2


def test_downforce_and_drag_outputs():
    dev = build(Diffuser)
    point = PointState(s=0.0, kappa=0.0, vx=50.0, vy=0.0, yaw_rate=0.0, ax=0.0, ay=0.0)
    down, drag = dev.outputs({"angle": 10.0}, point)
    q = 0.5 * 1.204 * 2.160 * 50.0 ** 2
    assert (down.name, down.unit, drag.name, drag.unit) == ("downforce", "N", "drag", "N")
    assert float(down.expr) == pytest.approx(q * 0.03) and float(drag.expr) == pytest.approx(q * 0.008)


def test_a_static_angle_beyond_the_largest_is_refused():
    with pytest.raises(ConfigError, match="within 0 to max_angle = 15 deg"):
        build(Diffuser, {"mode": "static", "static_angle": {"optimise": True, "min": 0.0, "max": 20.0}})


def test_registered_through_its_entry_point():
    from importlib.metadata import entry_points

    (ep,) = [ep for ep in entry_points(group="aerokit") if ep.name == "underbody_diffuser"]
    assert ep.dist.name == "aerokit-diffuser" and ep.load().Diffuser is Diffuser
