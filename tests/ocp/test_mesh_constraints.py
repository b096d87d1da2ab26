"""Constraints on the mesh values of the controls (Constraint.points = "mesh"): Eq. (39), Te Tb = 0,
holds on U_k, and between mesh values the torques blend linearly."""

import numpy as np
import pytest

from aerokit import Constraint
from aerokit.core.ocp.build import build_problem
from tests.conftest import quickstart_config


MESH = '[powertrain]\nexclusive_at = "mesh"\n'


def test_exclusivity_on_the_mesh_values(tmp_path, session_plugins):
    prob = build_problem(quickstart_config(tmp_path, session_plugins, "m", MESH, step=20.0), session_plugins)
    cons = prob.point.constraints
    assert [c.name for c in cons if c.points == "mesh"] == ["drive_brake_exclusive"]
    N = prob.layout.N
    name, start, count = next(b for b in prob.g_blocks if b[0] == "mesh_path")
    assert count == N
    block = next(b for b in prob.structured.blocks if b.name == "mesh_path")
    # instance k reads the mesh controls U_k and the parameters, and feeds row start + k
    names = [c.name for c in prob.model.controls]
    i_te, i_tb = names.index("Te"), names.index("Tb")
    assert np.array_equal(block.index[:, i_te], prob.layout.u(np.arange(N), i_te))
    assert np.array_equal(block.g_rows[:, 0], start + np.arange(N))
    # -Te Tb / (Te,max Tb,max) / complementarity at hand-picked torques
    pt = prob.model.powertrain.config
    v = np.zeros(block.index.shape[1])
    v[i_te], v[i_tb] = 300.0, -2000.0
    out = float(block.fn(v, 0.0))
    expected = 300.0 * 2000.0 / (pt.max_torque * pt.max_brake_torque) / pt.complementarity
    assert out == pytest.approx(expected, rel=1e-12)
    assert prob.ubg[start] == pytest.approx(1.0)  # upper = complementarity, divided by its scale
    # and no longer at the collocation points
    g_first = 1 + prob.layout.nx + prob.layout.nz
    point = prob.structured.blocks[0]
    assert np.all(point.g_rows[:, g_first + [c.name for c in cons].index("drive_brake_exclusive")] < 0)


def test_exclusivity_at_every_point_by_default(tmp_path, session_plugins):
    cfg = quickstart_config(tmp_path, session_plugins, "a", step=20.0)
    prob = build_problem(cfg, session_plugins)
    assert all(c.points == "all" for c in prob.point.constraints)
    assert next(b for b in prob.g_blocks if b[0] == "mesh_path")[2] == 0


def test_mesh_constraint_on_a_state_is_refused(tmp_path, session_plugins, monkeypatch):
    from aerokit.plugins.electric_4wd import Electric4WD

    def constraints(self, values, wheel_speeds):
        return (Constraint(name="bad", expr=wheel_speeds[0] - 1e3, upper=0.0, points="mesh"),)

    monkeypatch.setattr(Electric4WD, "constraints", constraints)
    with pytest.raises(Exception, match="points = 'mesh' needs a constraint on controls and parameters alone"):
        build_problem(quickstart_config(tmp_path, session_plugins, "b", step=20.0), session_plugins)
