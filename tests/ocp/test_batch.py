"""Batch evaluation into numpy arrays gives what the plain mapped CasADi call gives."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from aerokit.core.ocp.batch import Batch


def _fn():
    x, y = ca.SX.sym("x", 3), ca.SX.sym("y", 2)
    # a dense output, and one whose middle row is structurally zero (sparse)
    return ca.Function("f", [x, y], [ca.vertcat(ca.sin(x[0]) * y[1], x[1] ** 2, y[0] + x[2]),
                                     ca.vertcat(x[0] * y[0], 0, x[2])])


def test_batch_matches_the_plain_call_dense_sparse_and_broadcast():
    f = _fn()
    rng = np.random.default_rng(3)
    x = rng.normal(size=(3, 7))
    y = rng.normal(size=(2, 1))  # the same at every point
    got = Batch(f)(x, y)
    want = [np.array(r) for r in f.map(7)(x, np.tile(y, (1, 7)))]
    assert [g.shape for g in got] == [(3, 7), (3, 7)]
    for g, w in zip(got, want):
        np.testing.assert_array_equal(g, w)
    np.testing.assert_array_equal(got[1][1], 0.0)
    # by hand at one point
    assert got[0][0, 4] == np.sin(x[0, 4]) * y[1, 0]
    assert got[1][2, 6] == x[2, 6]


def test_batch_reuses_one_buffer_per_size_and_does_not_alias_results():
    f = _fn()
    b = Batch(f)
    a1 = b(np.ones((3, 4)), np.ones((2, 4)))
    a2 = b(2 * np.ones((3, 4)), np.ones((2, 4)))
    b(np.ones((3, 5)), np.ones((2, 5)))
    assert len(b._sizes) == 2
    assert a1[0][1, 0] == 1.0 and a2[0][1, 0] == 4.0  # the first result is not overwritten by the second


def test_a_sparse_input_goes_through_the_plain_call():
    x = ca.SX.sym("x", ca.Sparsity.triplet(3, 1, [0, 2], [0, 0]))  # the middle row is not an input
    f = ca.Function("g", [x], [ca.vertcat(2 * x[0], x[2])])
    (got,) = Batch(f)(np.array([[1.0, 2.0], [0.0, 0.0], [3.0, 4.0]]))
    np.testing.assert_array_equal(got, [[2.0, 4.0], [3.0, 4.0]])


def test_sparse_dm_sums_duplicates_and_keeps_empty_columns():
    from aerokit.core.ocp.structured import sparse_dm

    rows = [0, 2, 2, 1, 0, 2]
    cols = [3, 0, 0, 3, 3, 4]
    vals = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
    dense = np.zeros((3, 6))
    np.add.at(dense, (rows, cols), vals)
    got = sparse_dm(3, 6, rows, cols, vals)
    np.testing.assert_array_equal(np.array(got), dense)
    assert got.nnz() == 4  # (2,0) and (0,3) were given twice
    assert sparse_dm(3, 6, [], [], []).nnz() == 0


def test_the_guess_tables_loads_are_the_point_functions_rows_to_the_last_bit(tmp_path, session_plugins):
    """The speed tables read six rows of the point function (wheel loads, drag, rolling resistance)
    from a function of those rows alone: at any point they are the full function's rows, bit for bit."""
    from aerokit.core.ocp.build import build_problem
    from aerokit.core.ocp.guess import LOADS, _rows_of
    from tests.conftest import quickstart_config

    prob = build_problem(quickstart_config(tmp_path, session_plugins, "rows", step=40.0), session_plugins)
    fn = prob.point.function
    idx = {o.name: i for i, o in enumerate(prob.point.outputs)}
    lean = _rows_of(fn, 4, [idx[n] for n in LOADS])
    assert lean.n_out() == 1 and lean.size1_out(0) == 6
    assert lean.n_nodes() < fn.n_nodes() / 2  # the tyres and the dynamics are left out
    rng = np.random.default_rng(7)
    n = 50
    args = [rng.uniform(0.5, 1.5, size=(fn.size1_in(i), n)) for i in range(fn.n_in())]
    args[0][0] *= 40.0  # vx (m/s)
    full = np.array(fn.map(n)(*args)[4])
    rows = np.array(lean.map(n)(*args))
    np.testing.assert_array_equal(rows, full[[idx[k] for k in LOADS]])
    # as the guess calls it: at 1 m/s on a flat straight the four loads carry the car's weight
    from aerokit.core.ocp.guess import _Car

    var = prob.model.variables
    car = _Car(prob, var.values("p", "value"), var.values("u", "initial"))
    vx, zero = np.array([1.0, 30.0]), np.zeros(2)
    loads = car.loads(*car._inputs(vx, zero, zero))[0]
    outs, _ = car.evaluate(vx, zero, zero)
    np.testing.assert_array_equal(loads, outs[[idx[k] for k in LOADS]])
    v = prob.model.vehicle
    assert loads[:4, 0].sum() == pytest.approx(v.mass * v.gravity, rel=1e-3)
    assert loads[:4, 1].sum() > loads[:4, 0].sum()  # downforce at 30 m/s
