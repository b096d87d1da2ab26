"""EXPERIMENT (not used by aerokit): the condensed transcription, measured against the full one.

    python benchmarks/experiments/condensed.py [CONFIG]     # default: configs/quickstart.toml

Result on this machine (quick start, 10 m, see BENCHMARKS.md "transcription variants"): it
converges to the same lap in fewer IPOPT iterations, but the time per iteration in MUMPS is
*not* lower, because the KKT block of an interval is set by its ~95 constraint rows (path
constraints at three collocation points, which stay), not by its variables; and evaluating
through Python costs more than the compiled full problem. So aerokit keeps the full one.

The condensed transcription: the same collocation, with each interval's inner unknowns eliminated.

The full transcription (:mod:`.assembler`) gives IPOPT every collocation state and algebraic
variable; each interval's block of the KKT matrix is then ~150 wide, and MUMPS spends nearly all
of an iteration factorising it. Here each interval's collocation states Xc and load-transfer
algebraics Z are found by Newton's method from the interval's mesh state x_k, controls u_k and
the design parameters p (the collocation equations and Eqs. 41-42 solved exactly), so IPOPT sees
only [x_k, u_k, zbar_k] per interval (zbar: the interval mean of Z, which the regulariser of
Eq. 43 acts on) plus p. Exact first and second derivatives follow from the implicit function
theorem: with R(y, q) = 0, Y = dy/dq = -R_y^-1 R_q, and for a weighted output sum mu'O the
adjoint lam = -R_y^-T O_y' mu gives the Hessian [Y; I]' grad^2_(y,q) (mu'O + lam'R) [Y; I].

The discretisation is identical to the full one (same points, same equations, same path
constraints at the same collocation points), so both reach the same optimum; only the linear
algebra changes. Everything here is generic: it uses the model's point function and the full
problem's layout, bounds and scales, never a component by name.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from aerokit.core.ocp.assembler import NLPProblem
from aerokit.core.ocp.compiled import compile_function
from aerokit.core.ocp.structured import _triplets, sparse_dm


class NewtonFailed(RuntimeError):
    pass


class CondensedProblem:
    """Variables, bounds and numeric evaluation of the condensed NLP of ``prob``."""

    def __init__(self, prob: NLPProblem, *, compile_code: bool = True):
        self.prob = prob
        lay, model, col = prob.layout, prob.model, prob.collocation
        N, d, nx, nu, nz, npar = lay.N, lay.d, lay.nx, lay.nu, lay.nz, lay.n_params
        self.N, self.d, self.nx, self.nu, self.nz, self.npar = N, d, nx, nu, nz, npar
        nb = nx + nu + nz
        self.nb = nb
        self.n_v = N * nb + npar
        sc = prob.scale
        xs = sc[[lay.x(0, i) for i in range(nx)]]
        zs = sc[[lay.z(0, 0, i) for i in range(nz)]]
        us = sc[[lay.u(0, i) for i in range(nu)]]
        ps = sc[[lay.p(i) for i in range(npar)]]
        self.xs, self.zs = xs, zs
        # condensed variable -> full variable (for bounds, scales, guesses and results)
        k = np.arange(N)[:, None]
        full_of = np.concatenate([lay.x(k, np.arange(nx)[None, :]), lay.u(k, np.arange(nu)[None, :])], axis=1)
        self._full_xu = full_of  # (N, nx + nu)
        self.scale = np.concatenate([np.tile(np.concatenate([xs, us, zs]), N), ps])
        lo_full, hi_full = prob.lbx, prob.ubx  # scaled
        lbv = np.zeros(self.n_v)
        ubv = np.zeros(self.n_v)
        blk = np.arange(N)[:, None] * nb
        lbv[(blk + np.arange(nx + nu)[None, :]).ravel()] = lo_full[full_of].ravel()
        ubv[(blk + np.arange(nx + nu)[None, :]).ravel()] = hi_full[full_of].ravel()
        zi = (blk + nx + nu + np.arange(nz)[None, :]).ravel()
        zfull = np.array([lay.z(0, 0, i) for i in range(nz)])
        lbv[zi] = np.tile(lo_full[zfull], N)
        ubv[zi] = np.tile(hi_full[zfull], N)
        pf = np.array([lay.p(i) for i in range(npar)], dtype=np.int64)
        lbv[N * nb:] = lo_full[pf]
        ubv[N * nb:] = hi_full[pf]
        self.lbx, self.ubx = lbv, ubv

        # --- the interval function: y = [Xc_1..d, Z_1..d] (scaled), q = [x_k, u_k, p] (scaled) ------
        ny = d * (nx + nz)
        nq = nx + nu + npar
        self.ny, self.nq = ny, nq
        y = ca.SX.sym("y", ny)
        q = ca.SX.sym("q", nq)
        dat = ca.SX.sym("dat", 2 * d)  # s_j, kappa_j
        Xc = [y[j * nx:(j + 1) * nx] * ca.DM(xs) for j in range(d)]
        Z = [y[d * nx + j * nz: d * nx + (j + 1) * nz] * ca.DM(zs) for j in range(d)]
        xk = q[:nx] * ca.DM(xs)
        uk = q[nx:nx + nu] * ca.DM(us)
        pk = q[nx + nu:] * ca.DM(ps)
        h = prob.h
        res, path, sf = [], [], []
        ng = len(prob.point.constraints)
        x_s, u_s, z_s, p_s, d_s = (ca.SX.sym(n, m) for n, m in (("x", nx), ("u", nu), ("z", nz), ("p", npar),
                                                                ("d", 2)))
        g_s = prob.point.function(x_s, u_s, z_s, p_s, d_s[0], d_s[1])[3]
        varying = [bool(ca.depends_on(g_s[i], ca.vertcat(x_s, z_s, d_s))) for i in range(ng)]
        clo = np.array([c.lower / c.scale for c in prob.point.constraints])
        chi = np.array([c.upper / c.scale for c in prob.point.constraints])
        plo, phi = [], []
        for j in range(d):
            dxds, sfj, alg, g, _ = prob.point.function(Xc[j], uk, Z[j], pk, dat[j], dat[d + j])
            poly = col.C[0, j] * xk + sum(col.C[r + 1, j] * Xc[r] for r in range(d))
            res.append((h * dxds - poly) / ca.DM(xs))  # collocation equations, as in the full problem
            res.append(alg)  # Eqs. (41)-(42)
            sf.append(sfj)
            rows = [i for i in range(ng) if varying[i] or j == 0]
            path.append(ca.vertcat(*[g[i] for i in rows]))
            plo += [clo[i] for i in rows]
            phi += [chi[i] for i in rows]
        R = ca.vertcat(*res)
        # outputs: continuity end state (scaled), interval time, zbar (scaled), path rows, bounds on Xc
        x_end = (col.D[0] * xk + sum(col.D[r + 1] * Xc[r] for r in range(d))) / ca.DM(xs)
        t_int = h * sum(col.B[j] * sf[j] for j in range(d))
        zbar = sum(col.B[j] * Z[j] for j in range(d)) / ca.DM(zs)
        # bounds of the collocation states (track edges on n, and any finite state bound)
        xlo = lo_full[[lay.xc(0, 0, i) for i in range(nx)]]
        xhi = hi_full[[lay.xc(0, 0, i) for i in range(nx)]]
        i_n = [v.name for v in model.states].index("n")
        bounded = [i for i in range(nx) if i == i_n or np.isfinite(xlo[i]) or np.isfinite(xhi[i])]
        xc_rows = ca.vertcat(*[y[j * nx + i] for j in range(d) for i in bounded])
        O = ca.vertcat(x_end, t_int, zbar, ca.vertcat(*path), xc_rows)
        self.n_o = O.size1()
        self.n_path = len(plo)
        self.bounded = bounded
        self.i_n = i_n
        self._R = compile_function(ca.Function("aerokit_cond_R", [y, q, dat], [R, ca.densify(ca.jacobian(R, y))]),
                                   enabled=compile_code).map(N)
        Ry, Rq = ca.jacobian(R, y), ca.jacobian(R, q)
        Oy, Oq = ca.jacobian(O, y), ca.jacobian(O, q)
        self._J = compile_function(ca.Function("aerokit_cond_J", [y, q, dat],
                                               [O, ca.densify(Ry), ca.densify(Rq), ca.densify(Oy), ca.densify(Oq)]),
                                   enabled=compile_code).map(N)
        mu = ca.SX.sym("mu", self.n_o)
        lam = ca.SX.sym("lam", ny)
        yq = ca.vertcat(y, q)
        Lag = ca.dot(mu, O) + ca.dot(lam, R)
        W = ca.hessian(Lag, yq)[0]
        self._W = compile_function(ca.Function("aerokit_cond_W", [y, q, dat, mu, lam], [ca.densify(W)]),
                                   enabled=compile_code).map(N)
        self.dat = np.vstack([prob.s_colloc, prob.kappa_colloc])  # (2d, N)

        # --- constraint rows ------------------------------------------------------------------------
        # per interval: continuity (nx), zbar definition (nz), path rows, Xc bound rows
        n_xc = d * len(bounded)
        self.rows_per = nx + nz + self.n_path + n_xc
        lbg_i = np.concatenate([np.zeros(nx + nz), plo, np.zeros(n_xc)])
        ubg_i = np.concatenate([np.zeros(nx + nz), phi, np.zeros(n_xc)])
        lbg = np.tile(lbg_i, (N, 1))
        ubg = np.tile(ubg_i, (N, 1))
        off = nx + nz + self.n_path
        for j in range(d):
            for m, i in enumerate(bounded):
                lbg[:, off + j * len(bounded) + m] = lo_full[lay.xc(j, np.arange(N), i)]
                ubg[:, off + j * len(bounded) + m] = hi_full[lay.xc(j, np.arange(N), i)]
        lbg, ubg = lbg.reshape(-1), ubg.reshape(-1)
        # rate limits: the full problem's rate block acts on mesh states and controls only
        self.rate = [b for b in prob.structured.blocks if b.name == "rate"]
        n_rate = sum(b.g_rows.size for b in self.rate)
        r0 = N * self.rows_per
        self.n_g = r0 + n_rate
        self.lbg = np.concatenate([lbg, np.zeros(n_rate)])
        self.ubg = np.concatenate([ubg, np.zeros(n_rate)])
        full_to_v = np.full(lay.size, -1, dtype=np.int64)
        full_to_v[full_of.ravel()] = (blk + np.arange(nx + nu)[None, :]).ravel()
        full_to_v[pf] = N * nb + np.arange(npar)
        self.full_to_v = full_to_v
        self.rate_rows = {}
        self._rate_eval = []
        if self.rate:
            b = self.rate[0]
            old_first = min(sl.start for sl in prob.rate_rows.values())
            for name, sl in prob.rate_rows.items():
                self.rate_rows[name] = slice(r0 + sl.start - old_first, r0 + sl.stop - old_first)
                self.lbg[self.rate_rows[name]] = prob.lbg[sl]
                self.ubg[self.rate_rows[name]] = prob.ubg[sl]
            idx = full_to_v[b.index]
            assert (idx >= 0).all()
            rows = r0 + (b.g_rows - old_first)
            self._rate_eval.append((b, idx, rows))
            v_ = ca.SX.sym("v", b.index.shape[1])
            dd = ca.SX.sym("d", b.data.shape[0])
            o = b.fn(v_, dd)
            jac = ca.jacobian(o, v_)
            mm = ca.SX.sym("m", o.size1())
            hs = ca.hessian(ca.dot(mm, o), v_)[0]
            self._rate_fns = (ca.Function("rf", [v_, dd], [o, ca.densify(jac)]).map(b.index.shape[0]),
                              ca.Function("rh", [v_, dd, mm], [ca.densify(hs)]).map(b.index.shape[0]))
        # regularisation: Q of the full problem with each interval's d columns of Z merged into zbar
        qr, qc, qv = _triplets(prob.structured.quadratic)
        newc = full_to_v[qc]
        zmask = newc < 0
        if zmask.any():
            # a Z column (j, k, i) -> zbar (k, i); the full Q entries already carry B_j * scale_z
            zcol = qc[zmask]
            rel = zcol % lay.block - nx * (1 + d)  # position inside the Z part of the block
            kk = zcol // lay.block
            i_z = rel % nz
            newc[zmask] = kk * nb + nx + nu + i_z
            # summed over j (duplicates add up): B_j * scale_z * w over j = scale_z * w, as sum B_j = 1
        self.Q = sparse_dm(prob.structured.quadratic.size1(), self.n_v, qr, newc, qv)
        self.q_r, self.q_c, self.q_v = _triplets(self.Q)
        self.n_q = self.Q.size1()
        QtQ = ca.mtimes(self.Q.T, self.Q)
        self.qtq_r, self.qtq_c, self.qtq_v = _triplets(QtQ)
        self._y = None  # Newton start: the last solution, per interval
        self._cache_v = None
        self._cache = {}
        self.n_newton_failures = 0
        self._build_sparsity()

    # --- mapping to and from the full layout ----------------------------------------------------------
    def from_full(self, w_full: np.ndarray) -> np.ndarray:
        """Condensed (scaled) vector from a full (scaled) one; the Newton start becomes its Xc, Z."""
        lay, N, nb = self.prob.layout, self.N, self.nb
        v = np.zeros(self.n_v)
        mask = self.full_to_v >= 0
        v[self.full_to_v[mask]] = w_full[mask]
        parts = lay.unpack(w_full * self.prob.scale)
        zbar = np.einsum("j,jin->in", self.prob.collocation.B, parts["z"]) / self.zs[:, None]
        for i in range(self.nz):
            v[np.arange(N) * nb + self.nx + self.nu + i] = zbar[i]
        xc = parts["xc"] / self.xs[None, :, None]  # (d, nx, N)
        z = parts["z"] / self.zs[None, :, None]
        self._y = np.concatenate([xc.reshape(self.d * self.nx, N), z.reshape(self.d * self.nz, N)])
        return v

    def to_full(self, v: np.ndarray) -> np.ndarray:
        """Full (scaled) vector from a condensed one: Xc and Z by Newton, the rest copied."""
        y = self._solve_inner(v)
        lay = self.prob.layout
        w = np.zeros(lay.size)
        mask = self.full_to_v >= 0
        w[mask] = v[self.full_to_v[mask]]
        N, d, nx, nz = self.N, self.d, self.nx, self.nz
        xc = y[: d * nx].reshape(d, nx, N)
        z = y[d * nx:].reshape(d, nz, N)
        k = np.arange(N)
        for j in range(d):
            for i in range(nx):
                w[lay.xc(j, k, i)] = xc[j, i]
            for i in range(nz):
                w[lay.z(j, k, i)] = z[j, i]
        return w

    # --- inner solve ----------------------------------------------------------------------------------
    def _q(self, v: np.ndarray) -> np.ndarray:
        N, nb, nx, nu = self.N, self.nb, self.nx, self.nu
        blk = v[: N * nb].reshape(N, nb)
        p = v[N * nb:]
        return np.concatenate([blk[:, : nx + nu].T, np.tile(p[:, None], (1, N))])  # (nq, N)

    def _solve_inner(self, v: np.ndarray, tol: float = 1e-10, max_iter: int = 30) -> np.ndarray:
        Q = self._q(v)
        y = self._y.copy()
        ny, N = self.ny, self.N
        norm_prev = None
        for _ in range(max_iter):
            R, Ry = self._R(y, Q, self.dat)
            R = np.asarray(R)
            norm = np.max(np.abs(R), axis=0)
            if not np.all(np.isfinite(norm)):
                raise NewtonFailed("non-finite collocation residual")
            if np.all(norm < tol):
                self._y = y
                return y
            Ry = np.asarray(Ry).reshape(ny, ny, N, order="F").transpose(2, 0, 1)  # (N, ny, ny)
            try:
                step = np.linalg.solve(Ry, R.T[:, :, None])[:, :, 0].T
            except np.linalg.LinAlgError:
                raise NewtonFailed("singular collocation Jacobian") from None
            active = norm >= tol
            y = y - step * active[None, :]
            if norm_prev is not None and np.max(norm) > 1e6 * max(np.max(norm_prev), 1e-12):
                raise NewtonFailed("diverged")
            norm_prev = norm
        self.n_newton_failures += 1
        raise NewtonFailed(f"collocation equations not solved in {max_iter} Newton steps "
                           f"(residual {np.max(norm):.2g})")

    def _state(self, v: np.ndarray) -> dict:
        if self._cache_v is not None and np.array_equal(v, self._cache_v):
            return self._cache
        y = self._solve_inner(v)
        Q = self._q(v)
        O, Ry, Rq, Oy, Oq = self._J(y, Q, self.dat)
        N, ny, nq, no = self.N, self.ny, self.nq, self.n_o
        Ry = np.asarray(Ry).reshape(ny, ny, N, order="F").transpose(2, 0, 1)
        Rq = np.asarray(Rq).reshape(ny, nq, N, order="F").transpose(2, 0, 1)
        Oy = np.asarray(Oy).reshape(no, ny, N, order="F").transpose(2, 0, 1)
        Oq = np.asarray(Oq).reshape(no, nq, N, order="F").transpose(2, 0, 1)
        lu_inv_Rq = np.linalg.solve(Ry, Rq)  # (N, ny, nq)
        Y = -lu_inv_Rq
        dO = Oq + Oy @ Y  # (N, no, nq)
        self._cache_v = v.copy()
        self._cache = {"y": y, "Q": Q, "O": np.asarray(O), "Ry": Ry, "Y": Y, "Oy": Oy, "dO": dO}
        return self._cache

    # --- sparsity ---------------------------------------------------------------------------------------
    def _q_index(self) -> np.ndarray:
        """(N, nq) positions in v of each interval's q = [x_k, u_k, p]."""
        N, nb, nx, nu = self.N, self.nb, self.nx, self.nu
        k = np.arange(N)[:, None]
        return np.concatenate([k * nb + np.arange(nx + nu)[None, :],
                               np.broadcast_to(N * nb + np.arange(self.npar)[None, :], (N, self.npar))], axis=1)

    def _build_sparsity(self):
        N, nx, nz, nb, nq, no = self.N, self.nx, self.nz, self.nb, self.nq, self.n_o
        qidx = self._q_index()
        # interval output o -> constraint row; continuity: row = x_{k+1} - x_end, zbar row = zbar - zbar(y)
        out_row = np.zeros((N, no), dtype=np.int64)
        out_coef = np.zeros((N, no))
        base = np.arange(N)[:, None] * self.rows_per
        out_row[:, :nx] = base + np.arange(nx)[None, :]
        out_coef[:, :nx] = -1.0
        out_row[:, nx] = -1  # interval time: objective
        out_row[:, nx + 1: nx + 1 + nz] = base + nx + np.arange(nz)[None, :]
        out_coef[:, nx + 1: nx + 1 + nz] = -1.0
        rest = no - (nx + 1 + nz)
        out_row[:, nx + 1 + nz:] = base + nx + nz + np.arange(rest)[None, :]
        out_coef[:, nx + 1 + nz:] = 1.0
        self.out_row, self.out_coef = out_row, out_coef
        self.f_coef = np.zeros(no)
        self.f_coef[nx] = 1.0
        # linear parts: + x_{k+1} (scaled) in continuity rows, + zbar_k in zbar rows
        lin_r, lin_c = [], []
        k = np.arange(N)
        for i in range(nx):
            lin_r.append(k * self.rows_per + i)
            lin_c.append(((k + 1) % N) * nb + i)
        for i in range(nz):
            lin_r.append(k * self.rows_per + nx + i)
            lin_c.append(k * nb + nx + self.nu + i)
        self.lin_r, self.lin_c = np.concatenate(lin_r), np.concatenate(lin_c)
        # Jacobian: dense (no x nq) per interval for rows with a constraint, + linear, + rate block
        g_mask = out_row >= 0  # (N, no)
        jr = np.repeat(out_row[:, :, None], nq, axis=2)
        jc = np.repeat(qidx[:, None, :], no, axis=1)
        keep = np.repeat(g_mask[:, :, None], nq, axis=2)
        self.j_keep = keep
        parts_r = [jr[keep], self.lin_r]
        parts_c = [jc[keep], self.lin_c]
        for b, idx, rows in self._rate_eval:
            nr, nv = rows.shape[1], idx.shape[1]
            parts_r.append(np.repeat(rows[:, :, None], nv, axis=2).ravel())
            parts_c.append(np.repeat(idx[:, None, :], nr, axis=1).ravel())
        rr, cc = np.concatenate(parts_r), np.concatenate(parts_c)
        key = cc * self.n_g + rr
        uniq, inv = np.unique(key, return_inverse=True)
        self.jac_sp = ca.Sparsity.triplet(self.n_g, self.n_v, (uniq % self.n_g).astype(int).tolist(),
                                          (uniq // self.n_g).astype(int).tolist())
        self.jac_pos, self.jac_nnz = inv, uniq.size
        # Hessian: dense nq x nq per interval (upper), rate block, regulariser
        hr = np.repeat(qidx[:, :, None], nq, axis=2)
        hc = np.repeat(qidx[:, None, :], nq, axis=1)
        hparts_r, hparts_c = [np.minimum(hr, hc).ravel()], [np.maximum(hr, hc).ravel()]
        for b, idx, rows in self._rate_eval:
            nv = idx.shape[1]
            a = np.repeat(idx[:, :, None], nv, axis=2)
            c = np.repeat(idx[:, None, :], nv, axis=1)
            hparts_r.append(np.minimum(a, c).ravel())
            hparts_c.append(np.maximum(a, c).ravel())
        up = self.qtq_r <= self.qtq_c
        hparts_r.append(self.qtq_r[up])
        hparts_c.append(self.qtq_c[up])
        rr, cc = np.concatenate(hparts_r), np.concatenate(hparts_c)
        key = cc * self.n_v + rr
        uniq, inv = np.unique(key, return_inverse=True)
        self.hess_sp = ca.Sparsity.triplet(self.n_v, self.n_v, (uniq % self.n_v).astype(int).tolist(),
                                           (uniq // self.n_v).astype(int).tolist())
        self.hess_pos, self.hess_nnz = inv, uniq.size
        self.qtq_up = up

    # --- NLP functions (scaled) -------------------------------------------------------------------------
    def _rate_inputs(self, v, b, idx):
        return (v[idx] * self.scale[idx]).T

    def f(self, v) -> float:
        st = self._state(v)
        qw = np.bincount(self.q_r, weights=self.q_v * v[self.q_c], minlength=self.n_q)
        return float(np.sum(st["O"][self.nx])) + float(qw @ qw)

    def g(self, v) -> np.ndarray:
        st = self._state(v)
        g = np.zeros(self.n_g)
        O = st["O"].T  # (N, no)
        m = self.out_row >= 0
        np.add.at(g, self.out_row[m], (self.out_coef * O)[m])
        np.add.at(g, self.lin_r, v[self.lin_c])
        for (b, idx, rows), (fr, _) in zip(self._rate_eval, [self._rate_fns]):
            o, _ = fr(self._rate_inputs(v, b, idx), b.data)
            g[rows.ravel()] += (np.asarray(o).T * b.g_coef).ravel()
        return g

    def grad_f(self, v) -> np.ndarray:
        st = self._state(v)
        grad = 2 * np.bincount(self.qtq_r, weights=self.qtq_v * v[self.qtq_c], minlength=self.n_v)
        np.add.at(grad, self._q_index().ravel(), st["dO"][:, self.nx, :].ravel())
        return grad

    def jac_g(self, v) -> ca.DM:
        st = self._state(v)
        vals = [(st["dO"] * self.out_coef[:, :, None])[self.j_keep], np.ones(self.lin_r.size)]
        for (b, idx, rows), (fr, _) in zip(self._rate_eval, [self._rate_fns]):
            _, J = fr(self._rate_inputs(v, b, idx), b.data)
            nr, nv = rows.shape[1], idx.shape[1]
            J = np.asarray(J).reshape(nr, nv, -1, order="F").transpose(2, 0, 1)  # (n_inst, nr, nv)
            vals.append((J * b.g_coef[:, :, None] * self.scale[idx][:, None, :]).ravel())
        return ca.DM(self.jac_sp, np.bincount(self.jac_pos, weights=np.concatenate(vals), minlength=self.jac_nnz))

    def hess_lag(self, v, lam_f: float, lam_g: np.ndarray) -> ca.DM:
        st = self._state(v)
        N, ny, nq = self.N, self.ny, self.nq
        mu = np.where(self.out_row >= 0, lam_g[np.maximum(self.out_row, 0)] * self.out_coef, 0.0)
        mu = mu + lam_f * self.f_coef[None, :]  # (N, no)
        # adjoint: Ry' lam = -Oy' mu
        rhs = -np.einsum("noy,no->ny", st["Oy"], mu)
        lam = np.linalg.solve(st["Ry"].transpose(0, 2, 1), rhs[:, :, None])[:, :, 0]
        W = np.asarray(self._W(st["y"], st["Q"], self.dat, mu.T, lam.T))
        W = W.reshape(ny + nq, ny + nq, N, order="F").transpose(2, 0, 1)
        Zm = np.concatenate([st["Y"], np.broadcast_to(np.eye(nq), (N, nq, nq))], axis=1)  # (N, ny+nq, nq)
        H = np.einsum("nai,nab,nbj->nij", Zm, W, Zm, optimize=True)
        H = 0.5 * (H + H.transpose(0, 2, 1))
        # full symmetric per-interval blocks: keep each (min, max) pair once (the upper triangle)
        qidx = self._q_index()
        a = np.repeat(qidx[:, :, None], nq, axis=2)
        c = np.repeat(qidx[:, None, :], nq, axis=1)
        wgt = np.where(a == c, 1.0, 0.5)  # both (a, c) and (c, a) land on one upper entry: halve off-diagonals
        vals = [(H * wgt).ravel()]
        for (b, idx, rows), (_, fh) in zip(self._rate_eval, [self._rate_fns]):
            m = (lam_g[rows] * b.g_coef).T  # (nr, n_inst)
            Hb = np.asarray(fh(self._rate_inputs(v, b, idx), b.data, m))
            nv = idx.shape[1]
            Hb = Hb.reshape(nv, nv, -1, order="F").transpose(2, 0, 1)
            sc = self.scale[idx]
            Hb = Hb * sc[:, :, None] * sc[:, None, :]
            ia = np.repeat(idx[:, :, None], nv, axis=2)
            ic = np.repeat(idx[:, None, :], nv, axis=1)
            vals.append((Hb * np.where(ia == ic, 1.0, 0.5)).ravel())
        vals.append(lam_f * 2 * self.qtq_v[self.qtq_up])
        return ca.DM(self.hess_sp, np.bincount(self.hess_pos, weights=np.concatenate(vals), minlength=self.hess_nnz))


class _Cb(ca.Callback):
    """A CasADi Function evaluated by Python (numpy); IPOPT calls it once per evaluation."""

    def __init__(self, name, ins, outs, fn):
        ca.Callback.__init__(self)
        self._ins, self._outs, self._fn = ins, outs, fn
        self.construct(name, {})

    def get_n_in(self):
        return len(self._ins)

    def get_n_out(self):
        return len(self._outs)

    def get_name_in(self, i):
        return self._ins[i][0]

    def get_name_out(self, i):
        return self._outs[i][0]

    def get_sparsity_in(self, i):
        return self._ins[i][1]

    def get_sparsity_out(self, i):
        return self._outs[i][1]

    def eval(self, arg):
        return self._fn(*[np.asarray(a) for a in arg])


class _NlpCb(_Cb):
    """The nlp Function (f, g), with a reverse derivative: IPOPT's interface builds nlp_grad from it."""

    def __init__(self, name, ins, outs, fn, adjoint):
        self._adjoint = adjoint
        self._rev = None
        super().__init__(name, ins, outs, fn)

    def has_reverse(self, nadj):
        return nadj == 1

    def get_reverse(self, nadj, name, inames, onames, opts):
        dense = ca.Sparsity.dense
        n_v, n_g = self._ins[0][1].size1(), self._outs[1][1].size1()
        ins = [(inames[0], dense(n_v)), (inames[1], ca.Sparsity(0, 0)), (inames[2], dense(1)), (inames[3], dense(n_g)),
               (inames[4], dense(1)), (inames[5], dense(n_g))]
        outs = [(onames[0], dense(n_v)), (onames[1], ca.Sparsity(0, 0))]
        self._rev = _Cb(name, ins, outs, lambda x, p, f, g, af, ag: [self._adjoint(x, af, ag), np.zeros((0, 0))])
        return self._rev


def callback_functions(cp: CondensedProblem):
    """The nlp Function and the grad_f / jac_g / hess_lag options for nlpsol, evaluated by ``cp``."""
    dense = ca.Sparsity.dense
    x_in = [("x", dense(cp.n_v)), ("p", ca.Sparsity(0, 0))]

    def vec(a):
        return np.asarray(a, float).reshape(-1)

    fns = {
        "nlp": _NlpCb("aerokit_cond_nlp", x_in, [("f", dense(1)), ("g", dense(cp.n_g))],
                      lambda x, p: [cp.f(vec(x)), cp.g(vec(x))],
                      lambda x, af, ag: (float(vec(af)[0]) * cp.grad_f(vec(x))
                                         + np.asarray(ca.mtimes(cp.jac_g(vec(x)).T, ca.DM(vec(ag)))).ravel())),
        "grad_f": _Cb("aerokit_cond_grad_f", x_in, [("f", dense(1)), ("grad_f_x", dense(cp.n_v))],
                      lambda x, p: [cp.f(vec(x)), cp.grad_f(vec(x))]),
        "jac_g": _Cb("aerokit_cond_jac_g", x_in, [("g", dense(cp.n_g)), ("jac_g_x", cp.jac_sp)],
                     lambda x, p: [cp.g(vec(x)), cp.jac_g(vec(x))]),
        "hess_lag": _Cb("aerokit_cond_hess", x_in + [("lam_f", dense(1)), ("lam_g", dense(cp.n_g))],
                        [("triu_hess_gamma_x_x", cp.hess_sp)],
                        lambda x, p, lf, lg: [cp.hess_lag(vec(x), float(vec(lf)[0]), vec(lg))]),
    }
    return fns


def main():
    import sys
    import time
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from _md import write_section

    from aerokit.core.config.load import load_config
    from aerokit.core.ocp.guess import initial_guess
    from aerokit.core.host.plugins import make_plugin_manager
    from aerokit.core.ocp.build import build_problem
    from aerokit.core.solve.ipopt import Solver

    root = Path(__file__).resolve().parents[2]
    config = sys.argv[1] if len(sys.argv) > 1 else str(root / "configs" / "quickstart.toml")
    ps = make_plugin_manager()
    cfg = load_config(config, ps.registry)
    prob = build_problem(cfg, ps)
    w0 = initial_guess(prob)
    rows = []
    # full transcription, through aerokit's own solver
    solver = Solver(prob, cfg.solver)
    t0 = time.perf_counter()
    w, _, _, rec, _ = solver.solve(stage="full", w0=w0, lbx=prob.lbx, ubx=prob.ubx, lbg=prob.lbg, ubg=prob.ubg)
    rows.append(("full (aerokit default)", prob.n_w, prob.n_g, rec.iterations, time.perf_counter() - t0,
                 rec.function_time, rec.objective, rec.return_status))
    # condensed
    t0 = time.perf_counter()
    cp = CondensedProblem(prob)
    build = time.perf_counter() - t0
    v0 = cp.from_full(w0)
    fns = callback_functions(cp)
    c = cfg.solver
    opts = {"ipopt": {"tol": c.tol, "constr_viol_tol": c.constr_viol_tol, "mu_strategy": c.mu_strategy,
                      "mu_init": c.mu_init, "print_level": 0, "sb": "yes", "linear_solver": c.linear_solver},
            "print_time": False, "calc_lam_p": False, "grad_f": fns["grad_f"], "jac_g": fns["jac_g"],
            "hess_lag": fns["hess_lag"]}
    nlp = ca.nlpsol("condensed", "ipopt", fns["nlp"], opts)
    t0 = time.perf_counter()
    sol = nlp(x0=v0, lbx=cp.lbx, ubx=cp.ubx, lbg=cp.lbg, ubg=cp.ubg)
    st = nlp.stats()
    fun = float(sum(v for k, v in st.items() if k.startswith("t_wall_") and k != "t_wall_total"))
    rows.append((f"condensed (Newton per interval; build {build:.1f} s)", cp.n_v, cp.n_g, st["iter_count"],
                 time.perf_counter() - t0, fun, float(sol["f"]), st["return_status"]))
    lines = ["## Transcription variants", "",
             f"Written by `python benchmarks/experiments/condensed.py` on `{Path(config).name}`, one run each, same "
             "initial guess and IPOPT options. 'Functions' is the time IPOPT spent in the NLP callbacks; the rest "
             "is linear algebra and IPOPT itself.", "",
             "| transcription | variables | constraints | iterations | IPOPT wall (s) | functions (s) | "
             "s / iteration | objective | status |", "|---|---|---|---|---|---|---|---|---|"]
    for name, nv, ng, it, wall, fun, obj, status in rows:
        lines.append(f"| {name} | {nv} | {ng} | {it} | {wall:.1f} | {fun:.1f} | {wall / max(it, 1):.3f} | "
                     f"{obj:.4f} | {status} |")
    write_section("transcription", lines)


if __name__ == "__main__":
    main()
