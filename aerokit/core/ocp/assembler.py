"""Compose the vehicle model and a track into the minimum-lap-time NLP (paper Section 5).

Distance s is the independent variable. The lap is split into N equal intervals of length h;
in each, states are collocated at ``degree`` Legendre points (:mod:`.transcription`), controls
vary linearly from the interval's mesh value U_k to the next one U_k+1 (or, with
``grid.controls = "constant"``, stay at U_k), and the load-transfer algebraics live at the
collocation points. The lap is
closed: the state at the end equals the state at the start, and control rates wrap around.

Design parameters are NLP variables; a fixed one has equal lower and upper bounds (IPOPT treats
it as a parameter), so a sweep changes bounds, not the problem, and its bound multiplier is the
lap-time sensitivity. Every variable enters the NLP divided by its scale; every constraint is
divided by its own scale.

The problem is described as a :class:`~.structured.StructuredNLP`: the model's point function
at every collocation point, a rate-limit function at every mesh point, linear collocation and
continuity equations, and a quadratic regulariser. The assembler knows no device, tyre,
powertrain or track by name: only the model's variable declarations, its point function and
the track's numeric curvature and widths.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import attrs
import casadi as ca
import numpy as np

from ..config.schema import GridConfig
from ..contract.interfaces import Track
from .band import allowed_band
from .model import PointFunction, VehicleModel
from .structured import StageBlock, StructuredNLP, sparse_dm
from .transcription import Collocation


@attrs.frozen(kw_only=True, eq=False)
class Layout:
    """Where each variable sits in the NLP decision vector (numpy helpers for packing and unpacking).

    Interval k holds [X_k (nx), Xc_{1..d} (d*nx), Z_{1..d} (d*nz), U_k (nu)]; parameters follow.
    """

    N: int
    nx: int
    nu: int
    nz: int
    d: int
    n_params: int

    @property
    def block(self) -> int:
        return self.nx * (1 + self.d) + self.nz * self.d + self.nu

    @property
    def size(self) -> int:
        return self.N * self.block + self.n_params

    def x(self, k, i):
        return k * self.block + i

    def xc(self, j, k, i):
        return k * self.block + self.nx * (1 + j) + i

    def z(self, j, k, i):
        return k * self.block + self.nx * (1 + self.d) + self.nz * j + i

    def u(self, k, i):
        return k * self.block + self.nx * (1 + self.d) + self.nz * self.d + i

    def p(self, i):
        return self.N * self.block + i

    def unpack(self, w: np.ndarray) -> dict[str, np.ndarray]:
        """Split a (physical) decision vector into x (nx,N), xc (d,nx,N), z (d,nz,N), u (nu,N), p."""
        w = np.asarray(w, float).reshape(-1)
        blk = w[: self.N * self.block].reshape(self.N, self.block).T
        a, b, c = self.nx, self.nx * (1 + self.d), self.nx * (1 + self.d) + self.nz * self.d
        return {"x": blk[:a], "xc": blk[a:b].reshape(self.d, self.nx, self.N),
                "z": blk[b:c].reshape(self.d, self.nz, self.N), "u": blk[c: c + self.nu],
                "p": w[self.N * self.block:]}

    def pack(self, x: np.ndarray, xc: np.ndarray, z: np.ndarray, u: np.ndarray, p: np.ndarray) -> np.ndarray:
        blk = np.concatenate([x, xc.reshape(self.d * self.nx, self.N), z.reshape(self.d * self.nz, self.N), u])
        return np.concatenate([blk.T.reshape(-1), np.asarray(p, float).reshape(-1)])


@attrs.frozen(kw_only=True, eq=False)
class NLPProblem:
    """Everything needed to solve (and re-solve) the transcribed problem."""

    structured: StructuredNLP
    track: Track
    layout: Layout
    scale: np.ndarray  # physical = scaled * scale
    lbx: np.ndarray  # scaled bounds
    ubx: np.ndarray
    lbg: np.ndarray  # scaled constraint bounds
    ubg: np.ndarray
    g_blocks: tuple[tuple[str, int, int], ...]  # (name, first row, row count)
    s_mesh: np.ndarray  # N + 1 mesh distances (last = lap length)
    s_colloc: np.ndarray  # (d, N) collocation distances
    kappa_colloc: np.ndarray
    model: VehicleModel
    point: PointFunction
    collocation: Collocation
    h: float
    rate_rows: dict[str, slice]  # constraint rows of each control's rate limit
    laptime_weights: np.ndarray  # (d, N) h * B_j: lap time = sum(weights * S_f)
    controls: str = "linear"  # control parametrisation inside an interval (GridConfig.controls)

    def controls_at_colloc(self, u: np.ndarray) -> np.ndarray:
        """Controls (nu, N) at the mesh points -> (nu, N, d) at the collocation points."""
        d = self.collocation.degree
        if self.controls == "linear":
            tau = self.collocation.tau[None, None, :]
            return (1 - tau) * u[:, :, None] + tau * np.roll(u, -1, axis=1)[:, :, None]
        return np.repeat(u[:, :, None], d, axis=2)

    @property
    def n_w(self) -> int:
        return self.layout.size

    @property
    def n_g(self) -> int:
        return self.lbg.size

    def set_rate_limit(self, lbg: np.ndarray, ubg: np.ndarray, name: str, rate: float | None) -> None:
        """Set, in place, the bounds of control ``name``'s rate-limit rows to +-``rate`` (unit/s)."""
        sl = self.rate_rows[name]
        spec = next(c for c in self.model.controls if c.name == name)
        r = math.inf if rate is None else rate / spec.scale
        lbg[sl], ubg[sl] = -r, r

    def fix_parameters(self, lbx: np.ndarray, ubx: np.ndarray, values: Mapping[str, float]) -> None:
        """Fix, in place, the named design parameters at ``values`` (physical units)."""
        names = [p.name for p in self.model.parameters]
        for key, val in values.items():
            i = names.index(key)
            j = self.layout.p(i)
            lbx[j] = ubx[j] = val / self.scale[j]

    def block_of_row(self, row: int) -> str:
        for name, start, count in self.g_blocks:
            if start <= row < start + count:
                return name
        return "?"


def _rate_function(model: VehicleModel, rated: list[int]) -> ca.Function:
    """du/dt of each rate-limited control between consecutive intervals, divided by its scale.

    dt = h * S_f at the mesh point separating the two intervals: |u_{k+1} - u_k| <= R dt.
    """
    nr = len(rated)
    v = ca.SX.sym("v", 4 + 2 * nr)  # vx, vy, eps, n at the mesh point; u_k; u_{k+1}
    data = ca.SX.sym("d", 2)  # kappa at the mesh point, h
    vx, vy, eps, n = v[0], v[1], v[2], v[3]
    dt = data[1] * (1 - n * data[0]) / (vx * ca.cos(eps) - vy * ca.sin(eps))  # h * S_f, Eq. (1)
    scales = [model.controls[i].scale for i in rated]
    rates = [(v[4 + nr + m] - v[4 + m]) / dt / scales[m] for m in range(nr)]
    return ca.Function("rate", [v, data], [ca.vertcat(*rates)])


def assemble(model: VehicleModel, track: Track, grid: GridConfig) -> NLPProblem:
    """Build the NLP of the minimum-lap-time problem for ``model`` on ``track``."""
    col = Collocation.create(grid.degree, grid.scheme)
    N = max(int(round(track.length / grid.step)), 4)
    h = track.length / N
    d = col.degree
    point = model.point_function()
    nx, nu, nz, n_par = len(model.states), len(model.controls), len(model.algebraics), len(model.parameters)
    lay = Layout(N=N, nx=nx, nu=nu, nz=nz, d=d, n_params=n_par)
    state_names = [v.name for v in model.states]
    i_vx, i_vy, i_n, i_eps = (state_names.index(k) for k in ("vx", "vy", "n", "eps"))

    s_mesh = np.arange(N + 1) * h
    s_col = (np.arange(N)[None, :] + col.tau[:, None]) * h  # (d, N)
    kap_col = track.curvature(s_col)
    kap_mesh = track.curvature(s_mesh[:N])

    # --- scales and bounds ----------------------------------------------------------------------
    def arr(specs, attr):
        return np.array([getattr(v, attr) for v in specs], float)

    blk_scale = np.concatenate([arr(model.states, "scale"), np.tile(arr(model.states, "scale"), d),
                                np.tile(arr(model.algebraics, "scale"), d), arr(model.controls, "scale")])
    scale = np.concatenate([np.tile(blk_scale, N), arr(model.parameters, "scale")])
    lo_blk = np.concatenate([arr(model.states, "lower"), np.tile(arr(model.states, "lower"), d),
                             np.tile(arr(model.algebraics, "lower"), d), arr(model.controls, "lower")])
    hi_blk = np.concatenate([arr(model.states, "upper"), np.tile(arr(model.states, "upper"), d),
                             np.tile(arr(model.algebraics, "upper"), d), arr(model.controls, "upper")])
    lbx = np.concatenate([np.tile(lo_blk, N), [p.lower if p.optimise else p.value for p in model.parameters]])
    ubx = np.concatenate([np.tile(hi_blk, N), [p.upper if p.optimise else p.value for p in model.parameters]])
    # track edges: the car's centre stays half its width (plus a margin) inside each edge
    k_all = np.arange(N)
    for j, s_row in enumerate([s_mesh[:N]] + [s_col[m] for m in range(d)]):
        left, right = allowed_band(track, model.vehicle, s_row)
        if np.any(left + right <= 0):
            bad = s_row[np.argmin(left + right)]
            raise ValueError(f"track {track.name} is narrower than the car plus margins near s = {bad:.0f} m")
        idx = lay.x(k_all, i_n) if j == 0 else lay.xc(j - 1, k_all, i_n)
        lbx[idx], ubx[idx] = -right, left

    # --- constraint rows ---------------------------------------------------------------------------
    ng = len(point.constraints)
    blocks: list[tuple[str, int, int]] = []
    row = 0

    def add_rows(name, count):
        nonlocal row
        blocks.append((name, row, count))
        row += count
        return row - count

    r_coll = add_rows("collocation", d * N * nx)  # row r_coll + (j*N + k)*nx + i
    r_cont = add_rows("continuity", N * nx)  # row r_cont + k*nx + i
    r_alg = add_rows("load_transfer", d * N * nz)
    # a path constraint that depends only on controls and parameters (e.g. Te * Tb) is the same at
    # every collocation point of an interval: enforce it once per interval, not d times
    x_s, u_s, z_s, p_s, d_s = (ca.SX.sym(n, k) for n, k in (("x", nx), ("u", nu), ("z", nz), ("p", n_par), ("d", 2)))
    g_s = point.function(x_s, u_s, z_s, p_s, d_s[0], d_s[1])[3]
    linear = grid.controls == "linear"
    if grid.controls not in ("constant", "linear"):
        raise ValueError(f"grid.controls must be 'constant' or 'linear' (got {grid.controls!r})")
    varying = np.array([linear or ca.depends_on(g_s[i], ca.vertcat(x_s, z_s, d_s)) for i in range(ng)], bool)
    # the collocation points at which each constraint is enforced (d, ng): all of them; one (a guard,
    # Constraint.points == "interval": the middle point; one that is the same at every point: the
    # first); or none (a "mesh" constraint on the controls' mesh values U_k, in its own block below)
    routed_path = np.zeros((d, ng), bool)
    for c, con in enumerate(point.constraints):
        if con.points == "mesh":
            if ca.depends_on(g_s[c], ca.vertcat(x_s, z_s, d_s)):
                raise ValueError(f"path constraint {con.name}: points = 'mesh' needs a constraint on controls "
                                 "and parameters alone (it depends on states, algebraics or the track)")
        elif con.points == "interval":
            routed_path[d // 2, c] = True
        else:
            routed_path[:, c] = True if varying[c] else np.arange(d) == 0
    n_path = int(routed_path.sum()) * N
    r_path = add_rows("path", n_path)
    mesh_cons = np.array([c for c, con in enumerate(point.constraints) if con.points == "mesh"], np.int64)
    r_mesh = add_rows("mesh_path", N * mesh_cons.size)  # row r_mesh + k * n_mesh + m
    rated = [i for i, c in enumerate(model.controls) if c.rate_limit is not None]
    r_rate = add_rows("rate_limits", N * len(rated))  # row r_rate + m*N + k
    n_g = row
    lbg = np.zeros(n_g)
    ubg = np.zeros(n_g)
    # path rows, instance by instance (j-major, then interval, then constraint), only where routed
    path_rows = np.full((d, N, ng), -1, dtype=np.int64)
    count = r_path
    for j in range(d):
        cols = np.nonzero(routed_path[j])[0]
        block = count + np.arange(N * cols.size).reshape(N, cols.size)
        path_rows[j][:, cols] = block
        count += N * cols.size
    if ng:
        clo = np.array([c.lower / c.scale for c in point.constraints])
        chi = np.array([c.upper / c.scale for c in point.constraints])
        for j in range(d):
            for c in np.nonzero(routed_path[j])[0]:
                lbg[path_rows[j, :, c]] = clo[c]
                ubg[path_rows[j, :, c]] = chi[c]
        mesh_rows = r_mesh + np.arange(N)[:, None] * mesh_cons.size + np.arange(mesh_cons.size)[None, :]
        lbg[mesh_rows] = clo[mesh_cons][None, :]
        ubg[mesh_rows] = chi[mesh_cons][None, :]
    rate_rows = {}
    for m, i in enumerate(rated):
        c = model.controls[i]
        sl = slice(r_rate + m * N, r_rate + (m + 1) * N)
        rate_rows[c.name] = sl
        lbg[sl], ubg[sl] = -c.rate_limit / c.scale, c.rate_limit / c.scale

    # --- point block: the model at every collocation point ---------------------------------------
    x_sym = ca.SX.sym("x", nx)
    u_sym = ca.SX.sym("u", nu)
    z_sym = ca.SX.sym("z", nz)
    p_sym = ca.SX.sym("p", n_par)
    jj, kk = np.meshgrid(np.arange(d), np.arange(N), indexing="ij")
    jj, kk = jj.ravel(), kk.ravel()  # instance order: j-major
    u_cols = [lay.u(kk[:, None], np.arange(nu)[None, :])]
    point_data = [s_col.ravel(), kap_col.ravel()]
    if linear:  # u = (1 - tau_j) U_k + tau_j U_k+1 at collocation point j
        u_next = ca.SX.sym("u_next", nu)
        dat = ca.SX.sym("data", 3)
        u_at = (1 - dat[2]) * u_sym + dat[2] * u_next
        u_in = ca.vertcat(u_sym, u_next)
        u_cols.append(lay.u(((kk + 1) % N)[:, None], np.arange(nu)[None, :]))
        point_data.append(col.tau[jj])
    else:
        dat = ca.SX.sym("data", 2)
        u_at, u_in = u_sym, u_sym
    dxds, sf, alg, gpath, _ = point.function(x_sym, u_at, z_sym, p_sym, dat[0], dat[1])
    pfn = ca.Function("point", [ca.vertcat(x_sym, u_in, z_sym, p_sym), dat], [ca.vertcat(dxds, sf, alg, gpath)])
    n_o = nx + 1 + nz + ng
    idx = np.concatenate([
        lay.xc(jj[:, None], kk[:, None], np.arange(nx)[None, :]),
        *u_cols,
        lay.z(jj[:, None], kk[:, None], np.arange(nz)[None, :]),
        np.broadcast_to(lay.p(np.arange(n_par))[None, :], (d * N, n_par)),
    ], axis=1)
    xs = arr(model.states, "scale")
    inst = (jj * N + kk)[:, None]
    g_rows = np.concatenate([r_coll + inst * nx + np.arange(nx)[None, :], np.full((d * N, 1), -1),
                             r_alg + inst * nz + np.arange(nz)[None, :],
                             path_rows[jj, kk, :]], axis=1)
    g_coef = np.concatenate([np.broadcast_to(h / xs, (d * N, nx)), np.zeros((d * N, 1)),
                             np.ones((d * N, nz + ng))], axis=1)
    lap_w = h * col.B[:, None] * np.ones((1, N))  # (d, N)
    f_coef = np.zeros((d * N, n_o))
    f_coef[:, nx] = lap_w.ravel()
    point_block = StageBlock(name="point", fn=pfn, index=idx, data=np.vstack(point_data),
                             g_rows=g_rows, g_coef=g_coef, f_coef=f_coef)
    stage_blocks = [point_block]

    # --- mesh-value block: constraints on the controls' mesh values U_k (and the parameters) ----------
    if mesh_cons.size:
        mfn = ca.Function("mesh_path", [ca.vertcat(u_s, p_s), ca.SX.sym("none", 1)], [g_s[mesh_cons.tolist()]])
        midx = np.concatenate([lay.u(k_all[:, None], np.arange(nu)[None, :]),
                               np.broadcast_to(lay.p(np.arange(n_par))[None, :], (N, n_par))], axis=1)
        stage_blocks.append(StageBlock(name="mesh_path", fn=mfn, index=midx, data=np.zeros((1, N)), g_rows=mesh_rows,
                                       g_coef=np.ones((N, mesh_cons.size)), f_coef=np.zeros((N, mesh_cons.size))))

    # --- rate-limit block at every mesh point -------------------------------------------------------
    if rated:
        nr = len(rated)
        knext = (k_all + 1) % N
        ridx = np.concatenate([lay.x(knext[:, None], np.array([i_vx, i_vy, i_eps, i_n])[None, :]),
                               lay.u(k_all[:, None], np.array(rated)[None, :]),
                               lay.u(knext[:, None], np.array(rated)[None, :])], axis=1)
        rrows = r_rate + np.arange(nr)[None, :] * N + k_all[:, None]
        stage_blocks.append(StageBlock(
            name="rate", fn=_rate_function(model, rated), index=ridx,
            data=np.vstack([np.roll(kap_mesh, -1), np.full(N, h)]), g_rows=rrows,
            g_coef=np.ones((N, nr)), f_coef=np.zeros((N, nr))))

    # --- linear rows: collocation polynomials and periodic continuity --------------------------------
    rows, cols, vals = [], [], []
    ii = np.arange(nx)
    for j in range(d):
        for kidx in range(N):
            base = r_coll + (j * N + kidx) * nx + ii
            rows.append(base); cols.append(lay.x(kidx, ii)); vals.append(np.full(nx, -col.C[0, j]))
            for r in range(d):
                rows.append(base); cols.append(lay.xc(r, kidx, ii)); vals.append(np.full(nx, -col.C[r + 1, j]))
    for kidx in range(N):
        base = r_cont + kidx * nx + ii
        rows.append(base); cols.append(lay.x((kidx + 1) % N, ii)); vals.append(np.ones(nx))
        rows.append(base); cols.append(lay.x(kidx, ii)); vals.append(np.full(nx, -col.D[0]))
        for r in range(d):
            rows.append(base); cols.append(lay.xc(r, kidx, ii)); vals.append(np.full(nx, -col.D[r + 1]))
    A = sparse_dm(n_g, lay.size, np.concatenate(rows), np.concatenate(cols), np.concatenate(vals))

    # --- regularisation (Eq. 43): sum_k (r_m d^m y / ds^m)^2, periodic finite differences per metre --
    # each term weighted by h / h_ref: the printed sum at the reference step, the same integral on any grid
    ref = grid.reg_reference_step
    qrows, qcols, qvals = [], [], []
    qn = 0
    series = [(c, [(lay.u(k_all, i), np.ones(N))]) for i, c in enumerate(model.controls)]
    series += [(a, [(lay.z(j, k_all, i), np.full(N, col.B[j])) for j in range(d)])
               for i, a in enumerate(model.algebraics)]
    for spec, terms in series:
        weights = spec.regularisation
        for m, wgt in enumerate(weights):
            if wgt == 0:
                continue
            stencil = {0: [(0, 1.0)], 1: [(1, 1.0), (0, -1.0)], 2: [(1, 1.0), (0, -2.0), (-1, 1.0)]}[m]
            factor = (math.sqrt(h / ref) if ref > 0 else 1.0) * wgt / h ** m / spec.reg_unit
            for shift, sc in stencil:
                for cols_k, w_k in terms:
                    src = np.roll(cols_k, -shift)
                    qrows.append(qn + k_all); qcols.append(src)
                    qvals.append(factor * sc * np.roll(w_k, -shift) * scale[src])
            qn += N
    Q = (sparse_dm(qn, lay.size, np.concatenate(qrows), np.concatenate(qcols), np.concatenate(qvals))
         if qn else ca.DM(0, lay.size))

    snlp = StructuredNLP(n_w=lay.size, n_g=n_g, scale=scale, blocks=tuple(stage_blocks), linear=A, quadratic=Q)
    return NLPProblem(
        structured=snlp, track=track, layout=lay, scale=scale, lbx=lbx / scale, ubx=ubx / scale, lbg=lbg, ubg=ubg,
        g_blocks=tuple(blocks), s_mesh=s_mesh, s_colloc=s_col, kappa_colloc=kap_col, model=model, point=point,
        collocation=col, h=h, rate_rows=rate_rows, laptime_weights=lap_w, controls=grid.controls)
