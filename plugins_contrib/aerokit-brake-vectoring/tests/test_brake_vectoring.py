"""Brake vectoring keeps aerokit's plugin contract, its offsets, yaw moment and brake power match
hand numbers, and on the quick start at 40 m it converges, costs no lap time and reports the
energy its braking dissipates."""

import tomllib
from pathlib import Path

import casadi as ca
import pytest

from aerokit import PointState
from aerokit.testing import build, check_device

pytest.importorskip("aerokit_brake_vectoring", reason="install plugins_contrib/aerokit-brake-vectoring to run its tests")
from aerokit_brake_vectoring import BrakeVectoring  # noqa: E402

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "c1-brake-vectoring-quickstart.toml"


def test_contract():
    check_device(BrakeVectoring, {}, symmetric=True)
    check_device(BrakeVectoring, {"axles": "front", "max_torque": 800.0}, symmetric=True)
    check_device(BrakeVectoring, {"axles": "rear", "regularisation": [0.0, 0.001, 0.1]}, symmetric=True)


def _offsets(dev, **given):
    names = [v.name for v in dev.controls()]
    syms = {n: ca.SX.sym(n) for n in names}
    f = ca.Function("f", list(syms.values()), [ca.vertcat(*dev.chassis_inputs(syms)["wheel_torque_offsets"])])
    return [float(x) for x in f(*[given.get(n, 0.0) for n in names]).full().ravel()]


def test_each_wheel_is_braked_by_its_own_control_and_never_driven():
    dev = build(BrakeVectoring, {})
    assert [v.name for v in dev.controls()] == ["front_left", "front_right", "rear_left", "rear_right"]
    assert all(v.lower == 0.0 and v.upper == 1500.0 for v in dev.controls())
    assert _offsets(dev, front_left=300.0, rear_right=200.0) == [-300.0, 0.0, 0.0, -200.0]
    assert _offsets(dev) == [0.0] * 4  # held at zero: the car without it


def test_an_axle_not_vectored_is_left_alone():
    dev = build(BrakeVectoring, {"axles": "rear"})
    assert [v.name for v in dev.controls()] == ["rear_left", "rear_right"]
    assert _offsets(dev, rear_left=500.0) == [0.0, 0.0, -500.0, 0.0]


def test_yaw_moment_and_brake_power_by_hand():
    dev = build(BrakeVectoring, {})
    vehicle = dev.context.vehicle
    b = {n: ca.SX.sym(n) for n in ("front_left", "front_right", "rear_left", "rear_right")}
    omega = ca.SX.sym("omega", 4)
    point = PointState(s=0.0, kappa=0.0, vx=30.0, vy=0.0, yaw_rate=0.0, ax=0.0, ay=0.0,
                       wheel_torques=(0.0,) * 4, wheel_speeds=tuple(omega[i] for i in range(4)))
    outs = {o.name: o for o in dev.outputs(b, point)}
    assert outs["brake_power"].integrate and outs["brake_power"].unit == "W"
    f = ca.Function("f", [*b.values(), omega], [outs["yaw_moment"].expr, outs["brake_power"].expr])
    speeds = [100.0, 101.0, 99.0, 102.0]
    yaw, power = (float(x) for x in f(400.0, 0.0, 0.0, 250.0, speeds))
    # right minus left offsets: +400 front (left braked), -250 rear (right braked), through t / (2 r_w)
    assert yaw == pytest.approx((400.0 - 250.0) * vehicle.track_width / (2 * vehicle.wheel_radius), rel=1e-12)
    assert power == pytest.approx(400.0 * 100.0 + 250.0 * 102.0, rel=1e-12)


def test_registered_through_its_entry_point():
    from importlib.metadata import entry_points

    eps = [ep for ep in entry_points(group="aerokit") if ep.name == "brake_vectoring"]
    assert len(eps) == 1 and eps[0].dist.name == "aerokit-brake-vectoring"
    assert eps[0].load().BrakeVectoring is BrakeVectoring


@pytest.fixture(scope="module")
def laps(tmp_path_factory):
    """The example and the same configuration without the device (its extends and grid)."""
    import aerokit

    doc = tomllib.loads(EXAMPLE.read_text())
    plain = tmp_path_factory.mktemp("plain") / "plain.toml"
    plain.write_text(f'extends = "{(EXAMPLE.parent / doc["extends"]).resolve().as_posix()}"\n'
                     f'[grid]\nstep = {doc["grid"]["step"]}\n')
    return aerokit.solve(EXAMPLE), aerokit.solve(plain)


def test_the_example_converges_and_costs_no_lap_time(laps):
    vectored, plain = laps
    assert vectored.success, vectored.solver.return_status
    assert plain.success, plain.solver.return_status
    assert vectored.laptime <= plain.laptime + 1e-3
    # and it is used: some wheel is braked by more than 100 N m somewhere
    assert max(vectored[f"brake_vectoring.{n}"].max() for n in ("front_left", "front_right", "rear_left",
                                                                "rear_right")) > 100.0


def test_the_example_reports_the_energy_its_braking_dissipates(laps):
    vectored, _ = laps
    energy = vectored.integrals["brake_vectoring.brake_power"]
    assert energy["unit"] == "J" and energy["net"] >= 0.0 and energy["negative"] == 0.0
    shown = {(s.component, s.name): s for s in vectored.summaries}[("brake_vectoring", "brake_energy")]
    assert shown.unit == "kWh" and shown.value == pytest.approx(energy["net"] / 3.6e6, rel=1e-9)
    assert vectored["brake_vectoring.brake_power"].min() >= 0.0
