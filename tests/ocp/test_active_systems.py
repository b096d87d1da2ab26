"""Active chassis systems (docs/active-systems.md): physics checks on steady circles, the static
car when their controls are held at the static optimum, and the NLP of a car without them.

The steady states come from a small NLP on the model's own point equations (every derivative
zero on a circle of radius R at n = 0), the same construction as tests/ocp/test_analytic.py."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from aerokit.core.config.load import load_config
from aerokit.core.ocp.build import build_model
from tests.conftest import wings, write_config
from tests.ocp.test_analytic import FIXED_SETUP

def _model(tmp_path, session_plugins, devices: str = "", name: str = "car"):
    path = write_config(tmp_path, '[track]\nname = "circle-60"\n[grid]\nstep = 10.0\n' + FIXED_SETUP + wings()
                        + devices, f"{name}.toml")
    return build_model(load_config(path, session_plugins.registry))


def steady_state(model, radius: float, *, speed: float | None = None, fixed: dict | None = None) -> dict:
    """The steady state on a circle of ``radius`` (left turn): the fastest one, or the one at
    ``speed`` (then the one of least drive and brake torque); ``fixed`` holds controls at values.
    Returns every state, control and algebraic by name."""
    pf = model.point_function()
    names = [s.name for s in model.states + model.controls + model.algebraics]
    specs = model.states + model.controls + model.algebraics
    nx, nu = len(model.states), len(model.controls)
    w = ca.SX.sym("w", len(names))
    x, u, z = w[:nx], w[nx:nx + nu], w[nx + nu:]
    p = ca.DM([q.value for q in model.parameters])
    dxds, _, alg, g, _ = pf.function(x, u, z, p, [0.0, 1.0 / radius, 0.0, 0.0, 0.0, 0.0])
    cons = ca.vertcat(dxds, alg, g)
    n_eq = dxds.numel() + alg.numel()
    lo = [0.0] * n_eq + [c.lower / c.scale for c in pf.constraints]
    hi = [0.0] * n_eq + [c.upper / c.scale for c in pf.constraints]
    lbw = [s.lower for s in specs]
    ubw = [s.upper for s in specs]
    v0 = speed or math.sqrt(1.2 * 9.81 * radius)
    start = {"vx": v0, "r": v0 / radius, "delta": 2.786 / radius, "Te": 50.0,
             **{f"omega_{k}": v0 / 0.314 for k in ("fl", "fr", "rl", "rr")}}
    w0 = [start.get(n, s.initial if math.isfinite(s.initial) else 0.0) for n, s in zip(names, specs)]
    pin = {"n": 0.0, **({"vx": speed} if speed else {}), **(fixed or {})}
    for k, val in pin.items():
        i = names.index(k)
        lbw[i] = ubw[i] = w0[i] = val
    ix = [names.index(k) for k in ("Te", "Tb")]
    f = -w[0] if speed is None else (w[ix[0]] / 1e3) ** 2 + (w[ix[1]] / 1e3) ** 2
    solver = ca.nlpsol("ss", "ipopt", {"x": w, "f": f, "g": cons},
                       {"ipopt.print_level": 0, "print_time": False, "ipopt.tol": 1e-10})
    sol = solver(x0=w0, lbx=lbw, ubx=ubw, lbg=lo, ubg=hi)
    assert solver.stats()["success"], solver.stats()["return_status"]
    return dict(zip(names, np.asarray(sol["x"]).ravel().tolist()))


def test_torque_vectoring_turns_the_car_into_the_corner_at_the_limit_and_raises_it(tmp_path, session_plugins):
    plain = _model(tmp_path, session_plugins, name="plain")
    tv = _model(tmp_path, session_plugins, '[[devices]]\nname = "tv"\nplugin = "torque_vectoring"\n', "tv")
    radius = 54.0
    base, vec = steady_state(plain, radius), steady_state(tv, radius)
    # more torque on the outside (right) wheels of a left turn: a yaw moment into the corner
    assert vec["tv.front"] + vec["tv.rear"] > 100.0  # N m at the wheels
    assert vec["vx"] > base["vx"] + 0.05  # and a faster limit on the same circle
    # held at zero it is the plain car
    zero = steady_state(tv, radius, fixed={"tv.front": 0.0, "tv.rear": 0.0})
    assert zero["vx"] == pytest.approx(base["vx"], rel=1e-6)


def test_rear_steer_turns_the_car_as_a_vehicle_dynamics_text_says(tmp_path, session_plugins):
    rs = _model(tmp_path, session_plugins, '[[devices]]\nname = "rs"\nplugin = "rear_steer"\n', "rs")
    # low speed (kinematic): the front angle follows the rear one, delta_f - delta_r = L / R; out of
    # phase (rear to the right) the same circle takes less front steering
    radius, rad = 30.0, math.pi / 180
    slow = {a: steady_state(rs, radius, speed=5.0, fixed={"rs.angle": a}) for a in (-1.0, 0.0, 1.0)}
    wheelbase = rs.vehicle.wheelbase
    assert slow[0.0]["delta"] == pytest.approx(wheelbase / radius, rel=0.03)
    assert slow[1.0]["delta"] - slow[-1.0]["delta"] == pytest.approx(2 * rad, rel=0.03)
    assert abs(slow[-1.0]["delta"]) < abs(slow[0.0]["delta"])
    # high speed: in phase (rear to the left, as the front) the body slip angle beta = -vy/vx moves
    # towards zero: the car points along its path (the tail does not swing out)
    fast = {a: steady_state(rs, 200.0, speed=38.0, fixed={"rs.angle": a}) for a in (0.0, 0.5)}
    beta = {a: math.atan2(s["vy"], s["vx"]) for a, s in fast.items()}
    assert beta[0.0] < -0.01 and abs(beta[0.5]) < abs(beta[0.0]) - 0.005
    # at the limit the optimum is in phase at every radius, tight or wide (docs/active-systems.md: the
    # rear wheels reach their peak slip angle without the body turning out of the corner) and it is faster
    plain = _model(tmp_path, session_plugins, name="plain")
    for radius in (15.0, 200.0):
        best, base = steady_state(rs, radius), steady_state(plain, radius)
        assert best["rs.angle"] > 0.1 and best["vx"] > base["vx"]


def test_an_active_roll_split_moves_load_across_axles_and_keeps_the_total(tmp_path, session_plugins):
    ars = _model(tmp_path, session_plugins, '[[devices]]\nname = "ars"\nplugin = "active_roll_split"\n', "ars")
    pf = ars.point_function()
    names = [o.name for o in pf.outputs]
    loads = {}
    for split in (0.35, 0.65):
        st = steady_state(ars, 54.0, speed=20.0, fixed={"ars.roll_stiffness_split": split})
        x = [st[s.name] for s in ars.states]
        u = [st[s.name] for s in ars.controls]
        z = [st[s.name] for s in ars.algebraics]
        out = np.asarray(pf.function(x, u, z, [q.value for q in ars.parameters],
                                     [0.0, 1 / 54.0, 0.0, 0.0, 0.0, 0.0])[4]).ravel()
        fz = {w: out[names.index(f"Fz_{w}")] for w in ("fl", "fr", "rl", "rr")}
        lift = out[names.index("F_lift")]
        # the total is the weight and the downforce whatever the split (Eq. 10)
        assert sum(fz.values()) == pytest.approx(ars.vehicle.mass * ars.vehicle.gravity - lift, rel=1e-9)
        loads[split] = fz
    # a stiffer rear takes more of the lateral transfer: the inside rear wheel (left) unloads more
    assert loads[0.65]["rl"] < loads[0.35]["rl"] and loads[0.65]["fl"] > loads[0.35]["fl"]


def test_a_car_without_active_systems_builds_the_same_nlp(session_plugins):
    """The quick start's NLP fingerprint is the one stored in benchmarks/data/fingerprints.json
    (its problem since 0.2.0): the chassis inputs enter only where a device sets them."""
    import json

    from aerokit.core.ocp.build import build_problem
    from tests.conftest import CONFIGS

    stored = json.loads((CONFIGS.parent / "benchmarks" / "data" / "fingerprints.json").read_text())
    cfg = load_config(CONFIGS / "quickstart.toml", session_plugins.registry)
    assert build_problem(cfg, session_plugins).structured.fingerprint() == stored["quickstart"]


#: each system held at the static car's optimum: its settings' bounds closed on C1's value, the
#: rear steer and the torque difference at zero
HELD = {"active_brake_balance": ("brake_balance", "min = {v}\nmax = {v}\n"),
        "active_torque_split": ("torque_split", "min = {v}\nmax = {v}\n"),
        "active_roll_split": ("roll_stiffness_split", "min = {v}\nmax = {v}\n"),
        "rear_steer": (None, "max_angle = 1e-9\n"),
        "torque_vectoring": (None, "max_difference = 1e-6\nmotor_torque = 2000.0\nmotor_power = 2e5\n")}


@pytest.fixture(scope="module")
def static_car(tmp_path_factory, session_plugins):
    import aerokit
    from tests.conftest import quickstart_config

    res = aerokit.solve(quickstart_config(tmp_path_factory.mktemp("c1"), session_plugins, "c1", step=25.0))
    assert res.success
    return res


@pytest.mark.parametrize("plugin", [pytest.param(p, marks=() if p == "torque_vectoring" else pytest.mark.slow)
                                    for p in HELD])
def test_a_system_held_at_the_static_optimum_is_the_static_car(tmp_path, session_plugins, static_car, plugin):
    import aerokit
    from tests.conftest import quickstart_config

    param, keys = HELD[plugin]
    value = static_car.parameter(param).value if param else 0.0
    body = f'[[devices]]\nname = "sys"\nplugin = "{plugin}"\n' + keys.format(v=value)
    res = aerokit.solve(quickstart_config(tmp_path, session_plugins, plugin, body, step=25.0))
    assert res.success, res.solver.return_status
    assert res.laptime == pytest.approx(static_car.laptime, abs=1e-3)
    if param:  # the car's parameter is the device's now, no longer optimised
        assert not res.parameter(param).optimise
