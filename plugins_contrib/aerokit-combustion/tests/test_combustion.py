"""The engine keeps aerokit's plugin contract; its torque curve, ratio and brakes give the numbers
they should; and a lap with it and the diffuser solves."""

import math
import os
import subprocess
import sys
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

import aerokit
from aerokit.testing import build, check_powertrain

pytest.importorskip("aerokit_combustion", reason="install plugins_contrib/aerokit-combustion to run its tests")
from aerokit_combustion import RearCombustion, torque_curve  # noqa: E402

CURVE = ((1000.0, 320.0), (3000.0, 430.0), (5500.0, 500.0), (7500.0, 460.0), (8500.0, 380.0))
CAR = Path(__file__).resolve().parents[3] / "configs" / "cars" / "drivaer-hpf.toml"


def test_contract_fixed_and_optimised():
    check_powertrain(RearCombustion)
    check_powertrain(RearCombustion, {"final_drive": {"optimise": True, "min": 2.5, "max": 5.5},
                                      "brake_balance": {"optimise": True, "min": 0.4, "max": 0.9}})


def test_torque_curve_follows_the_table_between_its_corners():
    mids = [0.5 * (a[0] + b[0]) for a, b in zip(CURVE, CURVE[1:])]
    want = [0.5 * (a[1] + b[1]) for a, b in zip(CURVE, CURVE[1:])]
    got = torque_curve(CURVE, np.array(mids), 250.0)
    assert got == pytest.approx(want, abs=1.5)  # the rounding reaches into the middles by about 1 N m
    assert torque_curve(CURVE, np.array([0.0, 12000.0]), 250.0) == pytest.approx([320.0, 380.0], abs=1.0)
    rpm = ca.SX.sym("rpm")  # one function for the model and the guess
    sym = ca.Function("t", [rpm], [torque_curve(CURVE, rpm, 250.0)])
    assert [float(sym(x)) for x in mids] == pytest.approx(list(got), rel=1e-12)


def test_engine_torque_goes_through_the_ratio_to_the_rear_and_brakes_split_by_the_balance():
    pt = build(RearCombustion)
    values = {"Te": ca.DM(400.0), "Tb": ca.DM(-1000.0), "final_drive": ca.DM(3.8), "brake_balance": ca.DM(0.65)}
    fl, fr, rl, rr = (float(t) for t in pt.wheel_torques(values))
    assert fl == fr == pytest.approx(-325.0) and rl == rr == pytest.approx(0.5 * (400 * 3.8 - 350.0))


def test_largest_drive_torque_ends_at_the_rev_limit():
    pt = build(RearCombustion)
    w = np.array([5500.0, 9000.0]) / (3.8 * 60 / (2 * math.pi))  # wheel speeds of 5500 and 9000 rpm
    got = pt.max_drive_torque(w, {"final_drive": 3.8, "brake_balance": 0.65})
    # at a corner the rounded curve lies (change of slope) * smoothing / 2 below the table's 500 N m
    corner = 500.0 + ((460.0 - 500.0) / 2000.0 - (500.0 - 430.0) / 2500.0) * 250.0 / 2
    assert got[0] == pytest.approx(3.8 * corner, abs=3.8 * 1.0) and got[1] == 0.0


def test_registered_through_its_entry_point():
    from importlib.metadata import entry_points

    (ep,) = [ep for ep in entry_points(group="aerokit") if ep.name == "rear_combustion"]
    assert ep.dist.name == "aerokit-combustion"


LAP = f'''extends = "{CAR.as_posix()}"
[track]
name = "quickstart"
[grid]
step = 20.0

[powertrain]
plugin = "rear_combustion"
final_drive = {{ optimise = true, min = 2.5, max = 5.5, value = 3.8 }}
brake_balance = {{ optimise = true, min = 0.4, max = 0.9, value = 0.65 }}

[[devices]]
name = "diffuser"
plugin = "underbody_diffuser"
'''


@pytest.mark.skipif(not CAR.is_file(), reason="needs the checkout's configs/")
def test_a_lap_with_the_engine_and_the_active_diffuser(tmp_path):
    pytest.importorskip("aerokit_diffuser", reason="install plugins_contrib/aerokit-diffuser too")
    (tmp_path / "lap.toml").write_text(LAP)
    env = {**os.environ, "AEROKIT_CACHE_DIR": os.environ.get("AEROKIT_CACHE_DIR", str(tmp_path / "cache"))}
    res = subprocess.run([sys.executable, "-m", "aerokit", "run", str(tmp_path / "lap.toml"), "-o",
                          str(tmp_path / "lap.h5"), "-q"], capture_output=True, text=True, env=env, timeout=600)
    assert res.returncode == 0, res.stdout + res.stderr
    r = aerokit.read_result(tmp_path / "lap.h5")
    assert r.success and 30.0 < r.laptime < 60.0
    ratio = r.parameter("final_drive")
    assert ratio.optimise and 2.5 <= ratio.value <= 5.5
    assert r.trajectory["engine_speed"].unit == "rad/s"
    assert r["engine_speed"].max() <= 8500.0 * 2 * math.pi / 60 * 1.001  # the rev limit
    power = r["engine_power"]
    assert r.trajectory["engine_power"].unit == "W" and 100e3 < power.max() < 400e3
    angle = r["diffuser.angle"]
    assert r.trajectory["diffuser.angle"].unit == "deg" and angle.min() >= -1e-6 and angle.max() <= 15.0 + 1e-6
    assert r.trajectory["diffuser.downforce"].unit == "N"
    assert np.allclose(r["torque_fl"][r["Te"] > 1.0], r["torque_fl"][r["Te"] > 1.0].clip(max=1e-6))  # no front drive
