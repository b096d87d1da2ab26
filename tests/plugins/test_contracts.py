"""The built-ins pass aerokit.testing's contract checks, and the checks catch broken plugins."""

import attrs
import casadi as ca
import pytest

from aerokit import AeroCoefficients, Device, ParamSpec, VarSpec
from aerokit.plugins.electric_4wd import Electric4WD
from aerokit.plugins.pacejka96 import Pacejka96
from aerokit.plugins.split_front_wing import SplitFrontWing
from aerokit.plugins.static_wing import StaticWing
from aerokit.plugins.tilt_rear_wing import TiltRearWing
from aerokit.testing import ContractError, check_device, check_powertrain, check_tyre, default_context
from tests.conftest import CAR


def _table(section):
    import tomllib

    t = dict(tomllib.loads(CAR.read_text())[section])
    t.pop("plugin")
    return t


def test_builtin_devices_keep_the_contract():
    check_device(StaticWing, {"elements": ["RW"], "angle": {"optimise": True, "min": 0.0, "max": 30.0}},
                 symmetric=True)
    check_device(SplitFrontWing, {"left": "active", "right": "linked"}, symmetric=True)
    check_device(SplitFrontWing, {"left": "active", "right": "active"})
    check_device(TiltRearWing, {"aoa": "active", "tilt": "off"}, symmetric=True)
    check_device(TiltRearWing, {"aoa": "active", "tilt": "active"})


def test_builtin_tyre_and_powertrain_keep_the_contract():
    check_tyre(Pacejka96, _table("tyre"))
    check_powertrain(Electric4WD, _table("powertrain"))


def test_a_false_symmetry_claim_is_caught():
    with pytest.raises(ContractError, match="claims symmetry"):
        check_device(TiltRearWing, {"aoa": "active", "tilt": "active"}, symmetric=True)




@attrs.frozen
class EmptyConfig:
    pass


class NoBound(Device):
    Config = EmptyConfig

    def controls(self):
        return (VarSpec(name="x", unit="-", lower=0.0, scale=1.0),)  # no upper bound

    def aero(self, values):
        return AeroCoefficients(CD=values["x"])


class NaNAtBound(Device):
    Config = EmptyConfig

    def controls(self):
        return (VarSpec(name="x", unit="deg", lower=0.0, upper=1.0, scale=1.0),)

    def aero(self, values):
        return AeroCoefficients(CD=ca.log(values["x"]))  # -inf at the lower bound


class NoUnit(Device):
    Config = EmptyConfig

    def parameters(self):
        return (ParamSpec(name="p", unit="", value=1.0, lower=0.0, upper=2.0),)

    def aero(self, values):
        return AeroCoefficients()


@pytest.mark.parametrize("cls, message", [(NoBound, "'x' is a control within \\[0, inf\\] -; expected finite bounds"),
                                          (NaNAtBound, "NaN or infinite value at {x = 0}"),
                                          (NoUnit, "parameters\\(\\): 'p' has no unit")])
def test_broken_devices_are_caught(cls, message):
    with pytest.raises(ContractError, match=message):
        check_device(cls, {}, context=default_context())


def test_a_device_with_a_state_is_checked_with_its_state_among_the_values():
    """aero, outputs and state_rates see the device's states, as the model hands them over; a rate
    left out, or a state named like a control, is caught and named."""
    from tests.lagged_flap import LaggedFlap

    check_device(LaggedFlap, {}, context=default_context())

    class NoRate(LaggedFlap):
        def state_rates(self, values, point):
            return {}

    with pytest.raises(ContractError, match="state_rates\\(values, point\\): has no rate for state 'angle'"):
        check_device(NoRate, {}, context=default_context())

    class Clash(LaggedFlap):
        def controls(self):
            return (VarSpec(name="angle", unit="deg", lower=0.0, upper=10.0, scale=10.0),)

    with pytest.raises(ContractError, match="'angle' is both a control and a state"):
        check_device(Clash, {}, context=default_context())
