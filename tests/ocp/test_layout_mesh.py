"""The variable layout (variables by name) and the mesh (interval lengths h_k) of the transcription."""

import numpy as np
import pytest

from aerokit.core.ocp.build import build_problem
from aerokit.core.ocp.mesh import Mesh
from aerokit.core.ocp.transcription import Collocation, DirectCollocation
from tests.conftest import quickstart_config


def test_uniform_mesh_points_are_k_times_h():
    mesh = Mesh.uniform_step(1212.0, 10.0)
    assert mesh.N == 121 and np.all(mesh.h == mesh.h[0])
    assert mesh.step == pytest.approx(1212.0 / 121)
    assert np.array_equal(mesh.s, np.arange(122) * (1212.0 / 121))  # exactly the fixed-step points
    assert mesh.length == pytest.approx(1212.0)
    assert Mesh.uniform_step(30.0, 10.0).N == 4  # never fewer than four intervals


def test_a_non_uniform_mesh_places_points_inside_each_interval():
    s = np.array([0.0, 1.0, 3.0, 6.0])
    mesh = Mesh(s=s, h=np.diff(s))
    tau = np.array([0.25, 0.5, 1.0])
    np.testing.assert_allclose(mesh.points(tau), [[0.25, 1.5, 3.75], [0.5, 2.0, 4.5], [1.0, 3.0, 6.0]])
    assert mesh.step == pytest.approx(2.0) and mesh.length == 6.0


def test_quadrature_weights_integrate_to_the_lap_length():
    """sum_kj h_k B_j is the lap length: the lap time is that quadrature of S_f = dt/ds."""
    s = np.array([0.0, 1.0, 3.0, 6.0, 10.0])
    for mesh in (Mesh(s=s, h=np.diff(s)), Mesh.uniform_step(10.0, 2.5)):
        tr = DirectCollocation(Collocation.create(3, "legendre"), mesh, layout=None)
        assert tr.quadrature_weights().sum() == pytest.approx(10.0, rel=1e-12)


def test_the_layout_finds_every_variable_by_name(tmp_path, session_plugins):
    prob = build_problem(quickstart_config(tmp_path, session_plugins, "names"), session_plugins)
    var = prob.layout.variables
    assert var.names("x")[:5] == ("vx", "vy", "r", "n", "eps")
    assert var.index("u", "delta") == 0 and var.index("p", "roll_stiffness_split") == 0
    assert var.specs("p")[var.index("p", "rear_wing.angle")].unit == "deg"  # a device's, prefixed by its name
    assert var.names("p")[var.index("p", "brake_balance")] == "brake_balance"
    with pytest.raises(KeyError, match="no variable 'vz' among the x"):
        var.index("x", "vz")
    # the decision vector: a value placed by name comes back by name
    w = np.zeros(prob.n_w)
    w[prob.layout.x(3, var.index("x", "vx"))] = 42.0
    w[prob.layout.p(var.index("p", "torque_split"))] = 0.6
    parts = prob.layout.unpack(w)
    assert var.split("x", parts["x"])["vx"][3] == 42.0
    assert var.split("p", parts["p"])["torque_split"] == 0.6
