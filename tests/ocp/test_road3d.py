"""The model on a 3-D road (docs/modelling-choices.md, "Three-dimensional roads"), against numbers
worked out by hand:

- a flat ribbon solved through the 3-D terms gives the planar lap (quick start, to 1e-6 s);
- a banked circle: the steady speed of the banked-turn formula with a constant friction
  coefficient, mu N = m v^2 cos(b) / R - m g sin(b), N = m g cos(b) + m v^2 sin(b) / R + downforce;
- a constant slope: the power-limited top speed of P = (drag + rolling + grade) v;
- a crest of vertical curvature kappa_v: the normal load less by m v^2 kappa_v;
- the road frame's rates (Eq. 3D-1) on simple ribbons.
"""

import math

import casadi as ca
import numpy as np
import pytest

from aerokit import RibbonTrack, TrackSource
from aerokit.core.config.load import load_config
from aerokit.core.contract.road import FlattenedTrack, road_frame
from aerokit.core.ocp.build import build_model
from aerokit.core.studies.run import run
from tests.conftest import CONFIGS, wings, write_config

M, G, RHO, AREA = 1565.0, 9.81, 1.204, 2.16
CD0, CL0 = 0.346, -0.291  # the car's coefficients with both wings at 0 deg (Table 4)


class _ZeroRibbon(FlattenedTrack):
    """A flat track that says it is not flat: its result carries the road's channels, all zero."""

    def __init__(self, base):
        super().__init__(base)
        self.name = base.name

    def is_flat(self):
        return False


def _circle_ribbon(radius: float, banking_deg: float, width: float = 12.0) -> RibbonTrack:
    """A left-hand circle of horizontal radius ``radius`` banked towards its centre by ``banking_deg``."""
    n = 400
    a = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    b = math.radians(banking_deg)
    return RibbonTrack(name=f"banked-{radius:g}-{banking_deg:g}", s=radius * a, length=2 * np.pi * radius,
                       x=radius * np.sin(a), y=radius * (1 - np.cos(a)), elevation=np.zeros(n), heading=a,
                       slope=np.zeros(n), banking=np.full(n, -b),  # right (outer) edge higher: banking < 0
                       width_left=np.full(n, width / 2), width_right=np.full(n, width / 2), smoothing=0.0)


class _Source(TrackSource):
    summary = "tracks made by the tests"

    def __init__(self, tracks):
        self.tracks = tracks

    def available(self, search_path):
        return []

    def open(self, ref, search_path, *, smoothing):
        make = self.tracks.get(ref)
        return make() if make else None


def test_road_frame_rates_eq_3d_1():
    # a banked circle: no twist, Omega_y = psi' sin(phi), in-plane curvature psi' cos(phi)
    t = _circle_ribbon(60.0, 10.0)
    s = np.linspace(0, t.length, 50, endpoint=False)
    rf = road_frame(t, s)
    b = math.radians(10.0)
    assert np.allclose(rf.omega_z, math.cos(b) / 60.0, rtol=1e-9)
    assert np.allclose(rf.omega_y, -math.sin(b) / 60.0, rtol=1e-9)  # banked into the turn: pressed into the road
    assert np.allclose(rf.omega_x, 0.0, atol=1e-12)
    # a crest on a straight: slope falling by kappa_v per metre gives Omega_y = kappa_v
    n, length = 256, 1000.0
    s0 = np.arange(n) * length / n
    slope = 0.05 * np.sin(2 * np.pi * s0 / length)
    crest = RibbonTrack(name="hill", s=s0, length=length, x=s0, y=np.zeros(n), elevation=np.zeros(n),
                        heading=np.zeros(n), slope=slope, banking=np.zeros(n), width_left=np.full(n, 5.0),
                        width_right=np.full(n, 5.0), smoothing=0.0)
    rf = road_frame(crest, s0)
    assert np.allclose(rf.omega_y, -0.05 * 2 * np.pi / length * np.cos(2 * np.pi * s0 / length), atol=1e-12)
    assert not crest.is_flat() and FlattenedTrack(crest).is_flat()
    flat = FlattenedTrack(crest)
    assert np.allclose(flat.curvature(s0), 0.0, atol=1e-12) and np.all(flat.slope(s0) == 0)


@pytest.fixture(scope="module")
def model3d(session_plugins):
    cfg = load_config(CONFIGS / "paper" / "c1.toml", session_plugins.registry)
    model = build_model(cfg)
    pf = model.point_function()
    return model, pf, pf


def _point(model, pf, *, vx, kappa=0.0, road=(0.0, 0.0, 0.0, 0.0)):
    x = np.array([vx, 0.0, vx * kappa, 0.0, 0.0] + [vx / 0.314] * 4)
    u = np.array([0.0, 0.0, 0.0])
    p = np.array([0.46, 0.73, 0.68, 10.0, 8.0])
    res = pf(x, u, np.zeros(2), p, ca.DM([0.0, kappa, *road]))
    return dict(zip([o.name for o in pf.outputs], np.array(res[4]).ravel())), np.array(res[0]).ravel()


def test_a_crest_unloads_the_car_by_m_v2_kappa_v(model3d):
    model, pf3, pf = model3d
    vx, kappa_v = 60.0, 1.0 / 400.0  # a crest of 400 m radius
    flat, _ = _point(model, pf, vx=vx)
    crest, _ = _point(model, pf3, vx=vx, road=(0.0, 0.0, 0.0, kappa_v))
    fz = lambda o: sum(o[f"Fz_{w}"] for w in ("fl", "fr", "rl", "rr"))  # noqa: E731
    assert fz(flat) - fz(crest) == pytest.approx(M * vx ** 2 * kappa_v, rel=1e-9)  # 14 085 N
    dip, _ = _point(model, pf3, vx=vx, road=(0.0, 0.0, 0.0, -kappa_v))
    assert fz(dip) - fz(flat) == pytest.approx(M * vx ** 2 * kappa_v, rel=1e-9)
    # the lift does not change with the road; the axles share the change as they share the weight
    assert crest["F_lift"] == pytest.approx(flat["F_lift"])
    front, rear = model.static_wheel_loads()
    d_front = (flat["Fz_fl"] + flat["Fz_fr"]) - (crest["Fz_fl"] + crest["Fz_fr"])
    assert d_front == pytest.approx(M * vx ** 2 * kappa_v * front / (front + rear), rel=1e-9)


def test_a_flat_road_leaves_no_3d_term_in_the_nlp(model3d, plugins):
    from aerokit.core.ocp.build import build_problem
    from aerokit.core.ocp.pointdata import POINT_DATA

    model, pf, _ = model3d
    out, _ = _point(model, pf, vx=50.0, kappa=0.01)
    assert out["normal_load_factor"] == 1.0 and out["F_grade"] == 0.0 and out["F_bank"] == 0.0
    assert POINT_DATA == ("s", "kappa", "slope", "banking", "omega_x", "omega_y")
    # the road's rows are zero on a flat track: the stage function takes s, kappa and tau only, so
    # its expressions are the planar model's (the NLP fingerprint is the one before the road existed)
    cfg = load_config(CONFIGS / "quickstart.toml", plugins.registry).with_values({"grid.step": 40.0})
    block = build_problem(cfg, plugins).structured.blocks[0]
    assert block.name == "point" and block.fn.size1_in(1) == 3 and block.data.shape[0] == 3


def test_slope_and_banking_put_gravity_in_the_road_frame_eq_3d_2(model3d):
    model, pf3, pf = model3d
    theta, phi, vx = math.radians(5.0), math.radians(-8.0), 40.0
    flat, dflat = _point(model, pf, vx=vx)
    hill, dhill = _point(model, pf3, vx=vx, road=(theta, phi, 0.0, 0.0))
    assert hill["F_grade"] == pytest.approx(-M * G * math.sin(theta))
    assert hill["F_bank"] == pytest.approx(-M * G * math.cos(theta) * math.sin(phi))  # > 0: towards the left
    fz = lambda o: sum(o[f"Fz_{w}"] for w in ("fl", "fr", "rl", "rr"))  # noqa: E731
    assert fz(hill) == pytest.approx(M * G * math.cos(theta) * math.cos(phi) - hill["F_lift"], rel=1e-12)
    # dvx/ds = (sum Fx - drag - rolling - m g sin(theta)) S_f / m: the rolling resistance follows the load
    sf = hill["time_per_metre"]
    tyres = sum(hill[f"Fx_{w}"] for w in ("fl", "fr", "rl", "rr"))
    expected = (tyres - hill["F_drag"] - 0.012 * fz(hill) - M * G * math.sin(theta)) * sf / M
    assert dhill[0] == pytest.approx(expected, rel=1e-9)


def _steady_speed(model, kappa, road, fix_n=0.0):
    """The largest steady speed on a road of constant curvature and ``road`` (all derivatives zero)."""
    pf = model.point_function()
    nx, nu, nz = len(model.states), len(model.controls), len(model.algebraics)
    x, u, z = ca.SX.sym("x", nx), ca.SX.sym("u", nu), ca.SX.sym("z", nz)
    p = ca.DM([q.value for q in model.parameters])
    dxds, _, alg, g, _ = pf(x, u, z, p, ca.DM([0.0, kappa, *road]))
    cons = ca.vertcat(dxds, alg, g)
    lo = [0.0] * (nx + nz) + [c.lower / c.scale for c in pf.constraints]
    hi = [0.0] * (nx + nz) + [c.upper / c.scale for c in pf.constraints]
    lbw = [s.lower for s in model.states + model.controls + model.algebraics]
    ubw = [s.upper for s in model.states + model.controls + model.algebraics]
    lbw[3] = ubw[3] = fix_n
    v0 = 30.0 if kappa else 60.0
    w0 = [v0, 0.0, v0 * kappa, 0.0, 0.0] + [v0 / 0.314] * 4 + [0.0, 50.0, 0.0, 0.0, 0.0]
    solver = ca.nlpsol("ss", "ipopt", {"x": ca.vertcat(x, u, z), "f": -x[0], "g": cons},
                       {"ipopt.print_level": 0, "print_time": False, "ipopt.tol": 1e-10})
    sol = solver(x0=w0, lbx=lbw, ubx=ubw, lbg=lo, ubg=hi)
    assert solver.stats()["success"]
    return float(sol["x"][0])


def _banked_turn_speed(radius, banking, mu, cl=CL0):
    """The banked-turn formula with downforce: largest v with m v^2 cos(b)/R - m g sin(b) = mu N."""
    def excess(v):
        down = -0.5 * RHO * AREA * v ** 2 * cl
        normal = M * G * math.cos(banking) + M * v ** 2 * math.sin(banking) / radius + down
        return M * v ** 2 * math.cos(banking) / radius - M * G * math.sin(banking) - mu * normal

    lo, hi = 1.0, 150.0
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if excess(mid) < 0 else (lo, mid)
    return lo


CONSTANT_MU = """
[vehicle]
roll_stiffness_split = 0.46
[powertrain]
torque_split = 0.73
brake_balance = 0.68
[tyre]
PD2 = 0.0
"""


def _grip_of(v, radius, cl=CL0):
    """The friction coefficient of the banked-turn formula that a flat steady speed ``v`` implies."""
    return M * v ** 2 / radius / (M * G - 0.5 * RHO * AREA * v ** 2 * cl)


def test_banked_circle_steady_speed_matches_the_banked_turn_formula(tmp_path, plugins):
    # the car's lateral grip as one number: the flat circle's steady speed gives the formula's mu
    # (with load transfer and one torque for both wheels of an axle the car reaches about 0.88 of
    # the tyres' 1.41; with a load-independent mu, PD2 = 0, that share does not depend on the load)
    path = write_config(tmp_path, '[track]\nname = "banked"\n[grid]\nstep = 10.0\n' + CONSTANT_MU
                        + wings("0.0", "0.0"))
    cfg = load_config(path, plugins.registry)
    model = build_model(cfg)
    radius, b = 60.0, math.radians(10.0)
    mu = _grip_of(_steady_speed(model, 1.0 / radius, (0.0, 0.0, 0.0, 0.0)), radius)
    assert 1.0 < mu < 1.41
    v = _steady_speed(model, math.cos(b) / radius, (0.0, -b, 0.0, -math.sin(b) / radius))
    assert v == pytest.approx(_banked_turn_speed(radius, b, mu), rel=0.01)
    assert v > 1.05 * _banked_turn_speed(radius, 0.0, mu)  # 10 deg of banking: about 8 % faster
    # and the whole lap on the banked circle, driven along its inside edge
    plugins.registry.add_track_source("test3d", _Source({"banked": lambda: _circle_ribbon(radius, 10.0)}))
    res = run(cfg, plugins)
    n = float(np.mean(res["n"]))
    assert n == pytest.approx(6.0 - 0.5 * 1.792, abs=0.05)
    driven = radius - n * math.cos(b)  # horizontal radius of the driven line; the cone unrolls to a plane
    v_lap = 2 * math.pi * driven / res.laptime
    mu_driven = _grip_of(_steady_speed(model, 1.0 / driven, (0.0, 0.0, 0.0, 0.0)), driven)
    assert v_lap == pytest.approx(_banked_turn_speed(driven, b, mu_driven), rel=0.01)
    # the result keeps the road (with units), and the speed figure shows it under the speed
    from aerokit import read_result
    from aerokit.core.results.hdf5 import write_result
    from aerokit.presentation.plots import speed_traces

    back = read_result(write_result(res, tmp_path / "banked.h5"))
    assert np.allclose(back.track.banking, -b) and np.allclose(back.track.slope, 0.0)
    assert np.allclose(back["normal_load_factor"], res["normal_load_factor"])
    # N / (m g) = cos(b) + v^2 sin(b) / (g R): the banking presses the car into the road
    assert np.mean(back["normal_load_factor"]) == pytest.approx(
        math.cos(b) + v_lap ** 2 * math.sin(b) / (G * driven), rel=0.01)
    fig = speed_traces(back)
    assert any(ax.get_ylabel() == "elevation (m)" for ax in fig.axes)


def _power_limited_speed(theta: float, area: float, pmax: float = 456e3, cf: float = 0.012) -> float:
    """The speed (m/s) up a slope ``theta`` at which the motors' power ``pmax`` meets drag, rolling
    resistance (coefficient ``cf`` on the normal load with downforce) and the grade, by bisection."""

    def residual(speed):
        q = 0.5 * RHO * area * speed ** 2
        return pmax - (q * CD0 + cf * (M * G * math.cos(theta) - q * CL0) + M * G * math.sin(theta)) * speed

    lo, hi = 10.0, 200.0
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if residual(mid) > 0 else (lo, mid)
    return lo


def test_constant_slope_top_speed_matches_the_power_balance(tmp_path, plugins):
    # no motor-speed limit: the top speed is where the power meets drag, rolling and grade
    path = write_config(tmp_path, '[track]\nname = "quickstart"\n' + CONSTANT_MU.replace(
        "brake_balance = 0.68", "brake_balance = 0.68\nmax_speed_rpm = 60000.0") + wings("0.0", "0.0"))
    cfg = load_config(path, plugins.registry)
    model = build_model(cfg)
    theta = math.radians(5.0)
    v = _steady_speed(model, 0.0, (theta, 0.0, 0.0, 0.0))
    assert v == pytest.approx(_power_limited_speed(theta, AREA), rel=0.01)
    assert v < 0.95 * _steady_speed(model, 0.0, (0.0, 0.0, 0.0, 0.0))  # the grade costs top speed


def test_a_flat_ribbon_gives_the_planar_quick_start_lap(tmp_path, plugins):
    from aerokit.core.host.tracks import open_track

    cfg = load_config(CONFIGS / "quickstart.toml", plugins.registry)
    planar = run(cfg, plugins)
    plugins.registry.add_track_source(
        "test3d", _Source({"zero-ribbon": lambda: _ZeroRibbon(open_track(plugins.registry, "quickstart"))}))
    path = tmp_path / "zero.toml"
    path.write_text(f'extends = "{(CONFIGS / "quickstart.toml").as_posix()}"\n[track]\nname = "zero-ribbon"\n')
    ribbon = run(load_config(path, plugins.registry), plugins)
    assert np.all(ribbon["normal_load_factor"] == 1.0) and np.all(planar["normal_load_factor"] == 1.0)
    assert ribbon.laptime == pytest.approx(planar.laptime, abs=1e-6)


@pytest.mark.slow
def test_top_speed_up_a_constant_slope_in_the_lap_matches_the_power_balance(tmp_path, plugins):
    # the oval of the flat top-speed test, uphill everywhere at 3 deg (the lap closes in the
    # states, not in height): the straight's top speed is where P = (drag + rolling + grade) v
    from aerokit.core.host.tracks import open_track

    theta = math.radians(3.0)

    def uphill_oval():
        base = open_track(plugins.registry, "oval-2000-100")
        n = int(base.length / 2.0)
        s = np.arange(n) * base.length / n
        x, y = base.position(s)
        return RibbonTrack(name="uphill-oval", s=s, length=base.length, x=x, y=y, elevation=s * math.sin(theta),
                           heading=base.heading(s), slope=np.full(n, theta), banking=np.zeros(n),
                           width_left=base.width_left(s), width_right=base.width_right(s), smoothing=0.0)

    plugins.registry.add_track_source("test3d", _Source({"uphill-oval": uphill_oval}))
    path = write_config(tmp_path, '[track]\nname = "uphill-oval"\n[grid]\nstep = 20.0\n'
                        "[vehicle]\nfrontal_area = 8.64\nroll_stiffness_split = 0.46\n"
                        "[powertrain]\nmax_speed_rpm = 60000.0\ntorque_split = 0.73\nbrake_balance = 0.68\n"
                        + wings("0.0", "0.0"))
    res = run(load_config(path, plugins.registry), plugins)
    v = res["vx"].max()
    assert v == pytest.approx(_power_limited_speed(theta, 8.64), rel=0.01)
