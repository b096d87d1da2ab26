"""The non-uniform, error-driven mesh (grid.mesh = "adaptive"): the initial spacing, the
refinement rules on hand-made estimates, the NLP on a non-uniform mesh (regulariser, rate
limits), and one small adaptive run on the quick start (rounds, the result file, --init)."""

import math

import numpy as np
import pytest

from aerokit.core.ocp.build import build_problem
from aerokit.core.ocp.mesh import Mesh, initial_spacing, refine
from aerokit.core.results.hdf5 import read_result, write_result
from aerokit.core.studies.run import run
from tests.conftest import quickstart_config
from tests.ocp.test_regularisation_grid import _regulariser


# --- the mesh alone ---------------------------------------------------------------------------

def test_initial_spacing_follows_the_heading_and_the_braking():
    s = np.arange(0.0, 2000.0, 2.0)
    kappa = np.where((s >= 500) & (s < 600), 0.02, 0.0)  # a 50 m radius corner
    accel = np.where((s >= 1200) & (s < 1400), -12.5, 0.0)  # a braking zone
    h = initial_spacing(s, kappa, accel, 20.0)
    assert h[s == 550][0] == pytest.approx(0.2 / 0.02)  # 0.2 rad of heading per interval
    assert h[s == 1300][0] == pytest.approx(100.0 / 12.5)  # accel_length / |a_x|
    assert h[s == 100][0] == 20.0 and h[s == 1800][0] == 20.0  # straights at the longest step
    # graded: 0.3 m per metre away from the corner, so neighbouring intervals differ by ~1.3x
    assert h[s == 490][0] == pytest.approx(10.0 + 0.3 * 10.0)
    mesh = Mesh.from_spacing(2000.0, s, h, 1.0, 20.0)
    inside = mesh.h[(mesh.s[:-1] > 510) & (mesh.s[1:] < 590)]
    assert mesh.length == 2000.0 and np.all(np.abs(inside - 10.0) < 0.5)
    assert mesh.h.max() <= 20.0 + 1e-9 and np.ptp(mesh.h) > 0


def test_refinement_splits_the_intervals_that_carry_the_estimate():
    mesh = Mesh.from_points(np.arange(11) * 10.0)
    est = np.full(10, 0.05)  # above a 16th of the mean (0.19): nothing merges
    est[3], est[7] = 1.0, 0.5  # 1.5 of the lap's 1.9
    r = refine(mesh, est, fraction=0.5, min_step=1.0, max_step=40.0)
    assert r.split == 1 and r.merged == 0  # interval 3 alone carries more than half
    np.testing.assert_allclose(r.mesh.s, [0, 10, 20, 30, 35, 40, 50, 60, 70, 80, 90, 100])
    r = refine(mesh, est, fraction=0.75, min_step=1.0, max_step=40.0)
    assert r.split == 2 and {35.0, 75.0} <= set(r.mesh.s.tolist())
    # no interval is split below min_step: a 10 m interval with min_step 6 m stays whole
    assert refine(mesh, est, fraction=0.9, min_step=6.0, max_step=40.0).split == 0


def test_refinement_merges_where_the_estimate_is_far_below_the_mean():
    mesh = Mesh.from_points(np.arange(11) * 10.0)
    est = np.full(10, 1e-6)
    est[0] = 1.0  # the mean is 0.1: everything else is far below it
    r = refine(mesh, est, fraction=0.5, min_step=1.0, max_step=20.0)
    assert r.split == 1
    # intervals 0, 1 and 9 border the split one; pairs (2,3), (4,5), (6,7) merge, 8 and 9 do not
    np.testing.assert_allclose(r.mesh.s, [0, 5, 10, 20, 40, 60, 80, 90, 100])
    assert r.merged == 3 and r.mesh.length == 100.0
    # merging never makes an interval longer than max_step
    assert refine(mesh, est, fraction=0.5, min_step=1.0, max_step=15.0).merged == 0
    # an interval that could not be checked (NaN) is split
    est[5] = math.nan
    assert 55.0 in refine(mesh, est, fraction=0.5, min_step=1.0, max_step=20.0).mesh.s


def test_mesh_points_are_checked():
    with pytest.raises(ValueError, match="start at 0 and increase"):
        Mesh.from_points(np.array([0.0, 10.0, 5.0, 20.0, 30.0, 40.0]))


# --- the NLP on a non-uniform mesh -----------------------------------------------------------------

def _mixed_mesh(length: float) -> Mesh:
    """5 m intervals over the first third of the lap, 15 m elsewhere (about)."""
    a = np.linspace(0.0, length / 3, int(length / 3 / 5.0) + 1)
    b = np.linspace(length / 3, length, int(2 * length / 3 / 15.0) + 1)[1:]
    return Mesh.from_points(np.concatenate([a, b]))


def test_the_guess_tables_are_the_same_in_chunks_and_sized_by_the_typical_interval(tmp_path, session_plugins,
                                                                                   monkeypatch):
    from aerokit.core.ocp import guess

    prob = build_problem(quickstart_config(tmp_path, session_plugins, "g", step=20.0), session_plugins)
    var = prob.model.variables
    car = guess._Car(prob, var.values("p", "value"), var.values("u", "initial"), False)
    rng = np.random.default_rng(3)
    vx, ax, ay = rng.uniform(5, 80, 50), rng.uniform(-10, 5, 50), rng.uniform(0, 20, 50)
    whole = car.limits(vx, ax, ay)[:4]
    for a, b in zip(whole, guess._limits_table(car, vx, ax, ay, chunk=7)):
        assert np.array_equal(a, b)
    # one very short interval does not make the guess's speed profile finer: its grid follows
    # the median interval (half of it, at most 5 m: here 5 m), not the shortest (0.5 m)
    pts = np.concatenate([[0.0, 0.5], prob.mesh.s[1:]])
    fine = build_problem(quickstart_config(tmp_path, session_plugins, "g", step=20.0), session_plugins,
                         mesh=Mesh.from_points(pts))
    seen = []
    real = guess._profile
    monkeypatch.setattr(guess, "_profile", lambda car, s, *a, **k: (seen.append(s.size), real(car, s, *a, **k))[1])
    guess.initial_guess(fine, compile_code=False)
    assert seen == [int(prob.mesh.length / 5.0)]


def test_regulariser_is_the_same_integral_on_a_non_uniform_mesh(tmp_path, session_plugins):
    cfg = quickstart_config(tmp_path, session_plugins, "u", step=10.0)
    uniform = build_problem(cfg, session_plugins)
    mixed = build_problem(cfg, session_plugins, mesh=_mixed_mesh(uniform.mesh.length))
    assert np.ptp(mixed.mesh.h) > 0 and mixed.layout.N != uniform.layout.N
    # Eq. (43) per metre: the same smooth profiles give the same value on either mesh, to the
    # O(h^2) of the finite differences (0.5 % between 10 m and 5 m in the uniform test)
    assert _regulariser(mixed) == pytest.approx(_regulariser(uniform), rel=0.02)


def test_rate_limits_use_each_intervals_length(tmp_path, session_plugins):
    cfg = quickstart_config(tmp_path, session_plugins, "r", step=10.0)
    mesh = _mixed_mesh(build_problem(cfg, session_plugins).mesh.length)
    prob = build_problem(cfg, session_plugins, mesh=mesh)
    rate = next(b for b in prob.structured.blocks if b.name == "rate")
    np.testing.assert_allclose(rate.data[1], mesh.h)  # the distance between U_k and U_k+1
    const = build_problem(quickstart_config(tmp_path, session_plugins, "c", 'controls = "constant"\n', step=10.0),
                          session_plugins, mesh=mesh)
    rate = next(b for b in const.structured.blocks if b.name == "rate")
    np.testing.assert_allclose(rate.data[1], 0.5 * (mesh.h + np.roll(mesh.h, -1)))  # mid-interval to mid-interval


# --- one small adaptive run -----------------------------------------------------------------------

ADAPTIVE = 'mesh = "adaptive"\nmin_step = 5.0\nmax_step = 30.0\nmax_rounds = 2\ntolerance = 1e-6\n'


@pytest.fixture(scope="module")
def adaptive(tmp_path_factory, session_plugins):
    tmp = tmp_path_factory.mktemp("adaptive")
    cfg = quickstart_config(tmp, session_plugins, "adaptive", ADAPTIVE + "[sensitivities]\nvalues = [\"tyre.mu0\"]\n",
                            step=30.0)  # the initial step in a 100 m radius corner
    return cfg, run(cfg, session_plugins, command="pytest")


def test_an_adaptive_run_refines_and_records_its_rounds(adaptive, quick_result):
    cfg, res = adaptive
    assert res.success and res.grid["mesh"] == "adaptive" and res.grid["rounds"] == 2
    rounds = res.refinement
    assert [r["round"] for r in rounds] == [1, 2] and all(r["success"] for r in rounds)
    assert rounds[0]["split"] > 0 and rounds[1]["split"] == 0  # the last round refines no more
    assert rounds[1]["intervals"] == rounds[0]["intervals"] + rounds[0]["split"] - rounds[0]["merged"]
    # the whole run is counted: every round's iterations, and a wall time above the rounds' sum
    assert res.solver.iterations == sum(r["iterations"] for r in rounds) == sum(s.iterations for s in res.solver.stages)
    assert [s.name for s in res.solver.stages] == ["mesh1_solve", "mesh2_solve"]
    assert res.solver.wall_time >= sum(r["wall_time_s"] for r in rounds)
    h = np.diff(res.mesh["s"])
    assert res.interval_error.shape == h.shape and h.min() >= 5.0 - 1e-9 and h.max() <= 30.0 + 1e-9
    assert res.grid["intervals"] == h.size and res.grid["min_step"] == pytest.approx(h.min())
    # the quick start's laps fall with the step (20 / 10 / 5 m: 32.38 / 32.30 / 32.27 s, BENCHMARKS.md);
    # intervals of 5 to 30 m, fine where the estimate was large, give a lap no slower than the
    # uniform 20 m one and within 0.3 % of it
    assert res.laptime <= quick_result.laptime + 1e-3
    assert res.laptime == pytest.approx(quick_result.laptime, rel=3e-3)
    # sensitivities on the final, non-uniform mesh (not refused as a change of the problem's size)
    (sens,) = res.value_sensitivities
    assert sens.key == "tyre.mu0" and not sens.error and sens.sensitivity < 0


def test_the_mesh_and_its_estimate_survive_the_result_file(adaptive, tmp_path):
    _, res = adaptive
    back = read_result(write_result(res, tmp_path / "a.h5"))
    np.testing.assert_array_equal(back.mesh["s"], res.mesh["s"])
    np.testing.assert_array_equal(back.interval_error, res.interval_error)
    assert back.refinement == res.refinement and back.grid["mesh"] == "adaptive"
    assert back.summary()["mesh"]["rounds"][1]["intervals"] == res.grid["intervals"]


@pytest.mark.slow  # a third solve (a warm start of this problem takes about as long as a cold one)
def test_init_from_an_adaptive_result_starts_on_its_mesh(adaptive, session_plugins):
    cfg, res = adaptive
    again = run(cfg.with_value("grid.max_rounds", 1), session_plugins, init=res)
    np.testing.assert_array_equal(again.mesh["s"], res.mesh["s"])  # the same mesh: a full warm start
    assert again.solver.stages[0].options.get("warm_start_init_point") == "yes"  # with the multipliers
    assert again.laptime == pytest.approx(res.laptime, abs=2e-3)


def test_show_and_plot_name_the_mesh(adaptive):
    import io

    from rich.console import Console

    from aerokit.presentation import plots
    from aerokit.presentation.console import summary

    _, res = adaptive
    buf = io.StringIO()
    Console(file=buf, width=200).print(summary(res))
    text = buf.getvalue()
    h = np.diff(res.mesh["s"])
    assert f"adaptive: {h.size} intervals of {h.min():.2f} to {h.max():.2f} m, 2 rounds" in text
    assert f"{res.refinement[0]['laptime_s']:.3f}, {res.laptime:.3f} s" in text  # the laps of the rounds
    fig = plots.mesh_spacing(res)
    spacing, estimate = fig.axes
    assert spacing.get_ylabel() == "interval length h (m)" and estimate.get_yscale() == "log"
    assert "adaptive, 2 rounds" in fig._suptitle.get_text()
