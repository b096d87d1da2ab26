"""Property-based checks (hypothesis) of the model pieces over their declared ranges.

- Pacejka '96: forces finite with finite derivatives, odd in the slips, never above mu(Fz) Fz.
- The C4 aero devices: coefficients finite over every angle in range; a symmetric split wing
  gives no side force and equal left/right lift; tilt and a left/right swap mirror each other.
- The point function of the full C4 model: every output and its Jacobian finite at any state,
  control and curvature in a plausible operating box, and load transfer conserving total load.
- Energy on a straight: the model's longitudinal acceleration times mass equals the tyre forces
  minus drag and rolling resistance (the power balance that the lap's top speed rests on).
"""

import casadi as ca
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aerokit.core.config.load import load_config
from aerokit.core.ocp.build import build_model
from tests.conftest import C4_DEVICES, write_config

SETTINGS = settings(max_examples=60, deadline=None)


@pytest.fixture(scope="module")
def c4(tmp_path_factory):
    from aerokit.core.host.plugins import make_plugin_manager

    tmp = tmp_path_factory.mktemp("c4")
    cfg = load_config(write_config(tmp, '[track]\nname = "quickstart"\n' + C4_DEVICES), make_plugin_manager().registry)
    model = build_model(cfg)
    pf = model.point_function()
    nx, nu, nz, npar = len(model.states), len(model.controls), len(model.algebraics), len(model.parameters)
    w = ca.SX.sym("w", nx + nu + nz + npar)
    kap = ca.SX.sym("k")
    x, u, z, p = w[:nx], w[nx:nx + nu], w[nx + nu:nx + nu + nz], w[nx + nu + nz:]
    dxds, sf, alg, g, out = pf.function(x, u, z, p, ca.vertcat(0.0, kap, 0.0, 0.0, 0.0, 0.0))
    allout = ca.vertcat(dxds, sf, alg, g, out)
    f = ca.Function("f", [w, kap], [allout, ca.jacobian(allout, w)])
    names = [o.name for o in pf.outputs]
    return model, pf, f, (nx, nu, nz, npar), names


@pytest.fixture(scope="module")
def tyre(c4):
    return c4[0].tyre


@SETTINGS
@given(s=st.floats(-1.0, 1.0), a=st.floats(-0.6, 0.6), fz=st.floats(100.0, 12000.0))
def test_pacejka_finite_odd_and_bounded(tyre, s, a, fz):
    S, A, F = ca.SX.sym("s"), ca.SX.sym("a"), ca.SX.sym("f")
    fx, fy = tyre.forces(S, A, F)
    fn = ca.Function("t", [S, A, F], [fx, fy, ca.jacobian(ca.vertcat(fx, fy), ca.vertcat(S, A, F))])
    r1, r2 = fn(s, a, fz), fn(-s, -a, fz)
    x1, y1, j = float(r1[0]), float(r1[1]), np.array(r1[2])
    x2, y2 = float(r2[0]), float(r2[1])
    assert np.all(np.isfinite(j)) and np.isfinite(x1) and np.isfinite(y1)
    assert x2 == pytest.approx(-x1, abs=1e-9) and y2 == pytest.approx(-y1, abs=1e-9)
    limit = float(tyre.friction(fz)) * fz
    assert abs(x1) <= limit * (1 + 1e-9) and abs(y1) <= limit * (1 + 1e-9)


def _device_coeffs(model, values_by_device):
    out = []
    for dev in model.devices:
        names = [c.name for c in dev.controls()] + [q.name for q in dev.parameters()]
        syms = {n: ca.SX.sym(n) for n in names}
        c = dev.aero(syms)
        comps = ("CL_front", "CL_rear", "CL_left", "CL_right", "CD", "CS_front", "CS_rear")
        fn = ca.Function("a", [ca.vertcat(*syms.values())], [ca.vertcat(*[getattr(c, k) for k in comps])])
        vals = values_by_device[dev.name]
        out.append(dict(zip(comps, np.array(fn([vals[n] for n in names])).ravel())))
    return out


@SETTINGS
@given(left=st.floats(0.0, 10.0), right=st.floats(0.0, 10.0), aoa=st.floats(0.0, 30.0), tilt=st.floats(-12.0, 12.0))
def test_c4_devices_finite_and_mirror_symmetric(c4, left, right, aoa, tilt):
    model = c4[0]
    fw, rw = _device_coeffs(model, {"front_wing": {"angle_left": left, "angle_right": right},
                                    "rear_wing": {"aoa": aoa, "tilt": tilt}})
    fw_m, rw_m = _device_coeffs(model, {"front_wing": {"angle_left": right, "angle_right": left},
                                        "rear_wing": {"aoa": aoa, "tilt": -tilt}})
    for c in (fw, rw):
        assert all(np.isfinite(v) for v in c.values())
    # mirror image: left and right swap, side forces change sign, axle lift and drag unchanged
    for a, b in ((fw, fw_m), (rw, rw_m)):
        assert a["CL_left"] == pytest.approx(b["CL_right"], abs=1e-12)
        assert a["CL_front"] == pytest.approx(b["CL_front"], abs=1e-12)
        assert a["CD"] == pytest.approx(b["CD"], abs=1e-12)
        assert a["CS_rear"] == pytest.approx(-b["CS_rear"], abs=1e-12)
        assert a["CS_front"] == pytest.approx(-b["CS_front"], abs=1e-12)
    sym, _ = _device_coeffs(model, {"front_wing": {"angle_left": left, "angle_right": left},
                                    "rear_wing": {"aoa": aoa, "tilt": 0.0}})
    assert sym["CS_front"] == pytest.approx(0.0, abs=1e-12) and sym["CL_left"] == pytest.approx(sym["CL_right"])


@SETTINGS
@given(vx=st.floats(8.0, 85.0), vy=st.floats(-2.0, 2.0), r=st.floats(-1.0, 1.0), n=st.floats(-4.0, 4.0),
       eps=st.floats(-0.3, 0.3), slip=st.floats(-0.1, 0.1), delta=st.floats(-0.3, 0.3), te=st.floats(0.0, 602.0),
       tb=st.floats(-8000.0, 0.0), gx=st.floats(-6000.0, 6000.0), gy=st.floats(-8000.0, 8000.0),
       kappa=st.floats(-0.05, 0.05), left=st.floats(0.0, 10.0), right=st.floats(0.0, 10.0),
       aoa=st.floats(0.0, 30.0), tilt=st.floats(-12.0, 12.0))
def test_c4_point_function_finite_and_load_conserving(c4, vx, vy, r, n, eps, slip, delta, te, tb, gx, gy, kappa,
                                                     left, right, aoa, tilt):
    model, pf, f, (nx, nu, nz, npar), names = c4
    omega = vx / model.vehicle.wheel_radius * (1 + slip)
    x = [vx, vy, r, n, eps] + [omega] * 4
    ctrl = {c.name: 0.0 for c in model.controls}
    ctrl.update({"delta": delta, "Te": te, "Tb": tb, "front_wing.angle_left": left, "front_wing.angle_right": right,
                 "rear_wing.aoa": aoa, "rear_wing.tilt": tilt})
    u = [ctrl[c.name] for c in model.controls]
    p = [q.value for q in model.parameters]
    out, jac = f(x + u + [gx, gy] + p, kappa)
    out, jac = np.array(out).ravel(), np.array(jac)
    assert np.all(np.isfinite(out)) and np.all(np.isfinite(jac))
    o = dict(zip(names, out[-len(names):]))
    fz = sum(o[f"Fz_{w}"] for w in ("fl", "fr", "rl", "rr"))
    weight = model.vehicle.mass * model.vehicle.gravity
    assert fz == pytest.approx(weight - o["F_lift"], rel=1e-9)  # F_lift < 0 is downforce


@SETTINGS
@given(vx=st.floats(10.0, 85.0), slip=st.floats(0.0, 0.08), te=st.floats(0.0, 602.0))
def test_straight_line_force_balance(c4, vx, slip, te):
    """On a straight (no yaw, no side slip, no steering): m a_x = sum Fx - F_D - F_R."""
    model, pf, f, dims, names = c4
    omega = vx / model.vehicle.wheel_radius * (1 + slip)
    ctrl = {c.name: 0.0 for c in model.controls}
    ctrl.update({"Te": te, "rear_wing.aoa": 5.0, "front_wing.angle_left": 5.0, "front_wing.angle_right": 5.0})
    u = [ctrl[c.name] for c in model.controls]
    p = [q.value for q in model.parameters]
    out, _ = f([vx, 0.0, 0.0, 0.0, 0.0] + [omega] * 4 + u + [0.0, 0.0] + p, 0.0)
    o = dict(zip(names, np.array(out).ravel()[-len(names):]))
    fx = sum(o[f"Fx_{w}"] for w in ("fl", "fr", "rl", "rr"))
    assert model.vehicle.mass * o["ax"] == pytest.approx(fx - o["F_drag"] - o["F_roll"], rel=1e-6, abs=1e-6)
