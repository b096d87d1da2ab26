"""The transcribed OCP against answers computed independently of the transcription.

- Steady cornering on a circle: the lap time must equal the circumference of the driven radius
  over the model's largest steady-state speed on that radius, computed here by a separate small
  NLP on the same point equations (all derivatives zero), within 1%.
- Top speed on a long straight: the power/drag balance P = (F_D + F_R) v, by hand, within 1%.
"""

import math

import casadi as ca
import numpy as np
import pytest

from aerokit.core.config.load import load_config
from aerokit.core.ocp.build import build_model
from aerokit.core.studies.run import run
from tests.conftest import wings, write_config

FIXED_SETUP = """
[vehicle]
roll_stiffness_split = 0.46
[powertrain]
torque_split = 0.73
brake_balance = 0.68
"""


def steady_state_speed(model, radius: float) -> float:
    """Largest speed at which the model can drive a circle of ``radius`` in steady state."""
    pf = model.point_function()
    nx, nu, nz = len(model.states), len(model.controls), len(model.algebraics)
    x, u, z = ca.SX.sym("x", nx), ca.SX.sym("u", nu), ca.SX.sym("z", nz)
    p = ca.DM([q.value for q in model.parameters])
    dxds, _, alg, g, _ = pf.function(x, u, z, p, [0.0, 1.0 / radius, 0.0, 0.0, 0.0, 0.0])
    w = ca.vertcat(x, u, z)
    cons = ca.vertcat(dxds[[0, 1, 2, 3, 4, 5, 6, 7, 8]], alg, g)
    lo = [0.0] * (nx + nz) + [c.lower / c.scale for c in pf.constraints]
    hi = [0.0] * (nx + nz) + [c.upper / c.scale for c in pf.constraints]
    lbw = [s.lower for s in model.states + model.controls + model.algebraics]
    ubw = [s.upper for s in model.states + model.controls + model.algebraics]
    lbw[3] = ubw[3] = 0.0  # n = 0: on the circle of this radius
    v0 = math.sqrt(1.4 * 9.81 * radius)
    w0 = [v0, 0.0, v0 / radius, 0.0, 0.0] + [v0 / 0.314] * 4 + [2.786 / radius, 50.0, 0.0, 0.0, 0.0]
    solver = ca.nlpsol("ss", "ipopt", {"x": w, "f": -x[0], "g": cons},
                       {"ipopt.print_level": 0, "print_time": False, "ipopt.tol": 1e-10})
    sol = solver(x0=w0, lbx=lbw, ubx=ubw, lbg=lo, ubg=hi)
    assert solver.stats()["success"]
    return float(sol["x"][0])


def test_steady_cornering_on_a_circle(tmp_path, session_plugins):
    path = write_config(tmp_path, '[track]\nname = "circle-60"\n[grid]\nstep = 10.0\n' + FIXED_SETUP + wings())
    cfg = load_config(path, session_plugins.registry)
    res = run(cfg, session_plugins)
    n = res["n"]
    # the fastest steady lap hugs the inside (left) edge: half the car's width from it
    inside = 6.0 - 0.5 * 1.792
    assert np.allclose(n, inside, atol=0.05)
    radius = 60.0 - inside
    v_ss = steady_state_speed(build_model(cfg), radius)
    expected = 2 * math.pi * radius / v_ss
    assert res.laptime == pytest.approx(expected, rel=0.01)
    assert np.ptp(res["vx"]) < 0.02 * v_ss


@pytest.mark.slow
def test_top_speed_on_a_long_straight_matches_the_power_drag_balance(tmp_path, session_plugins):
    # a draggy car (4x frontal area) with no motor-speed limit reaches its power-limited top speed
    path = write_config(tmp_path, '[track]\nname = "oval-2000-100"\n[grid]\nstep = 20.0\n'
                        "[vehicle]\nfrontal_area = 8.64\nroll_stiffness_split = 0.46\n"
                        "[powertrain]\nmax_speed_rpm = 60000.0\ntorque_split = 0.73\nbrake_balance = 0.68\n"
                        + wings("0.0", "0.0"))
    cfg = load_config(path, session_plugins.registry)
    res = run(cfg, session_plugins)
    v = res["vx"].max()
    m, g, rho, area, cf, pmax = 1565.0, 9.81, 1.204, 8.64, 0.012, 456e3
    cd, cl = 0.346, -0.291

    def residual(speed):
        q = 0.5 * rho * area * speed ** 2
        return pmax - (q * cd + cf * (m * g - q * cl)) * speed

    lo, hi = 10.0, 200.0
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if residual(mid) > 0 else (lo, mid)
    assert v == pytest.approx(lo, rel=0.01)
