"""A structure-exploiting NLP: stage functions mapped over the grid, with their own derivatives.

The minimum-lap-time NLP is a sum of small nonlinear functions, each applied at many grid
points to a handful of decision variables (a collocation point's states, controls, algebraics
and parameters), plus linear constraints (collocation polynomials, continuity) and a quadratic
regulariser. Letting CasADi differentiate the assembled problem colours the whole Jacobian
and Hessian (slow to build, slow to evaluate); instead, each stage function's Jacobian and
Hessian are derived once, symbolically (SX, a few dozen variables), mapped over its instances
(compiled CasADi Functions), and their nonzeros are scattered into the global sparse matrices
with precomputed numpy index arrays. Build time is seconds; evaluation is as fast as a fully
expanded SX problem.

Everything here is generic: stage functions, index arrays and coefficients only.
"""

from __future__ import annotations

import hashlib
from collections import OrderedDict

import attrs
import casadi as ca
import numpy as np


def sparse_dm(nrow: int, ncol: int, rows, cols, vals) -> ca.DM:
    """A constant sparse matrix from triplets (duplicates are summed)."""
    rows = np.asarray(rows, dtype=np.int64).ravel()
    cols = np.asarray(cols, dtype=np.int64).ravel()
    vals = np.asarray(vals, dtype=float).ravel()
    if rows.size == 0:
        return ca.DM(nrow, ncol)
    key = cols * nrow + rows
    if key.size < 2 or np.all(key[1:] > key[:-1]):  # already sorted and unique (e.g. one entry per column)
        return ca.DM(sparsity_of_keys(nrow, ncol, key), vals.tolist())
    uniq, inv = np.unique(key, return_inverse=True)  # sorted: column-major order
    summed = np.bincount(inv, weights=vals, minlength=uniq.size)
    return ca.DM(sparsity_of_keys(nrow, ncol, uniq), summed.tolist())


def summing(nrow: int, rows: np.ndarray) -> ca.DM:
    """The 0/1 matrix that adds its k-th input to row ``rows[k]`` (rows in any order, repeats summed
    in input order)."""
    return sparse_dm(nrow, rows.size, rows, np.arange(rows.size), np.ones(rows.size))


def sparsity_of_keys(nrow: int, ncol: int, keys: np.ndarray) -> ca.Sparsity:
    """The pattern of the sorted, unique column-major keys ``col * nrow + row``: compressed
    columns straight from them (no triplet sort); lists cross into CasADi faster than arrays."""
    colind = np.searchsorted(keys // nrow, np.arange(ncol + 1))
    return ca.Sparsity(nrow, ncol, colind.tolist(), (keys % nrow).tolist())


@attrs.frozen(kw_only=True, eq=False)
class StageBlock:
    """One stage function applied at ``index.shape[0]`` instances.

    :param fn: SX Function (v[n_v], data[n_d]) -> o[n_o], in physical units.
    :param index: (n_inst, n_v) positions in the decision vector of each instance's inputs.
    :param data: (n_d, n_inst) numeric data per instance (e.g. distance, curvature).
    :param g_rows: (n_inst, n_o) constraint row fed by each output, -1 for none.
    :param g_coef: (n_inst, n_o) factor on the output in that row.
    :param f_coef: (n_inst, n_o) factor on the output in the objective.
    """

    name: str
    fn: ca.Function
    index: np.ndarray
    data: np.ndarray
    g_rows: np.ndarray
    g_coef: np.ndarray
    f_coef: np.ndarray


@attrs.frozen(kw_only=True, eq=False)
class StructuredNLP:
    """g(w) = A w + sum_b R_b o_b(w);  f(w) = sum_b c_b . o_b(w) + |Q w|^2;  w scaled, phys = scale * w."""

    n_w: int
    n_g: int
    scale: np.ndarray
    blocks: tuple[StageBlock, ...]
    linear: ca.DM  # A (n_g x n_w), on the scaled variables
    quadratic: ca.DM  # Q (n_q x n_w), on the scaled variables

    def evaluator(self, parallel: str = "serial", compile_code: bool = True) -> "Evaluator":
        return Evaluator(self, parallel, compile_code)

    def fingerprint(self) -> str:
        """A hash of everything but the bounds: two problems with the same fingerprint share functions.

        Covers each stage function (its serialised expression graph), where its instances read and
        write, their data and coefficients, the linear rows, the regulariser and the scaling. Bounds
        (fixed design parameters, rate limits, track edges) live outside the StructuredNLP.
        """
        h = hashlib.sha256(f"{self.n_w} {self.n_g}".encode())
        for b in self.blocks:
            h.update(b.name.encode())
            h.update(b.fn.serialize().encode())
            for a in (b.index, b.data, b.g_rows, b.g_coef, b.f_coef):
                h.update(str(a.shape).encode())
                h.update(np.ascontiguousarray(a).tobytes())
        for dm in (self.linear, self.quadratic):
            r, c, v = _triplets(dm)
            h.update(str(dm.shape).encode())
            for a in (r, c, v):
                h.update(a.tobytes())
        h.update(np.ascontiguousarray(self.scale, float).tobytes())
        return h.hexdigest()


def _triplets(dm: ca.DM) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r, c = dm.sparsity().get_triplet()
    return np.asarray(r, np.int64), np.asarray(c, np.int64), np.asarray(dm.nonzeros(), float)


class _Scatter:
    """Global sparse pattern assembled from contributions, and where each contribution lands."""

    def __init__(self, nrow: int, ncol: int, parts: list[tuple[np.ndarray, np.ndarray]]):
        rows = np.concatenate([p[0] for p in parts]) if parts else np.zeros(0, np.int64)
        cols = np.concatenate([p[1] for p in parts]) if parts else np.zeros(0, np.int64)
        key = cols * nrow + rows
        uniq, inv = np.unique(key, return_inverse=True)
        self.nnz = uniq.size
        self.sparsity = sparsity_of_keys(nrow, ncol, uniq)
        self.positions = []
        start = 0
        for p in parts:
            self.positions.append(inv[start: start + p[0].size])
            start += p[0].size

    def assemble(self, values: list[np.ndarray]) -> ca.DM:
        pos = np.concatenate(self.positions) if self.positions else np.zeros(0, np.int64)
        vals = np.concatenate(values) if values else np.zeros(0)
        return ca.DM(self.sparsity, np.bincount(pos, weights=vals, minlength=self.nnz))


def _csc_matvec(rows: np.ndarray, cols: np.ndarray, vals: np.ndarray, x: np.ndarray, n: int) -> np.ndarray:
    return np.bincount(rows, weights=vals * x[cols], minlength=n)


class _BlockEval:
    def __init__(self, b: StageBlock, scale: np.ndarray, parallel: str, compile_code: bool):
        from .compiled import compile_function

        self.b = b
        n_inst, n_v = b.index.shape
        self.n_inst, self.n_v = n_inst, n_v
        self.n_o = b.fn.size1_out(0)
        v = ca.SX.sym("v", n_v)
        dsym = ca.SX.sym("d", b.fn.size1_in(1))
        o = b.fn(v, dsym)
        jac = ca.jacobian(o, v)
        m = ca.SX.sym("m", self.n_o)
        hess = ca.triu(ca.hessian(ca.dot(m, o), v)[0])
        # derivative functions return their nonzeros as a dense column (fast to hand to numpy)
        f_fn = ca.Function(f"aerokit_{b.name}_f", [v, dsym], [o])
        j_fn = ca.Function(f"aerokit_{b.name}_jac", [v, dsym], [ca.vertcat(*jac.nonzeros())])
        h_fn = ca.Function(f"aerokit_{b.name}_hess", [v, dsym, m], [ca.vertcat(*hess.nonzeros())])
        self.F = compile_function(f_fn, enabled=compile_code).map(n_inst, parallel)
        self.J = compile_function(j_fn, enabled=compile_code).map(n_inst, parallel)
        self.H = compile_function(h_fn, enabled=compile_code).map(n_inst, parallel)
        self.data = ca.DM(b.data)
        self.vscale = scale[b.index]  # (n_inst, n_v)
        # Jacobian nonzeros of one instance, and their place in the global matrix
        jr, jc = (np.asarray(a, np.int64) for a in jac.sparsity().get_triplet())
        inst = np.repeat(np.arange(n_inst), jr.size)
        jr_all, jc_all = np.tile(jr, n_inst), np.tile(jc, n_inst)
        grow = b.g_rows[inst, jr_all]
        keep = grow >= 0
        self.j_keep = keep
        self.j_rows = grow[keep]
        self.j_cols = b.index[inst, jc_all][keep]
        self.j_coef = (b.g_coef[inst, jr_all] * scale[b.index[inst, jc_all]])[keep]
        # objective gradient: f_coef * J, summed into columns
        fc = b.f_coef[inst, jr_all]
        fkeep = fc != 0
        self.gf_keep = fkeep
        self.gf_cols = b.index[inst, jc_all][fkeep]
        self.gf_coef = (fc * scale[b.index[inst, jc_all]])[fkeep]
        # Hessian nonzeros (upper triangle of each instance) mapped to the global upper triangle
        hr, hc = (np.asarray(a, np.int64) for a in hess.sparsity().get_triplet())
        inst_h = np.repeat(np.arange(n_inst), hr.size)
        ga = b.index[inst_h, np.tile(hr, n_inst)]
        gb = b.index[inst_h, np.tile(hc, n_inst)]
        self.h_rows = np.minimum(ga, gb)
        self.h_cols = np.maximum(ga, gb)
        self.h_coef = scale[ga] * scale[gb]
        # routing of outputs (instance-major flattening) to constraint rows and the objective
        flat_rows = b.g_rows.reshape(-1)
        self.g_mask = flat_rows >= 0
        self.g_row_flat = flat_rows[self.g_mask]
        self.g_coef_flat = b.g_coef.reshape(-1)[self.g_mask]
        self.f_coef_flat = b.f_coef.reshape(-1)
        self.lam_rows = np.where(b.g_rows >= 0, b.g_rows, 0)
        self.lam_coef = np.where(b.g_rows >= 0, b.g_coef, 0.0)

    def inputs(self, w: np.ndarray) -> np.ndarray:
        return (w[self.b.index] * self.vscale).T  # (n_v, n_inst)

    def outputs(self, V: np.ndarray) -> np.ndarray:
        return np.asarray(self.F(V, self.data))  # (n_o, n_inst)

    def jac_nz(self, V: np.ndarray) -> np.ndarray:
        return np.asarray(self.J(V, self.data)).reshape(-1, order="F")

    def hess_nz(self, V: np.ndarray, M: np.ndarray) -> np.ndarray:
        return np.asarray(self.H(V, self.data, M)).reshape(-1, order="F")


class FunctionCache:
    """Built NLP functions kept for re-solves, keyed by :meth:`StructuredNLP.fingerprint`.

    Building the evaluator and the derivative Functions is a noticeable part of a solve's build
    time; a sweep whose points differ only in bounds (a fixed wing angle, a brake balance, a
    rate limit) builds them once per worker process and re-solves with new bounds. The
    ``capacity`` most recently used structures are kept.
    """

    def __init__(self, capacity: int = 2):
        self.capacity = capacity
        self._items: OrderedDict[tuple[str, bool], tuple] = OrderedDict()
        self.hits = 0
        self.misses = 0

    def get(self, nlp: StructuredNLP, compile_code: bool):
        """(evaluator, nlp Function, derivative Functions) for ``nlp``, built or reused."""
        key = (nlp.fingerprint(), bool(compile_code))
        if key in self._items:
            self.hits += 1
            self._items.move_to_end(key)
            return self._items[key]
        self.misses += 1
        ev = nlp.evaluator(compile_code=compile_code)
        item = (ev, *mx_functions(ev))
        self._items[key] = item
        while len(self._items) > self.capacity:
            self._items.popitem(last=False)
        return item


class Evaluator:
    """Numeric f, g, grad f, Jacobian and Hessian of a StructuredNLP (numpy in, numpy/DM out)."""

    def __init__(self, nlp: StructuredNLP, parallel: str = "serial", compile_code: bool = True):
        self.nlp = nlp
        self.blocks = [_BlockEval(b, nlp.scale, parallel, compile_code) for b in nlp.blocks]
        self.a_rows, self.a_cols, self.a_vals = _triplets(nlp.linear)
        self.q_rows, self.q_cols, self.q_v = _triplets(nlp.quadratic)
        self.n_q = nlp.quadratic.size1()
        QtQ = ca.mtimes(nlp.quadratic.T, nlp.quadratic)
        qr, qc, qv = _triplets(ca.triu(QtQ))
        self.qtq_hess = 2 * qv
        self.t_rows, self.t_cols, self.t_vals = _triplets(QtQ)
        self.jac = _Scatter(nlp.n_g, nlp.n_w, [(self.a_rows, self.a_cols)] + [(be.j_rows, be.j_cols) for be in self.blocks])
        self.hess = _Scatter(nlp.n_w, nlp.n_w, [(qr, qc)] + [(be.h_rows, be.h_cols) for be in self.blocks])
        self._cache_w: np.ndarray | None = None
        self._cache: dict = {}
        self.n_calls = {"f_g": 0, "grad_f": 0, "jac_g": 0, "hess_lag": 0}

    def _state(self, w: np.ndarray):
        if self._cache_w is None or not np.array_equal(w, self._cache_w):
            self._cache_w = w.copy()
            self._cache = {"V": [be.inputs(w) for be in self.blocks]}
        return self._cache

    def _jac_nz(self, st):
        if "J" not in st:
            st["J"] = [be.jac_nz(V) for be, V in zip(self.blocks, st["V"])]
        return st["J"]

    def f_g(self, w: np.ndarray) -> tuple[float, np.ndarray]:
        self.n_calls["f_g"] += 1
        st = self._state(w)
        if "fg" in st:
            return st["fg"]
        qw = _csc_matvec(self.q_rows, self.q_cols, self.q_v, w, self.n_q)
        f = float(qw @ qw)
        g = _csc_matvec(self.a_rows, self.a_cols, self.a_vals, w, self.nlp.n_g)
        for be, V in zip(self.blocks, st["V"]):
            flat = be.outputs(V).reshape(-1, order="F")  # instance-major: (o0,i0), (o1,i0), ...
            f += float(be.f_coef_flat @ flat)
            g += np.bincount(be.g_row_flat, weights=be.g_coef_flat * flat[be.g_mask], minlength=g.size)
        st["fg"] = (f, g)
        return f, g

    def grad_f(self, w: np.ndarray) -> np.ndarray:
        self.n_calls["grad_f"] += 1
        st = self._state(w)
        grad = 2 * _csc_matvec(self.t_rows, self.t_cols, self.t_vals, w, self.nlp.n_w)
        for be, jn in zip(self.blocks, self._jac_nz(st)):
            grad += np.bincount(be.gf_cols, weights=be.gf_coef * jn[be.gf_keep], minlength=grad.size)
        return grad

    def jac_g(self, w: np.ndarray) -> ca.DM:
        self.n_calls["jac_g"] += 1
        st = self._state(w)
        vals = [self.a_vals] + [be.j_coef * jn[be.j_keep] for be, jn in zip(self.blocks, self._jac_nz(st))]
        return self.jac.assemble(vals)

    def hess_lag(self, w: np.ndarray, lam_f: float, lam_g: np.ndarray) -> ca.DM:
        self.n_calls["hess_lag"] += 1
        st = self._state(w)
        vals = [lam_f * self.qtq_hess]
        for be, V in zip(self.blocks, st["V"]):
            M = be.lam_coef * lam_g[be.lam_rows] + lam_f * be.b.f_coef  # (n_inst, n_o)
            vals.append(be.h_coef * be.hess_nz(V, M.T))
        return self.hess.assemble(vals)


def mx_functions(ev: Evaluator):
    """MX-native nlp dict and grad_f / jac_g / hess_lag Functions built from ``ev``'s pieces.

    Everything is evaluated in CasADi's C++ virtual machine (compiled stage functions where
    available, for f and g too, so the nlp function has no derivatives of its own: the solver
    is told to use these functions and build none, ``no_nlp_grad``). The global matrices are
    filled by gathering the stage functions' nonzeros in place (and adding a second
    contribution where a nonzero has two), or else by constant sparse scatter matrices. Returns
    (nlp, options).
    """
    nlp_s = ev.nlp
    n_w, n_g = nlp_s.n_w, nlp_s.n_g
    w = ca.MX.sym("x", n_w)
    p = ca.MX.sym("p", 0)
    lam_f = ca.MX.sym("lam_f")
    lam_g = ca.MX.sym("lam_g", n_g)
    A, Q = nlp_s.linear, nlp_s.quadratic
    QtQ = ca.mtimes(Q.T, Q)
    f = ca.sumsqr(ca.mtimes(Q, w))
    g = ca.mtimes(A, w)
    grad = 2 * ca.mtimes(QtQ, w)
    jac_parts = [ca.DM(ev.a_vals)]  # A's values, at the first positions of the Jacobian scatter
    jac_pos = [ev.jac.positions[0]]
    hess_parts = [lam_f * ca.DM(ev.qtq_hess)]
    hess_pos = [ev.hess.positions[0]]
    for i, be in enumerate(ev.blocks):
        b = be.b
        n_inst, n_v = b.index.shape
        flat = b.index.reshape(-1)  # instance-major = column-major (n_v x n_inst)
        V = ca.reshape(w[flat.tolist()] * ca.DM(nlp_s.scale[flat]), n_v, n_inst)
        D = ca.DM(b.data)
        O = be.F(V, D)  # compiled where possible: IPOPT gets every derivative from the functions below
        o_vec = ca.vec(O)
        routed = b.g_rows.reshape(-1) >= 0
        n_o = be.n_o
        R = sparse_dm(n_g, n_o * n_inst, b.g_rows.reshape(-1)[routed], np.arange(n_o * n_inst)[routed],
                      b.g_coef.reshape(-1)[routed])
        cf = ca.DM(b.f_coef.reshape(-1))
        g = g + ca.mtimes(R, o_vec)
        f = f + ca.dot(cf, o_vec)
        jvec = ca.vec(be.J(V, D))
        jac_parts.append(ca.DM(be.j_coef) * jvec[np.nonzero(be.j_keep)[0].tolist()])
        jac_pos.append(ev.jac.positions[1 + i])
        picked = ca.DM(be.gf_coef) * jvec[np.nonzero(be.gf_keep)[0].tolist()]  # the objective's entries
        grad = grad + ca.mtimes(summing(n_w, be.gf_cols), picked)
        M = ca.reshape(ca.mtimes(R.T, lam_g) + lam_f * cf, n_o, n_inst)
        hvec = ca.vec(be.H(V, D, M))
        hess_parts.append(ca.DM(be.h_coef) * hvec)
        hess_pos.append(ev.hess.positions[1 + i])

    def fill(scatter: _Scatter, parts, positions):
        """The matrix of ``scatter``'s pattern whose nonzeros sum their contributions ``parts`` (at
        ``positions``). A nonzero's contributions are summed in the order of their positions, as a
        scatter matrix would sum them, so the values are the same to the last bit: a nonzero with one
        or two contributions gathers its first in place (and adds the second); one with more sums
        them all in a small scatter matrix."""
        pos = np.concatenate(positions)
        vals = ca.vertcat(*parts, 0)  # the last entry: a zero, gathered where the scatter sums all
        nnz, n = scatter.nnz, pos.size
        counts = np.bincount(pos, minlength=nnz)
        order = np.argsort(pos, kind="stable")  # contributions by nonzero, each nonzero's in order
        first = np.cumsum(counts) - counts
        few = (counts >= 1) & (counts <= 2)
        gathered = np.full(nnz, n, np.int64)  # the zero, unless a nonzero's first contribution is gathered
        gathered[few] = order[first[few]]
        out = vals[gathered.tolist()]
        rest = np.ones(n, bool)  # the contributions the scatter sums
        rest[gathered[few]] = False
        idx = order[rest[order]]  # in the order of their nonzeros, each nonzero's in order
        if idx.size:
            out = out + ca.mtimes(summing(nnz, pos[idx]), vals[idx.tolist()])
        return ca.MX(scatter.sparsity, out)

    jac = fill(ev.jac, jac_parts, jac_pos)
    hess = fill(ev.hess, hess_parts, hess_pos)
    grad = ca.densify(grad)  # nlpsol copies the gradient's nonzeros as a dense vector
    nlp = ca.Function("nlp", [w, p], [f, g], ["x", "p"], ["f", "g"])
    fns = {"grad_f": ca.Function("nlp_grad_f", [w, p], [f, grad], ["x", "p"], ["f", "grad_f_x"]),
           "jac_g": ca.Function("nlp_jac_g", [w, p], [g, jac], ["x", "p"], ["g", "jac_g_x"]),
           "hess_lag": ca.Function("nlp_hess_l", [w, p, lam_f, lam_g], [hess], ["x", "p", "lam_f", "lam_g"],
                                   ["triu_hess_gamma_x_x"])}
    return nlp, fns
