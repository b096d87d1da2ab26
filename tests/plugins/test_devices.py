"""Active-aero devices: maps at sample angles, symmetry, tilt signs, linking, NLP bounds."""

from pathlib import Path

import attrs
import casadi as ca
import numpy as np
import pytest

from aerokit import BuildContext, PolynomialAeroMap
from aerokit.core.config.load import load_config
from aerokit.core.config.structure import load_component_config
from aerokit.plugins.split_front_wing import SplitFrontWing
from aerokit.plugins.tilt_rear_wing import TiltRearWing
from tests.conftest import CONFIGS, wings

MAP = PolynomialAeroMap.load(CONFIGS / "aero" / "drivaer-hpf-table4.toml")


@pytest.fixture(scope="module")
def ctx():
    from aerokit.core.host.plugins import make_plugin_manager

    cfg = load_config(CONFIGS / "paper" / "c1.toml", make_plugin_manager().registry)
    return BuildContext(vehicle=cfg.vehicle, aero_map=MAP, base_dir=Path("."))


def device(cls, ctx, **table):
    cfg = load_component_config(cls.Config, table, path="devices[0]", source="test")
    return cls(name="dev", config=cfg, context=ctx)


def evaluate(dev, values):
    syms = {k: ca.SX.sym(k) for k in values}
    c = dev.aero(syms)
    f = ca.Function("f", list(syms.values()), [ca.vertcat(c.CL_front, c.CL_rear, c.CL_left, c.CL_right, c.CD,
                                                           c.CS_front, c.CS_rear)])
    return dict(zip(("CL_front", "CL_rear", "CL_left", "CL_right", "CD", "CS_front", "CS_rear"),
                    np.array(f(*values.values())).ravel()))


def test_split_wing_elements_at_10_deg_match_table_4(ctx):
    dev = device(SplitFrontWing, ctx, left="active", right="active")
    assert [c.name for c in dev.controls()] == ["angle_left", "angle_right"]
    c = evaluate(dev, {"angle_left": 10.0, "angle_right": 0.0})
    assert c["CL_front"] == pytest.approx(-0.0975) and c["CL_left"] == pytest.approx(-0.0817)
    assert c["CL_right"] == 0.0 and c["CL_rear"] == pytest.approx(0.0158)


def test_linked_split_wing_equals_two_equal_elements(ctx):
    linked = device(SplitFrontWing, ctx, left="active", right="linked")
    pair = device(SplitFrontWing, ctx, left="active", right="active")
    assert [c.name for c in linked.controls()] == ["angle"]
    for a in (0.0, 3.3, 10.0):
        assert evaluate(linked, {"angle": a}) == pytest.approx(evaluate(pair, {"angle_left": a, "angle_right": a}))


def test_symmetric_devices_give_no_side_force_and_equal_sides(ctx):
    wing = device(SplitFrontWing, ctx, left="active", right="linked")
    rear = device(TiltRearWing, ctx, aoa="active", tilt="off")
    for a in (2.0, 7.0, 10.0):
        c = evaluate(wing, {"angle": a})
        assert c["CS_front"] == c["CS_rear"] == 0.0 and c["CL_left"] == pytest.approx(c["CL_right"])
    for a in (0.0, 12.0, 30.0):
        c = evaluate(rear, {"aoa": a})
        assert c["CS_rear"] == 0.0 and c["CL_left"] == pytest.approx(c["CL_right"])


def test_rear_wing_at_30_deg_matches_the_polynomials_of_table_4(ctx):
    rear = device(TiltRearWing, ctx, aoa="active", tilt="off")
    c = evaluate(rear, {"aoa": 30.0})
    p_rear = (-2.18e-2, 1.11e-3, 1.56e-5, -2.75e-6, 4.92e-8)
    assert c["CL_rear"] == pytest.approx(sum(p * 30.0 ** (i + 1) for i, p in enumerate(p_rear)))
    assert c["CD"] == pytest.approx(2.9e-3 * 30 + 7.87e-5 * 900)  # nearly 0.16 (Section 6.1)


@pytest.mark.parametrize("tilt", [4.0, 12.0])
def test_positive_tilt_raises_the_right_side(ctx, tilt):
    rear = device(TiltRearWing, ctx, aoa="off", tilt="active")
    pos, neg = evaluate(rear, {"tilt": tilt}), evaluate(rear, {"tilt": -tilt})
    # the raised side gains downforce (its lift falls) and the side force points toward it
    assert pos["CL_right"] < 0 < pos["CL_left"]
    assert pos["CS_rear"] < 0  # to the right (y is to the left)
    # mirror symmetry: negative tilt is the mirror image
    assert neg["CL_left"] == pytest.approx(pos["CL_right"]) and neg["CS_rear"] == pytest.approx(-pos["CS_rear"])
    assert pos["CS_front"] == 0.0


def test_static_modes_make_parameters(ctx):
    wing = device(SplitFrontWing, ctx, left="static", right="linked",
                  static_angle={"optimise": True, "min": 0.0, "max": 10.0, "value": 5.0})
    assert wing.controls() == () and wing.parameters()[0].optimise
    rear = device(TiltRearWing, ctx, aoa="static", static_aoa=8.0, tilt="static", static_tilt=-3.0)
    assert {p.name: p.value for p in rear.parameters()} == {"aoa": 8.0, "tilt": -3.0}


def test_config_errors(ctx):
    from aerokit.core.contract.errors import ConfigError

    with pytest.raises(ConfigError, match="cannot both be 'linked'"):
        device(SplitFrontWing, ctx, left="linked", right="linked")
    with pytest.raises(ConfigError, match="must be one of 'active', 'static', 'off'"):
        device(TiltRearWing, ctx, aoa="sometimes")
    with pytest.raises(ValueError, match="inside the aero map's range"):
        device(SplitFrontWing, ctx, left="active", right="linked", max_angle=15.0)


def test_table_5_rate_limits_and_bounds_reach_the_nlp(session_plugins, tmp_path):
    from aerokit.core.ocp.build import build_problem
    from tests.conftest import C4_DEVICES, write_config

    path = write_config(tmp_path, '[track]\nname = "quickstart"\n[grid]\nstep = 20.0\n' + C4_DEVICES)
    prob = build_problem(load_config(path, session_plugins.registry), session_plugins)
    names = [c.name for c in prob.model.controls]
    assert names == ["delta", "Te", "Tb", "front_wing.angle_left", "front_wing.angle_right", "rear_wing.aoa",
                     "rear_wing.tilt"]
    lay = prob.layout
    for name, (lo, hi), rate in [("front_wing.angle_left", (0, 10), 20.0), ("rear_wing.aoa", (0, 30), 60.0),
                                 ("rear_wing.tilt", (-12, 12), 24.0), ("delta", (-0.4, 0.4), 0.1)]:
        i = names.index(name)
        idx = lay.u(np.arange(lay.N), i)
        assert np.allclose(prob.lbx[idx] * prob.scale[idx], lo) and np.allclose(prob.ubx[idx] * prob.scale[idx], hi)
        rows = prob.rate_rows[name]
        assert np.allclose(prob.ubg[rows] * prob.model.controls[i].scale, rate)


def test_each_device_declares_the_elements_it_drives(ctx):
    assert device(SplitFrontWing, ctx, left="active", right="linked").elements() == ("FW_L", "FW_R")
    assert device(TiltRearWing, ctx, aoa="active", tilt="off").elements() == ("RW",)
    assert device(TiltRearWing, ctx, aoa="static", static_aoa=5.0, tilt="active").elements() == ("RW", "TW")


def test_one_element_one_device_goes_through_the_interface(tmp_path):
    """A third-party device that declares RW cannot join a rear wing on RW; one that declares none can."""
    from aerokit import AeroCoefficients, Device, hookimpl
    from aerokit.core.contract.errors import ConfigError
    from aerokit.core.host.plugins import make_plugin_manager
    from aerokit.core.ocp.build import build_model
    from tests.conftest import write_config

    from aerokit.config import field

    @attrs.frozen(kw_only=True)
    class FlapConfig:
        drives: tuple[str, ...] = field(default=(), doc="the aero-map elements it drives")

    class Flap(Device):
        Config = FlapConfig

        def aero(self, values):
            return AeroCoefficients(CD=-0.01)

        def elements(self):
            return self.config.drives

    class FlapPlugin:
        @hookimpl
        def aerokit_register_devices(self, registry):
            registry.add_device("flap", Flap)

    reg = make_plugin_manager(extra=[("flap_plugin", FlapPlugin())]).registry
    body = '[track]\nname = "quickstart"\n' + wings() + '[[devices]]\nname = "flap"\nplugin = "flap"\n'
    model = build_model(load_config(write_config(tmp_path, body), reg))
    assert [d.name for d in model.devices] == ["front_wing", "rear_wing", "flap"]
    path = write_config(tmp_path, body + 'drives = ["RW"]\n', "clash.toml")
    with pytest.raises(ConfigError, match=r"clash\.toml: devices\.flap: drives aero-map element 'RW', "
                                          r"which devices\.rear_wing \(in .*clash\.toml\) already drives"):
        build_model(load_config(path, reg))
