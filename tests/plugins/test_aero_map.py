"""The Table 4 aero map and the static wing, at sample angles computed by hand."""

import re

import casadi as ca
import pytest

from aerokit import PolynomialAeroMap, polynomial
from aerokit.core.ocp.model import VehicleModel
from tests.conftest import CONFIGS

MAP = CONFIGS / "aero" / "drivaer-hpf-table4.toml"


@pytest.fixture(scope="module")
def amap():
    return PolynomialAeroMap.load(MAP)


def test_nominal_coefficients(amap):
    n = amap.nominal
    assert n.CL_front + n.CL_rear == pytest.approx(-0.291)
    assert n.CD == pytest.approx(0.346)
    assert n.CL_left == n.CL_right == pytest.approx(-0.146)


def test_eq_25_has_no_constant_term():
    assert polynomial((2.0, 3.0), 0.0) == 0.0
    assert polynomial((2.0, 3.0), 2.0) == pytest.approx(2 * 2 + 3 * 4)


def test_front_wing_at_10_deg_puts_16_percent_of_downforce_on_the_rear(amap):
    c = amap.nominal + amap.element("FW_L").delta(10.0) + amap.element("FW_R").delta(10.0)
    assert c.CL_front == pytest.approx(-0.188 - 2 * 0.0975)
    assert c.CL_rear == pytest.approx(-0.103 + 2 * 0.0158)
    assert c.CL_rear / (c.CL_front + c.CL_rear) == pytest.approx(0.157, abs=0.002)
    assert c.CD == pytest.approx(0.346)


def test_rear_wing_at_10_deg_by_hand(amap):
    d = amap.element("RW").delta(10.0)
    assert d.CL_rear == pytest.approx(-0.218 + 0.111 + 0.0156 - 0.0275 + 0.00492)
    assert d.CL_front == pytest.approx(0.0379 - 0.0194 + 0.00431)
    assert d.CD == pytest.approx(0.029 + 0.00787)
    assert d.CL_left == d.CL_right
    assert d.CS_front == d.CS_rear == 0.0


def test_tilt_raises_the_right_side_and_pushes_toward_it(amap):
    d = amap.element("TW").delta(12.0)
    # more downforce (lift falls) on the raised right side, less on the left
    assert d.CL_right == pytest.approx(-0.0516 + 0.005112)
    assert d.CL_left == pytest.approx(0.0516 + 0.005112)
    # side force toward the raised side: to the right, i.e. negative y
    assert d.CS_rear == pytest.approx(-0.08628)


def test_front_wing_elements_only_touch_their_own_side(amap):
    left = amap.element("FW_L").delta(10.0)
    assert left.CL_right == 0.0 and left.CL_left == pytest.approx(-0.0817)


def test_wheel_lift_shares_sum_to_the_total_and_keep_the_axle_loads(amap):
    c = amap.nominal + amap.element("RW").delta(25.0) + amap.element("TW").delta(-7.0)
    fl, fr, rl, rr = VehicleModel.wheel_lift_coefficients(c)
    assert fl + fr == pytest.approx(c.CL_front)
    assert rl + rr == pytest.approx(c.CL_rear)
    assert fl / fr == pytest.approx(c.CL_left / c.CL_right)


def test_map_errors_name_the_key(tmp_path):
    from aerokit.core.contract.errors import ConfigError

    bad = tmp_path / "m.toml"
    bad.write_text('[nominal]\nCL_front = "x"\n[elements.A]\nrange = [1, 0]\nCLX = [1]\n')
    with pytest.raises(ConfigError) as info:
        PolynomialAeroMap.load(bad)
    text = str(info.value)
    assert "nominal.CL_front: must be a finite number" in text
    assert "elements.A.range: must be [low, high] with low < high" in text
    assert "elements.A.CLX: unknown key" in text


@pytest.mark.parametrize("text, message", [
    ("nominal = 5\n", "nominal: must be a table of the body's coefficients"),
    ('elements = "RW"\n', "elements: must be a table of one [elements.NAME] table per element (got 'RW')"),
    ("[elements.A]\nrange = [0, 1]\nunit = 5\n", "elements.A.unit: must be a string"),
])
def test_map_tables_of_the_wrong_type_are_named(tmp_path, text, message):
    from aerokit.core.contract.errors import ConfigError

    bad = tmp_path / "m.toml"
    bad.write_text(text)
    with pytest.raises(ConfigError, match=re.escape(f"{bad}: {message}")):
        PolynomialAeroMap.load(bad)


def test_static_wing_symbolic_angle(plugins):
    from aerokit.core.config.load import load_config
    from aerokit.core.ocp.build import build_model

    cfg = load_config(CONFIGS / "paper" / "c1.toml", plugins.registry)
    model = build_model(cfg)
    rw = model.devices[1]
    a = ca.SX.sym("a")
    f = ca.Function("f", [a], [rw.aero({"angle": a}).CL_rear])
    assert float(f(10.0)) == pytest.approx(-0.11398)
    (p,) = rw.parameters()
    assert (p.lower, p.upper, p.optimise, p.unit) == (0.0, 30.0, True, "deg")
