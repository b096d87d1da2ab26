"""Batch evaluation into numpy arrays gives what the plain mapped CasADi call gives."""

from __future__ import annotations

import casadi as ca
import numpy as np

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
