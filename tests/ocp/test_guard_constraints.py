"""Guards (Constraint.points = "interval") are enforced once per interval, at its middle
collocation point; every other path constraint at every collocation point."""

import numpy as np

from aerokit.core.ocp.build import build_problem
from tests.conftest import quickstart_config


GUARDS = '[tyre]\ngrip_limit = "forces"\nslip_limit_points = "interval"\n'  # the slip limits of the force form


def test_slip_guards_once_per_interval(tmp_path, session_plugins):
    prob = build_problem(quickstart_config(tmp_path, session_plugins, "g", GUARDS, step=20.0), session_plugins)
    cons = prob.point.constraints
    guards = [c.name for c in cons if c.points == "interval"]
    # on request the Pacejka tyre declares its slip-peak limits as guards: two per wheel
    assert sorted(guards) == sorted(f"{k}_{w}" for k in ("slip_ratio_peak", "slip_angle_peak")
                                    for w in ("fl", "fr", "rl", "rr"))
    N, d = prob.layout.N, prob.collocation.degree
    _, start, count = next(b for b in prob.g_blocks if b[0] == "path")
    assert count == N * (d * (len(cons) - len(guards)) + len(guards))
    # the guard rows are fed by the middle collocation point only
    block = prob.structured.blocks[0]
    g_first = 1 + prob.layout.nx + prob.layout.nz  # outputs: dxds, S_f, algebraics, then path constraints
    out = g_first + [c.name for c in cons].index("slip_angle_peak_fl")
    fed = block.g_rows[:, out] >= 0
    j_of_instance = np.repeat(np.arange(d), N)  # instances are j-major
    assert set(j_of_instance[fed]) == {d // 2}
    assert fed.sum() == N


def test_a_guard_is_still_enforced(tmp_path, session_plugins):
    """Its rows carry the constraint's bounds (scaled), like any path row."""
    prob = build_problem(quickstart_config(tmp_path, session_plugins, "h", GUARDS, step=20.0), session_plugins)
    cons = prob.point.constraints
    c = next(c for c in cons if c.name == "slip_ratio_peak_rr")
    block = prob.structured.blocks[0]
    out = 1 + prob.layout.nx + prob.layout.nz + list(cons).index(c)
    rows = block.g_rows[block.g_rows[:, out] >= 0, out]
    assert np.allclose(prob.lbg[rows], c.lower / c.scale) and np.allclose(prob.ubg[rows], c.upper / c.scale)
    assert np.all(np.isfinite(prob.ubg[rows]))


def test_slip_limits_at_every_point_by_default(tmp_path, session_plugins):
    cfg = quickstart_config(tmp_path, session_plugins, "all", step=20.0)
    prob = build_problem(cfg, session_plugins)
    assert all(c.points == "all" for c in prob.point.constraints)
    _, _, count = next(b for b in prob.g_blocks if b[0] == "path")
    assert count == prob.layout.N * prob.collocation.degree * len(prob.point.constraints)
