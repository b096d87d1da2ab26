"""Evaluate a CasADi Function over many points straight into numpy arrays.

Calling a mapped CasADi Function with numpy arguments converts each argument to a DM and each
result back to numpy. For the initial guess's speed tables (hundreds of thousands of points)
those conversions cost more than the evaluation itself. A :class:`Batch` binds contiguous
float64 arrays to a ``FunctionBuffer`` of the mapped function instead: no DM, no extra copies.
"""

from __future__ import annotations

import casadi as ca
import numpy as np


class Batch:
    """``fn`` (inputs and outputs column vectors) evaluated at ``n`` points at once: each argument
    is (rows, n) or (rows, 1) (the same at every point), each result a (rows, n) array.
    The mapped function and its buffer are built once per ``n``."""

    def __init__(self, fn: ca.Function):
        self.fn = fn
        self._sizes: dict[int, tuple[ca.Function, object, object]] = {}
        self._dense = all(fn.sparsity_in(i).is_dense() for i in range(fn.n_in()))

    def _mapped(self, n: int):
        if n not in self._sizes:
            mapped = self.fn.map(n)
            buf, evaluate = mapped.buffer()
            self._sizes[n] = (mapped, buf, evaluate)
        return self._sizes[n]

    def __call__(self, *args) -> list[np.ndarray]:
        arrays = [np.asarray(a, float) for a in args]
        arrays = [a.reshape(-1, 1) if a.ndim < 2 else a for a in arrays]
        n = max(a.shape[1] for a in arrays)
        mapped, buf, evaluate = self._mapped(n)
        if not self._dense:  # a sparse input: the plain call knows how to read it
            return self._plain(mapped, arrays)
        ins = [np.ascontiguousarray(np.broadcast_to(a, (a.shape[0], n)).T).reshape(-1) for a in arrays]
        outs = [np.empty(mapped.nnz_out(i)) for i in range(mapped.n_out())]
        for i, a in enumerate(ins):  # column-major nonzeros: point by point
            buf.set_arg(i, memoryview(a))
        for i, r in enumerate(outs):
            buf.set_res(i, memoryview(r))
        evaluate()
        if buf.ret() != 0:  # an evaluation error: the plain call raises CasADi's own message
            return self._plain(mapped, arrays)
        return [self._dense_out(mapped.sparsity_out(i), r, n) for i, r in enumerate(outs)]

    @staticmethod
    def _plain(mapped: ca.Function, arrays: list[np.ndarray]) -> list[np.ndarray]:
        """The mapped call through DMs: slower, but it reads any sparsity and raises CasADi's errors."""
        return [np.array(r) for r in mapped.call(arrays)]  # call: a list even for one output

    @staticmethod
    def _dense_out(sp: ca.Sparsity, nz: np.ndarray, n: int) -> np.ndarray:
        rows = sp.size1()
        if sp.is_dense():
            return nz.reshape(n, rows).T
        full = np.zeros(rows * sp.size2())
        r, c = sp.get_triplet()
        full[np.asarray(c, int) * rows + np.asarray(r, int)] = nz
        return full.reshape(-1, rows).T
