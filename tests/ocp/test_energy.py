"""Energy-limited laps: component states, regeneration, the battery's energy and the budget.

The solves run on the quick-start circuit at a coarse 20 m step with regeneration on:
- energy balance: the battery state's change over the lap equals the time integral of the
  battery power, and the motor's mechanical work through the efficiency (P / eta driving,
  P eta regenerating) gives the same energy, both to 0.1 %;
- a budget above what the lap uses leaves the lap time of the run without a budget;
- a binding budget ends the lap exactly at the budget;
- a budget below what any lap can use (the rolling resistance of the car's weight over the lap,
  through the best efficiency) is refused before the solve with exit code 3 and a message.
The long-straight test (slow) checks the power-limited top speed and the energy per metre there
by hand.
"""

import math

import casadi as ca
import numpy as np
import pytest
from click.testing import CliRunner

from aerokit.cli import cli
from aerokit.core.contract.errors import InfeasibleProblem
from aerokit.core.ocp.build import build_model, build_problem
from aerokit.core.ocp.guess import initial_guess
from aerokit.core.studies.run import run
from tests.conftest import CONFIGS, quickstart_config, wings, write_config

ETA = 0.93
REGEN = "[powertrain]\nregeneration = true\nefficiency = 0.93\n"


@pytest.fixture(scope="module")
def laps(tmp_path_factory, session_plugins):
    """Regeneration on: no budget; a budget of 10 kWh (unbinding); a budget of 85 % of the first's net."""
    tmp = tmp_path_factory.mktemp("energy")
    free = run(quickstart_config(tmp, session_plugins, "free", REGEN), session_plugins)
    loose = run(quickstart_config(tmp, session_plugins, "loose", REGEN + "energy_budget = 10.0\n"), session_plugins)
    budget = 0.85 * free.summaries_of()["powertrain"]["energy_net"]["value"]
    tight = run(quickstart_config(tmp, session_plugins, "tight", REGEN + f"energy_budget = {budget}\n"),
                session_plugins)
    return {"free": free, "loose": loose, "tight": tight, "budget": budget}


def test_battery_state_change_equals_the_integral_of_battery_power(laps):
    for name in ("loose", "tight"):
        r = laps[name]
        change = r.mesh["battery_energy_used"][-1] - r.mesh["battery_energy_used"][0]
        assert r.mesh["battery_energy_used"][0] == 0.0
        assert change == pytest.approx(r.integrals["battery_power"]["net"], rel=1e-3)
        # the battery power is the terminal power (no internal resistance here)
        assert r.integrals["battery_terminal_power"]["net"] == pytest.approx(change, rel=1e-9)


def test_motor_work_through_the_efficiency_gives_the_battery_energy(laps):
    for name in ("free", "tight"):
        r = laps[name]
        motor = r.integrals["motor_power"]
        through = motor["positive"] / ETA + motor["negative"] * ETA
        assert r.integrals["battery_power"]["net"] == pytest.approx(through, rel=1e-3)
        # losses are what the battery gave beyond the motor's work
        e = {k: v["value"] for k, v in r.summaries_of()["powertrain"].items()}  # kWh, as electric_4wd declares
        assert e["losses"] == pytest.approx(e["energy_net"] - e["motor_work"], rel=1e-9)
        assert e["energy_net"] == pytest.approx(e["energy_drawn"] - e["energy_recovered"], rel=1e-12)
        assert e["energy_net"] == pytest.approx(r.integrals["battery_power"]["net"] / 3.6e6, rel=1e-12)
        # with a budget, the state's own summaries: it starts at 0 and ends at the lap's net energy
        if name == "tight":
            assert e["battery_energy_used_start"] == 0.0
            assert e["battery_energy_used_end"] == pytest.approx(e["energy_net"], rel=1e-3)
        else:
            assert "battery_energy_used_end" not in e
    assert laps["free"].summaries_of()["powertrain"]["energy_recovered"]["value"] > 0.1  # it does regenerate


def test_an_unbinding_budget_leaves_the_lap_unchanged(laps):
    assert laps["loose"].success and laps["free"].success
    # the same optimum, to IPOPT's tolerance (tol 1e-6): 0.1 ms of the lap, 0.1 % of its energy
    assert laps["loose"].laptime == pytest.approx(laps["free"].laptime, abs=1e-4)
    assert laps["loose"].summaries_of()["powertrain"]["energy_net"]["value"] == pytest.approx(laps["free"].summaries_of()["powertrain"]["energy_net"]["value"], rel=1e-3)
    assert laps["loose"].mesh["battery_energy_used"][-1] < 10.0 * 3.6e6 * 0.5  # far from its bound


def test_a_binding_budget_ends_the_lap_at_the_budget_and_costs_time(laps):
    r = laps["tight"]
    assert r.success
    assert r.mesh["battery_energy_used"][-1] / 3.6e6 == pytest.approx(laps["budget"], rel=1e-4)
    assert r.summaries_of()["powertrain"]["energy_net"]["value"] == pytest.approx(laps["budget"], rel=1e-3)
    assert r.laptime > laps["free"].laptime + 0.01


def test_a_cold_start_with_regeneration_enters_eq_39_relaxed_and_ends_on_the_same_lap(laps, tmp_path,
                                                                                      session_plugins):
    """With regeneration a cold start solves the lap without Eq. (39) first, then with it (warm):
    the stages are recorded, the lap is the one a direct solve finds (to 1 ms), and the exclusion
    holds at the end."""
    for name in ("free", "tight"):
        assert [st.name for st in laps[name].solver.stages] == ["relaxed", "solve"], name
    direct = run(quickstart_config(tmp_path, session_plugins, "direct", REGEN + "exclusive_relaxed_start = false\n"),
                 session_plugins)
    assert [st.name for st in direct.solver.stages] == ["solve"]
    assert laps["free"].laptime == pytest.approx(direct.laptime, abs=1e-3)
    r = laps["free"]
    assert np.max(-r["Te"] * r["Tb"]) <= 1e-3 * 602.0 * 12000.0 * (1 + 1e-6)
    prob = build_problem(quickstart_config(tmp_path, session_plugins, "plain"), session_plugins)
    assert prob.relaxed == ()  # without regeneration: no relaxed stage (it would cost iterations)
    relaxed = build_problem(quickstart_config(tmp_path, session_plugins, "regen", REGEN), session_plugins).relaxed
    assert [x.name for x in relaxed] == ["drive_brake_exclusive"]
    assert relaxed[0].stages == ((-math.inf, math.inf),) and relaxed[0].rows.size > 0


def test_a_relaxed_stage_that_does_not_converge_still_leads_in(laps, tmp_path, session_plugins, monkeypatch):
    """The relaxed stage is a way in with a bounded cost: cut short, it hands its point to the
    real problem, which ends on the same lap."""
    from aerokit.core.solve import strategy

    monkeypatch.setattr(strategy, "RELAXED_MAX_ITER", 5)
    r = run(quickstart_config(tmp_path, session_plugins, "short", REGEN), session_plugins)
    first, last = r.solver.stages[0], r.solver.stages[-1]
    assert (first.name, first.iterations, first.success) == ("relaxed", 5, False)
    assert last.name == "solve" and r.success
    assert r.laptime == pytest.approx(laps["free"].laptime, abs=1e-3)


def test_the_relaxed_stage_is_solved_to_a_looser_tolerance_and_the_real_one_to_the_runs(tmp_path, session_plugins,
                                                                                        monkeypatch):
    """The way in stops once feasible and complementary (RELAXED_TOL); the real problem is solved
    to the run's own tolerance, and a run whose tolerance is looser keeps it in both."""
    from aerokit.core.solve import ipopt, strategy

    seen = []
    solve = ipopt.Solver.solve

    def spy(self, *, stage, extra_options=None, **kw):
        seen.append((stage, (extra_options or {}).get("tol", self.cfg.tol)))
        return solve(self, stage=stage, extra_options=extra_options, **kw)

    monkeypatch.setattr(ipopt.Solver, "solve", spy)
    r = run(quickstart_config(tmp_path, session_plugins, "loose", REGEN), session_plugins)
    assert r.success and seen == [("relaxed", strategy.RELAXED_TOL), ("solve", 1e-6)]
    seen.clear()
    run(quickstart_config(tmp_path, session_plugins, "looser", REGEN + "[solver]\ntol = 1e-3\n"), session_plugins)
    assert seen == [("relaxed", 1e-3), ("solve", 1e-3)]


def test_mumps_orders_by_amf_except_in_the_relaxed_stage_and_a_configs_ordering_wins(laps, tmp_path,
                                                                                      session_plugins):
    """The real stage's KKT matrices are ordered by AMF (2); the relaxed stage's, nearly singular,
    keep MUMPS's own choice (7), as docs/solve-speed.md measures. Each stage records its ordering,
    and an ordering the configuration sets is used in every stage."""
    stages = laps["free"].solver.stages
    assert [(st.name, st.options["mumps_pivot_order"]) for st in stages] == [("relaxed", 7), ("solve", 2)]
    own = run(quickstart_config(tmp_path, session_plugins, "pord", REGEN + "[solver.options]\nmumps_pivot_order = 4\n"),
              session_plugins)
    assert own.success
    assert [(st.name, st.options["mumps_pivot_order"]) for st in own.solver.stages] == [("relaxed", 4), ("solve", 4)]
    assert own.laptime == pytest.approx(laps["free"].laptime, abs=1e-3)


def test_regeneration_off_adds_nothing_to_the_problem(tmp_path, session_plugins):
    cfg = quickstart_config(tmp_path, session_plugins, "plain")
    model = build_model(cfg)
    assert [s.name for s in model.states] == ["vx", "vy", "r", "n", "eps", "omega_fl", "omega_fr", "omega_rl",
                                              "omega_rr"]
    te = model.controls[model.variables.index("u", "Te")]
    assert te.lower == 0.0
    names = [c.name for c in model.point_function().constraints]
    assert "charge_power" not in names
    with_budget = build_model(quickstart_config(tmp_path, session_plugins, "b", REGEN + "energy_budget = 1.0\n"))
    assert with_budget.states[-1].name == "battery_energy_used"
    assert with_budget.controls[with_budget.variables.index("u", "Te")].lower == -602.0


def test_terminal_power_is_power_over_eta_driving_and_times_eta_regenerating(tmp_path, session_plugins):
    cfg = quickstart_config(tmp_path, session_plugins, "p", REGEN + "internal_resistance = 0.05\n"
                            "battery_voltage = 800.0\n")
    pt = build_model(cfg).powertrain
    te, w = ca.SX.sym("te"), ca.SX.sym("w")
    values = {"Te": te, "Tb": 0.0, "torque_split": 0.7, "brake_balance": 0.65}
    p_t, loss = pt.battery_power(values, [w, w, w, w])
    f = ca.Function("f", [te, w], [p_t, loss])
    w_e = 100.0  # rad/s at the wheels, motor speed gamma_g times that
    for torque in (400.0, -400.0):
        p_m = torque * w_e * 7.252
        pt_val, loss_val = (float(x) for x in f(torque, w_e))
        expected = p_m / ETA if p_m > 0 else p_m * ETA
        assert pt_val == pytest.approx(expected, rel=1e-9)
        assert loss_val == pytest.approx(0.05 * (expected / 800.0) ** 2, rel=1e-9)


def test_the_initial_guess_integrates_the_guessed_battery_power(tmp_path, session_plugins):
    cfg = quickstart_config(tmp_path, session_plugins, "g", REGEN + "energy_budget = 5.0\n")
    prob = build_problem(cfg, session_plugins)
    w = initial_guess(prob) * prob.scale
    parts = prob.layout.unpack(w)
    i = prob.layout.variables.index("x", "battery_energy_used")
    energy = prob.next_mesh_states(parts)[i]  # end of every interval
    assert parts["x"][i, 0] == 0.0
    # the collocation equations of the guessed state hold: the guess is consistent
    from aerokit.core.ocp.sample import sample_solution

    traj = sample_solution(prob, w).trajectory
    dt = prob.laptime_weights.T.reshape(-1) * traj["time_per_metre"].values
    assert energy[-1] == pytest.approx(float(dt @ traj["battery_power"].values), rel=1e-9)
    # the guess brakes with the friction brakes only: the energy used never falls
    assert np.all(np.diff(parts["x"][i]) >= 0) and energy[-1] > 1e6


def test_a_budget_no_lap_can_meet_is_refused_before_the_solve(tmp_path, session_plugins):
    cfg = quickstart_config(tmp_path, session_plugins, "none", REGEN + "energy_budget = 0.01\n")
    with pytest.raises(InfeasibleProblem, match="powertrain.energy_budget") as info:
        build_problem(cfg, session_plugins)
    # the rolling resistance of the car's weight over the 1.2 km lap, through the efficiency
    m, g, cf, length = 1565.0, 9.81, 0.012, 1212.0
    assert f"needs at least {cf * m * g * length / ETA / 3.6e6:.4g} kWh" in str(info.value)
    path = tmp_path / "none-cli.toml"
    path.write_text(f'extends = "{(CONFIGS / "quickstart.toml").as_posix()}"\n{REGEN}energy_budget = 0.01\n')
    out = tmp_path / "none.h5"
    res = CliRunner().invoke(cli, ["run", str(path), "-o", str(out)])
    assert res.exit_code == 2, res.output  # bad input found before the solve
    assert "none-cli.toml: no lap can meet the end bound of battery_energy_used" in res.output
    assert "0.01 kWh (powertrain.energy_budget)" in res.output
    assert "Traceback" not in res.output
    assert not out.exists()


@pytest.mark.slow
def test_top_speed_and_energy_per_metre_on_a_long_straight(tmp_path, session_plugins):
    # a draggy car (4x frontal area) with no motor-speed limit reaches its power-limited top speed;
    # there the battery gives (F_D + F_R) / eta per metre
    path = write_config(tmp_path, '[track]\nname = "oval-2000-100"\n[grid]\nstep = 20.0\n'
                        "[vehicle]\nfrontal_area = 8.64\nroll_stiffness_split = 0.46\n"
                        "[powertrain]\nmax_speed_rpm = 60000.0\ntorque_split = 0.73\nbrake_balance = 0.68\n"
                        "regeneration = true\nefficiency = 0.93\nenergy_budget = 50.0\n" + wings("0.0", "0.0"))
    from aerokit.core.config.load import load_config

    res = run(load_config(path, session_plugins.registry), session_plugins)
    m, g, rho, area, cf, pmax = 1565.0, 9.81, 1.204, 8.64, 0.012, 456e3
    cd, cl = 0.346, -0.291

    def resist(speed):
        q = 0.5 * rho * area * speed ** 2
        return q * cd + cf * (m * g - q * cl)

    lo, hi = 10.0, 200.0
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if pmax - resist(mid) * mid > 0 else (lo, mid)
    k = int(np.argmax(res["vx"]))
    assert res["vx"][k] == pytest.approx(lo, rel=0.01)
    per_metre = res["battery_power"][k] * res["time_per_metre"][k]  # J/m at the top speed
    assert per_metre == pytest.approx(resist(lo) / ETA, rel=0.01)
    assert per_metre == pytest.approx(pmax / ETA / lo, rel=0.01)
    assert math.isfinite(res.summaries_of()["powertrain"]["energy_net"]["value"])


def test_an_efficiency_map_and_a_charge_limit(tmp_path, session_plugins):
    # a map that is 0.90 everywhere gives P / 0.90 and P * 0.90; the charge limit is a path constraint
    body = (REGEN + "max_charge_power = 200e3\nefficiency_speeds_rpm = [0.0, 6000.0, 12000.0, 18000.0]\n"
            "efficiency_torques = [0.0, 200.0, 400.0, 700.0]\n"
            "efficiency_map = [" + ", ".join(["[0.9, 0.9, 0.9, 0.9]"] * 4) + "]\n")
    model = build_model(quickstart_config(tmp_path, session_plugins, "map", body))
    assert "charge_power" in [c.name for c in model.point_function().constraints]
    pt = model.powertrain
    te = ca.SX.sym("te")
    values = {"Te": te, "Tb": 0.0, "torque_split": 0.7, "brake_balance": 0.65}
    f = ca.Function("f", [te], [pt.terminal_power(values, [100.0] * 4)])
    for torque in (300.0, -300.0):
        p_m = torque * 100.0 * 7.252
        assert float(f(torque)) == pytest.approx(p_m / 0.9 if p_m > 0 else p_m * 0.9, rel=1e-6)


def test_an_efficiency_map_must_cover_the_motor(tmp_path, session_plugins):
    from aerokit.core.contract.errors import ConfigError

    body = (REGEN + "efficiency_speeds_rpm = [0.0, 3000.0, 6000.0, 9000.0]\n"
            "efficiency_torques = [0.0, 200.0, 400.0, 700.0]\n"
            "efficiency_map = [" + ", ".join(["[0.9, 0.9, 0.9, 0.9]"] * 4) + "]\n")
    with pytest.raises(ConfigError, match="efficiency map must cover"):
        quickstart_config(tmp_path, session_plugins, "short", body)
