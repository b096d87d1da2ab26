"""What the public API gives plugin authors: a BuildContext outside a run (from the car that ships
with aerokit), the formulas the built-ins use, the force-height rule and the aero-map lookup."""

import math

import casadi as ca
import pytest

import aerokit
from aerokit import ConfigError, build_context, magic_formula, magic_formula_peak
from aerokit.config import Param, field, height_field
from tests.conftest import CAR, CONFIGS


def test_the_default_context_is_the_study_car_shipped_as_package_data():
    ctx = build_context()
    assert ctx.vehicle.mass == 1565.0 and ctx.vehicle.h_rw == 1.28
    assert sorted(ctx.aero_map.elements) == ["FW_L", "FW_R", "RW", "TW"]
    assert ctx.aero_map.nominal.CD == pytest.approx(0.346)
    # the packaged files are the checkout's configs (aerokit/data links to them, a wheel copies them)
    from aerokit.core.config.context import car_file

    assert car_file().read_text() == CAR.read_text()


def test_a_context_with_changed_vehicle_keys_another_map_or_none():
    ctx = build_context(vehicle={"h_rw": 1.1, "steering": {"max_angle": 0.3}}, aero_map=None)
    assert ctx.vehicle.h_rw == 1.1 and ctx.vehicle.steering.max_angle == 0.3
    assert ctx.vehicle.steering.rate_limit == 0.1 and ctx.aero_map is None  # the rest from the car
    other = build_context(CONFIGS / "quickstart.toml", aero_map=CONFIGS / "aero" / "drivaer-hpf-table4.toml")
    assert other.base_dir == CONFIGS and "RW" in other.aero_map.elements


def test_a_bad_vehicle_key_is_a_config_error_naming_it():
    with pytest.raises(ConfigError, match=r"vehicle.mass: must be > 0"):
        build_context(vehicle={"mass": -1.0})
    with pytest.raises(ConfigError, match="vehicle.wing_span: unknown key"):
        build_context(vehicle={"wing_span": 1.0})


def test_magic_formula_is_eqs_11_12_and_its_peak_is_where_it_peaks():
    x = ca.SX.sym("x")
    f = ca.Function("mf", [x], [magic_formula(6.0, 2.3, 0.9, 1000.0, x)])
    peak = magic_formula_peak(6.0, 2.3, 0.9)
    bx = 6.0 * 0.1
    assert float(f(0.1)) == pytest.approx(1000.0 * math.sin(2.3 * math.atan(bx - 0.9 * (bx - math.atan(bx)))))
    assert float(f(peak)) == pytest.approx(1000.0)  # D at the peak
    assert float(f(peak - 0.01)) < 1000.0 and float(f(peak + 0.01)) < 1000.0


def test_built_ins_and_contrib_use_the_public_formulas():
    from aerokit.plugins import pacejka96

    assert pacejka96.magic_formula is aerokit.magic_formula
    tyre = pytest.importorskip("aerokit_tyre_combined.tyre")
    assert tyre.magic_formula is aerokit.magic_formula and tyre.magic_formula_peak is aerokit.magic_formula_peak


def test_force_height_is_the_configs_height_else_the_rear_wing_height():
    import attrs

    from aerokit import AeroCoefficients, Device
    from aerokit.testing import build

    @attrs.frozen(kw_only=True)
    class LipConfig:
        angle: Param = field(unit="deg", range=(0.0, 5.0), default=Param(value=1.0), doc="lip angle")
        height: float | None = height_field()

    class Lip(Device):
        Config = LipConfig

        def aero(self, values):
            return AeroCoefficients()

    assert build(Lip).force_height() == 1.28  # vehicle h_rw of the study's car
    assert build(Lip, {"height": 0.2}).force_height() == 0.2
    with pytest.raises(ConfigError, match="height: must be > 0"):
        build(Lip, {"height": -0.2})


def test_aero_map_for_reads_a_file_or_the_runs_map():
    ctx = build_context()
    assert ctx.aero_map_for() is ctx.aero_map
    assert "FW_L" in ctx.aero_map_for(CONFIGS / "aero" / "drivaer-hpf-table4.toml").elements
    with pytest.raises(ValueError, match="no aero map"):
        build_context(aero_map=None).aero_map_for()
