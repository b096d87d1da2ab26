"""The rbf law family: its contract, its basis against hand numbers, its configuration errors, and
a quick-start lap on which the law's weights are optimised with the lap."""

import math
import tomllib
from pathlib import Path

import pytest

from aerokit import ConfigError, VarSpec
from aerokit.testing import check_law

pytest.importorskip("aerokit_law_rbf", reason="install plugins_contrib/aerokit-law-rbf to run its tests")
from aerokit_law_rbf import RBFConfig, RBFLaw, rbf_basis  # noqa: E402

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "c2-rbf-quickstart.toml"
AOA = VarSpec(name="aoa", unit="deg", lower=0.0, upper=30.0, initial=8.0, scale=10.0)


def _law(**config):
    return RBFLaw(config=RBFConfig(**config), control=AOA)


def test_contract():
    check_law(RBFLaw, {"inputs": ["vx"], "centres": [5]}, partition_of_unity=True)
    law = check_law(RBFLaw, {"inputs": ["vx", "ay"], "centres": [4, 3]}, partition_of_unity=True, control=AOA)
    assert len(law.coefficients()) == 12 and {(c.lower, c.upper, c.initial) for c in law.coefficients()} == {
        (0.0, 30.0, 8.0)}  # each weight within the control's bounds, from its initial value
    check_law(RBFLaw, {"inputs": ["ax"], "centres": [12], "width": 0.05}, partition_of_unity=True)  # narrow
    check_law(RBFLaw, {"inputs": ["state.angle", "brake"], "centres": [3, 2], "ranges": [[0.0, 30.0], [0.0, 1.0]],
                       "width": 3.0}, sizes={"state.angle": 10.0}, partition_of_unity=True)


def test_the_basis_against_hand_numbers():
    # two centres at 0 and 1, a narrow width (0.1 of the spacing): at a centre, that centre only
    b = rbf_basis(0.0, 0.0, 1.0, 2, width=0.1)
    assert b[0] == pytest.approx(1.0, abs=1e-20) and b[1] == pytest.approx(math.exp(-50.0) / (1 + math.exp(-50.0)))
    assert rbf_basis(1.0, 0.0, 1.0, 2, width=0.1)[1] == pytest.approx(1.0)
    # half-way between them: equal shares, at any width
    assert rbf_basis(0.5, 0.0, 1.0, 2, width=0.1) == pytest.approx([0.5, 0.5])
    assert rbf_basis(0.5, 0.0, 1.0, 2, width=1.0) == pytest.approx([0.5, 0.5])
    # width 1 at a centre: g = 1 and exp(-1/2), normalised
    e = math.exp(-0.5)
    assert rbf_basis(0.0, 0.0, 1.0, 2, width=1.0) == pytest.approx([1 / (1 + e), e / (1 + e)])
    # three centres 0, 0.5, 1 (spacing 0.5, so s = 0.5), at the middle: exp(-1/2), 1, exp(-1/2)
    assert rbf_basis(0.5, 0.0, 1.0, 3, width=1.0) == pytest.approx([e / (1 + 2 * e), 1 / (1 + 2 * e), e / (1 + 2 * e)])
    # width 2 (s = 1), at 0: 1, exp(-1/8), exp(-1/2)
    g = [1.0, math.exp(-0.125), math.exp(-0.5)]
    assert rbf_basis(0.0, 0.0, 1.0, 3, width=2.0) == pytest.approx([x / sum(g) for x in g])
    # far outside the range, narrow: the edge centre's weight, no 0 / 0
    assert rbf_basis(40.0, 0.0, 1.0, 3, width=0.05) == pytest.approx([0.0, 0.0, 1.0])


def test_the_law_scales_its_signals_and_its_products_sum_to_one():
    # vx over 20..60 m/s is 0.4..1.2 scaled (typical size 50 m/s): at 20 m/s the first centre
    e = math.exp(-0.5)
    assert _law(inputs=["vx"], centres=[2], ranges=[[20.0, 60.0]]).basis({"vx": 0.4}) == pytest.approx(
        [1 / (1 + e), e / (1 + e)])
    law = _law(inputs=["vx", "ay"], centres=[4, 3])
    for vx, ay in ((0.3, -1.5), (1.0, 0.0), (1.7, 0.9), (3.0, 5.0)):
        b = law.basis({"vx": vx, "ay": ay})
        assert len(b) == 12 and sum(b) == pytest.approx(1.0, abs=1e-12) and min(b) >= 0.0
    # the product: at vx's first centre and half-way between ay's second and third, narrow
    law = _law(inputs=["vx", "ay"], centres=[2, 3], ranges=[[20.0, 60.0], [-9.81, 9.81]], width=0.1)
    b = law.basis({"vx": 0.4, "ay": 0.5})
    assert b == pytest.approx([0.0, 0.5, 0.5, 0.0, 0.0, 0.0], abs=1e-12)  # (vx, ay) pairs, ay fastest


@pytest.mark.parametrize("table, message", [
    ({"inputs": ["vx"], "centres": [13]}, "centres: give a whole number from 2 to 12"),
    ({"inputs": ["vx"], "centres": [3.5]}, r"centres\[0\]: must be an integer"),
    ({"inputs": ["vx", "ay"], "centres": [3]}, "centres: give one number of centres per input"),
    ({"inputs": ["state.angle"], "centres": [3]}, "a device's state has no default range"),
    ({"inputs": ["speed"], "centres": [3]}, "unknown signal 'speed'"),
    ({"inputs": ["vx", "ay", "ax"], "centres": [2, 2, 2]}, "give one or two signals"),
    ({"inputs": ["vx"], "centres": [3], "ranges": [[60.0, 20.0]]}, "low < high"),
    ({"inputs": ["vx"], "centres": [3], "width": 0.0}, r"width: must be > 0"),
])
def test_bad_configurations_are_reported(table, message):
    with pytest.raises(ConfigError, match=message):
        check_law(RBFLaw, table)


def test_registered_through_its_entry_point():
    from importlib.metadata import entry_points

    eps = [ep for ep in entry_points(group="aerokit") if ep.dist.name == "aerokit-law-rbf"]
    assert len(eps) == 1 and eps[0].load().RBFLaw is RBFLaw


def test_the_example_solves_and_the_law_is_no_faster_than_the_open_loop():
    import aerokit

    law = aerokit.solve(EXAMPLE)
    doc = tomllib.loads(EXAMPLE.read_text())  # the same config without the law: the open loop
    doc["extends"] = (EXAMPLE.parent / doc["extends"]).resolve().as_posix()
    assert doc["grid"]["step"] == 40.0
    for dev in doc["devices"]:
        dev.pop("law")
    open_loop = aerokit.solve(doc)
    assert law.success and open_loop.success
    weights = [p for p in law.parameters if p.name.startswith("rear_wing.law.aoa.")]
    assert [p.name for p in weights] == [f"rear_wing.law.aoa.w{i}_{j}" for i in range(4) for j in range(3)]
    assert all(0.0 - 1e-6 <= p.value <= 30.0 + 1e-6 for p in weights)
    assert not any(p.name.startswith("rear_wing.law.") for p in open_loop.parameters)
    assert law.laptime >= open_loop.laptime - 1e-4  # a law restricts the free schedule
