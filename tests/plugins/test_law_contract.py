"""aerokit.testing.check_law: the built-in law families keep the contract, and the check catches
broken families, each with a message naming the problem."""

import attrs
import casadi as ca
import pytest

from aerokit import Coefficient, ConfigError, ControlLaw, VarSpec
from aerokit.config import field
from aerokit.plugins.control_laws import ConstantLaw, LinearLaw, QuadraticLaw, TableLaw
from aerokit.testing import ContractError, check_law


def test_the_builtin_families_keep_the_contract():
    check_law(ConstantLaw, partition_of_unity=True)
    check_law(LinearLaw, {"inputs": ["vx^2", "ax", "ay"]})
    check_law(QuadraticLaw, {"inputs": ["vx", "ay", "drive"]})
    check_law(TableLaw, {"inputs": ["vx", "ay"], "knots": [5, 4]}, partition_of_unity=True)
    check_law(TableLaw, {"inputs": ["brake"], "knots": [2], "degree": 1}, partition_of_unity=True)
    law = check_law(TableLaw, {"inputs": ["state.angle", "vx"], "knots": [3, 4], "ranges": [[0.0, 10.0], [20, 60]]},
                    sizes={"state.angle": 5.0}, partition_of_unity=True,
                    control=VarSpec(name="tilt", unit="deg", lower=-10.0, upper=10.0, initial=0.0))
    assert [(c.lower, c.upper, c.initial) for c in law.coefficients()] == [(-10.0, 10.0, 0.0)] * 12


def test_a_table_the_config_refuses_is_a_config_error():
    with pytest.raises(ConfigError, match="knots"):
        check_law(TableLaw, {"inputs": ["vx"], "knots": [1]})


@attrs.frozen(kw_only=True)
class OneConfig:
    signal: str = field(default="vx", unit="-", doc="the signal it reads")


class _Broken(ControlLaw):
    """u = c0 + c1 x: a linear law in one signal, broken in one way by each subclass."""

    Config = OneConfig

    def inputs(self):
        return (self.config.signal,)

    def coefficients(self):
        return (Coefficient(name="c0", lower=0.0, upper=30.0, initial=8.0), Coefficient(name="c1"))

    def basis(self, signals):
        return [1.0, signals[self.config.signal]]


class WrongLength(_Broken):
    def basis(self, signals):
        return [1.0]


class UnknownSignal(_Broken):
    def inputs(self):
        return ("speed",)


class NaNSomewhere(_Broken):
    def basis(self, signals):
        return [1.0, ca.log(signals["vx"] - 1.0)]  # NaN below vx = 50 m/s (the scaled value 1)


class FreeSymbol(_Broken):
    def basis(self, signals):
        return [1.0, ca.SX.sym("vx")]  # a symbol of its own, not the signal it is given


class BadCoefficients(_Broken):
    def coefficients(self):
        return (Coefficient(name="c0", lower=0.0, upper=30.0, initial=40.0), Coefficient(name="c0"))


class NoDocs(_Broken):
    @attrs.frozen(kw_only=True)
    class Config:
        signal: str = "vx"


class NotAPartition(_Broken):
    """Two hat functions that do not add up to one between their peaks."""

    def coefficients(self):
        return (Coefficient(name="lo", lower=0.0, upper=30.0), Coefficient(name="hi", lower=0.0, upper=30.0))

    def basis(self, signals):
        x = signals["vx"]
        return [ca.exp(-(x - 0.2) ** 2), ca.exp(-(x - 2.0) ** 2)]


@pytest.mark.parametrize("cls, message", [
    (WrongLength, r"basis\(signals\): returned 1 basis functions for 2 coefficients \(c0, c1\); expected one per "
                  "coefficient"),
    (UnknownSignal, r"inputs\(\): 'speed' is not a signal a law may read; the signals: vx, ax"),
    (NaNSomewhere, r"basis\(signals\) \(each signal divided by its typical size\): NaN or infinite value at "
                   r"\{vx = 0.2\}"),
    (FreeSymbol, r"basis\(signals\) \(.*\): uses symbols that are not its inputs"),
    (BadCoefficients, r"coefficients\(\): the name 'c0' is used twice(.|\n)*'c0' starts at 40, outside its bounds "
                      r"\[0, 30\]"),
    (NoDocs, r"Config field 'signal': declared without aerokit.config.field"),
])
def test_a_broken_family_is_caught(cls, message):
    with pytest.raises(ContractError, match=message):
        check_law(cls)


def test_a_state_signal_needs_its_size():
    with pytest.raises(ContractError, match=r"'state.angle' is a state of the device; give check_law its typical "
                                            r"size, sizes=\{'state.angle': ...\}"):
        check_law(_Broken, {"signal": "state.angle"})
    check_law(_Broken, {"signal": "state.angle"}, sizes={"state.angle": 2.0})


def test_a_false_partition_of_unity_claim_is_caught():
    check_law(NotAPartition)  # finite everywhere: only the claim is false
    with pytest.raises(ContractError, match=r"claimed to be a partition of unity, but at the scaled signals "
                                            r"\{vx = 0.2\} it sums to 1.0\d*; expected basis functions >= 0"):
        check_law(NotAPartition, partition_of_unity=True)
    with pytest.raises(ContractError, match=r"partition of unity(.|\n)*item 1 is -"):
        check_law(_Broken, {"signal": "ay"}, partition_of_unity=True)  # 1 and ay: sums to 1 + ay, ay < 0 too


def test_a_class_that_is_no_law_is_refused():
    with pytest.raises(ContractError, match="is not an aerokit.ControlLaw subclass"):
        check_law(OneConfig)
