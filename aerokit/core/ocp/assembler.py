"""Compose the vehicle model and a track into the minimum-lap-time NLP (paper Section 5).

Distance s is the independent variable. The lap is split into N intervals (:mod:`.mesh`); in
each, states are collocated at ``degree`` Legendre points (:mod:`.transcription`, which owns the
collocation and continuity rows), controls vary linearly from the interval's mesh value U_k to
the next one U_k+1 (or, with ``grid.controls = "constant"``, stay at U_k), and the load-transfer
algebraics live at the collocation points. The lap is closed: the state at the end equals the
state at the start, and control rates wrap around.

Design parameters are NLP variables; a fixed one has equal lower and upper bounds (IPOPT treats
it as a parameter), so a sweep changes bounds, not the problem, and its bound multiplier is the
lap-time sensitivity. Every variable enters the NLP divided by its scale; every constraint is
divided by its own scale.

The problem is described as a :class:`~.structured.StructuredNLP`: the model's point function
at every collocation point, a rate-limit function at every mesh point, linear collocation and
continuity equations, and a quadratic regulariser. :func:`assemble` runs the steps below in
order, each a function: variable bounds, track edges, constraint rows, path-constraint routing
and bounds, the stage blocks, the linear rows and the regulariser. The assembler knows no
device, tyre, powertrain or track by name: only the model's variable declarations, its point
function and the track's numeric curvature and widths.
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
from .layout import Layout, VariableLayout
from .mesh import Mesh
from .model import PointFunction, VehicleModel, time_per_metre
from .pointdata import POINT_DATA, point_data
from .states import check_end_bounds, close_free_states, periodic_mask
from .relaxation import Relaxation, relaxations
from .structured import StageBlock, StructuredNLP, sparse_dm
from .transcription import Collocation, DirectCollocation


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
    mesh: Mesh  # the intervals (s_mesh, their lengths h_k)
    #: (len(POINT_DATA), d, N) the point function's data at the collocation points (zero road rows on a flat road)
    data_colloc: np.ndarray
    model: VehicleModel
    point: PointFunction
    collocation: Collocation
    rate_rows: dict[str, slice]  # constraint rows of each control's rate limit
    laptime_weights: np.ndarray  # (d, N) h_k * B_j: lap time = sum(weights * S_f)
    controls: str = "linear"  # control parametrisation inside an interval (GridConfig.controls)
    end_rows: dict = attrs.field(factory=dict)  # {state index: row} of the free states' end values
    relaxed: tuple[Relaxation, ...] = ()  # path constraints a cold start solves relaxed first

    def controls_at_colloc(self, u: np.ndarray) -> np.ndarray:
        """Controls (nu, N) at the mesh points -> (nu, N, d) at the collocation points."""
        d = self.collocation.degree
        if self.controls == "linear":
            tau = self.collocation.tau[None, None, :]
            return (1 - tau) * u[:, :, None] + tau * np.roll(u, -1, axis=1)[:, :, None]
        return np.repeat(u[:, :, None], d, axis=2)

    def next_mesh_states(self, parts: Mapping[str, np.ndarray]) -> np.ndarray:
        """(nx, N) the state each interval ends at by continuity: the next mesh state, and at the lap's
        end the first one, except for a free state, whose end is the last interval's polynomial."""
        nxt = np.roll(parts["x"], -1, axis=1)
        D = self.collocation.D
        for i in self.end_rows:
            nxt[i, -1] = D[0] * parts["x"][i, -1] + D[1:] @ parts["xc"][:, i, -1]
        return nxt

    @property
    def s_colloc(self) -> np.ndarray:
        """(d, N) the collocation distances."""
        return self.data_colloc[POINT_DATA.index("s")]

    @property
    def kappa_colloc(self) -> np.ndarray:
        """(d, N) the curvature at the collocation points."""
        return self.data_colloc[POINT_DATA.index("kappa")]

    def colloc_data(self) -> np.ndarray:
        """(len(POINT_DATA), N d) the point data at the collocation points, interval-major (k, j)."""
        return self.data_colloc.transpose(0, 2, 1).reshape(len(POINT_DATA), -1)

    @property
    def s_mesh(self) -> np.ndarray:
        """N + 1 mesh distances (last = lap length)."""
        return self.mesh.s

    @property
    def n_w(self) -> int:
        return self.layout.size

    @property
    def n_g(self) -> int:
        return self.lbg.size

    def set_rate_limit(self, lbg: np.ndarray, ubg: np.ndarray, name: str, rate: float | None) -> None:
        """Set, in place, the bounds of control ``name``'s rate-limit rows to +-``rate`` (unit/s)."""
        sl = self.rate_rows[name]
        spec = self.layout.variables.controls[self.layout.variables.index("u", name)]
        r = math.inf if rate is None else rate / spec.scale
        lbg[sl], ubg[sl] = -r, r

    def fix_parameters(self, lbx: np.ndarray, ubx: np.ndarray, values: Mapping[str, float]) -> None:
        """Fix, in place, the named design parameters at ``values`` (physical units)."""
        for key, val in values.items():
            j = self.layout.p(self.layout.variables.index("p", key))
            lbx[j] = ubx[j] = val / self.scale[j]

    def block_of_row(self, row: int) -> str:
        for name, start, count in self.g_blocks:
            if start <= row < start + count:
                return name
        return "?"


class _Rows:
    """Constraint rows handed out block by block, in order; each block's name, first row and count."""

    def __init__(self):
        self.blocks: list[tuple[str, int, int]] = []
        self.count = 0

    def add(self, name: str, count: int) -> int:
        self.blocks.append((name, self.count, count))
        self.count += count
        return self.count - count


@attrs.frozen(kw_only=True, eq=False)
class _PathRouting:
    """Where each path constraint is enforced: ``at`` (d, ng) the collocation points of an interval;
    ``mesh`` the constraints on the controls' mesh values U_k instead."""

    at: np.ndarray
    mesh: np.ndarray
    g: ca.SX  # the constraints, symbolic in (x, u, z, p, data) below
    u: ca.SX
    p: ca.SX


def variable_bounds(lay: Layout) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(scale, lower, upper) of every NLP variable, physical; a fixed design parameter's bounds
    are its value."""
    params = lay.variables.parameters
    scale = np.concatenate([np.tile(lay.block_values("scale"), lay.N), lay.variables.values("p", "scale")])
    lbx = np.concatenate([np.tile(lay.block_values("lower"), lay.N), [p.lower if p.optimise else p.value for p in params]])
    ubx = np.concatenate([np.tile(lay.block_values("upper"), lay.N), [p.upper if p.optimise else p.value for p in params]])
    return scale, lbx, ubx


def bound_track_edges(lbx: np.ndarray, ubx: np.ndarray, lay: Layout, mesh: Mesh, s_colloc: np.ndarray, track: Track,
                      vehicle) -> None:
    """Bound, in place, the lateral offset n at every mesh and collocation point by the allowed band."""
    i_n = lay.variables.index("x", "n")
    k_all = np.arange(lay.N)
    for j, s_row in enumerate([mesh.s[:lay.N]] + [s_colloc[m] for m in range(lay.d)]):
        left, right = allowed_band(track, vehicle, s_row)
        if np.any(left + right <= 0):
            bad = s_row[np.argmin(left + right)]
            raise ValueError(f"track {track.name} is narrower than the car plus margins near s = {bad:.0f} m")
        idx = lay.x(k_all, i_n) if j == 0 else lay.xc(j - 1, k_all, i_n)
        lbx[idx], ubx[idx] = -right, left


def route_path_constraints(point: PointFunction, lay: Layout, linear: bool) -> _PathRouting:
    """At which collocation points each path constraint is enforced: all of them; one (a guard,
    ``Constraint.points == "interval"``: the middle point; ``"first"``: the first; one that is the same at every point of
    an interval, depending on controls and parameters only with constant controls: the first); or
    none (a ``"mesh"`` constraint on the controls' mesh values U_k, in its own block)."""
    nx, nu, nz, n_par, d = lay.nx, lay.nu, lay.nz, lay.n_params, lay.d
    ng = len(point.constraints)
    x_s, u_s, z_s, p_s, d_s = (ca.SX.sym(n, k) for n, k in (("x", nx), ("u", nu), ("z", nz), ("p", n_par),
                                                              ("d", len(POINT_DATA))))
    g_s = point(x_s, u_s, z_s, p_s, d_s)[3]
    varying = np.array([linear or ca.depends_on(g_s[i], ca.vertcat(x_s, z_s, d_s)) for i in range(ng)], bool)
    at = np.zeros((d, ng), bool)
    for c, con in enumerate(point.constraints):
        if con.points == "mesh":
            if ca.depends_on(g_s[c], ca.vertcat(x_s, z_s, d_s)):
                raise ValueError(f"path constraint {con.name}: points = 'mesh' needs a constraint on controls "
                                 "and parameters alone (it depends on states, algebraics or the track)")
        elif con.points == "interval":
            at[d // 2, c] = True
        elif con.points == "first":
            at[0, c] = True
        else:
            at[:, c] = True if varying[c] else np.arange(d) == 0
    mesh = np.array([c for c, con in enumerate(point.constraints) if con.points == "mesh"], np.int64)
    return _PathRouting(at=at, mesh=mesh, g=g_s, u=u_s, p=p_s)


def path_rows(routing: _PathRouting, first: int, N: int) -> np.ndarray:
    """(d, N, ng): the row of each path-constraint instance (-1: not enforced there), numbered
    from ``first`` j-major, then interval, then constraint."""
    d, ng = routing.at.shape
    out = np.full((d, N, ng), -1, dtype=np.int64)
    count = first
    for j in range(d):
        cols = np.nonzero(routing.at[j])[0]
        out[j][:, cols] = count + np.arange(N * cols.size).reshape(N, cols.size)
        count += N * cols.size
    return out


def mesh_rows(routing: _PathRouting, first: int, N: int) -> np.ndarray:
    """(N, n_mesh): the rows of the mesh-value constraints, interval-major."""
    return first + np.arange(N)[:, None] * routing.mesh.size + np.arange(routing.mesh.size)[None, :]


def constraint_bounds(n_g: int, point: PointFunction, routing: _PathRouting, p_rows: np.ndarray, m_rows: np.ndarray,
                      controls: tuple, rated: list[int], first_rate: int, N: int) -> tuple[np.ndarray, np.ndarray, dict]:
    """(lbg, ubg, rate_rows): scaled bounds of every row (0 for the equalities), and the rows of
    each rate-limited control."""
    lbg = np.zeros(n_g)
    ubg = np.zeros(n_g)
    if point.constraints:
        clo = np.array([c.lower / c.scale for c in point.constraints])
        chi = np.array([c.upper / c.scale for c in point.constraints])
        for j in range(routing.at.shape[0]):
            for c in np.nonzero(routing.at[j])[0]:
                lbg[p_rows[j, :, c]] = clo[c]
                ubg[p_rows[j, :, c]] = chi[c]
        lbg[m_rows] = clo[routing.mesh][None, :]
        ubg[m_rows] = chi[routing.mesh][None, :]
    rate_rows = {}
    for m, i in enumerate(rated):
        c = controls[i]
        sl = slice(first_rate + m * N, first_rate + (m + 1) * N)
        rate_rows[c.name] = sl
        lbg[sl], ubg[sl] = -c.rate_limit / c.scale, c.rate_limit / c.scale
    return lbg, ubg, rate_rows


def point_block(point: PointFunction, lay: Layout, transcription: DirectCollocation, data_colloc: np.ndarray,
                linear: bool, first: Mapping[str, int], p_rows: np.ndarray) -> StageBlock:
    """The model at every collocation point: its derivative feeds the collocation rows, S_f the lap
    time, the load-transfer residuals and the routed path constraints their rows.

    A data row that is zero at every point (the road's on a flat track) enters the stage function
    as the constant 0, so that its terms vanish from the expressions: on a flat road the NLP is the
    planar one, term for term."""
    col = transcription.collocation
    nx, nu, nz, n_par, d, N = lay.nx, lay.nu, lay.nz, lay.n_params, lay.d, lay.N
    ng = len(point.constraints)
    x_sym = ca.SX.sym("x", nx)
    u_sym = ca.SX.sym("u", nu)
    z_sym = ca.SX.sym("z", nz)
    p_sym = ca.SX.sym("p", n_par)
    jj, kk = np.meshgrid(np.arange(d), np.arange(N), indexing="ij")
    jj, kk = jj.ravel(), kk.ravel()  # instance order: j-major
    u_cols = [lay.u(kk[:, None], np.arange(nu)[None, :])]
    rows = data_colloc.reshape(len(POINT_DATA), d * N)
    varying = [i for i in range(len(POINT_DATA)) if np.any(rows[i] != 0.0)]
    # the stage's data: the varying rows, with tau (linear controls) after distance and curvature
    point_data_rows = [rows[i] for i in varying]
    n_lead = sum(1 for i in varying if i < 2)
    tau_rows = [col.tau[jj]] if linear else []
    stage_rows = point_data_rows[:n_lead] + tau_rows + point_data_rows[n_lead:]
    dat = ca.SX.sym("data", len(stage_rows))
    at_rows = [i if i < n_lead else i + len(tau_rows) for i in range(len(varying))]
    data_in = [ca.SX(0)] * len(POINT_DATA)
    for i, row in zip(varying, at_rows):
        data_in[i] = dat[row]
    if linear:  # u = (1 - tau_j) U_k + tau_j U_k+1 at collocation point j
        u_next = ca.SX.sym("u_next", nu)
        tau = dat[n_lead]
        u_at = (1 - tau) * u_sym + tau * u_next
        u_in = ca.vertcat(u_sym, u_next)
        u_cols.append(lay.u(((kk + 1) % N)[:, None], np.arange(nu)[None, :]))
    else:
        u_at, u_in = u_sym, u_sym
    dxds, sf, alg, gpath, _ = point(x_sym, u_at, z_sym, p_sym, ca.vertcat(*data_in))
    pfn = ca.Function("point", [ca.vertcat(x_sym, u_in, z_sym, p_sym), dat], [ca.vertcat(dxds, sf, alg, gpath)])
    n_o = nx + 1 + nz + ng
    idx = np.concatenate([
        lay.xc(jj[:, None], kk[:, None], np.arange(nx)[None, :]),
        *u_cols,
        lay.z(jj[:, None], kk[:, None], np.arange(nz)[None, :]),
        np.broadcast_to(lay.p(np.arange(n_par))[None, :], (d * N, n_par)),
    ], axis=1)
    inst = (jj * N + kk)[:, None]
    g_rows = np.concatenate([transcription.collocation_rows(first["collocation"], jj, kk), np.full((d * N, 1), -1),
                             first["load_transfer"] + inst * nz + np.arange(nz)[None, :],
                             p_rows[jj, kk, :]], axis=1)
    g_coef = np.concatenate([transcription.dynamics_coefficients(kk, lay.variables.values("x", "scale")),
                             np.zeros((d * N, 1)), np.ones((d * N, nz + ng))], axis=1)
    f_coef = np.zeros((d * N, n_o))
    f_coef[:, nx] = transcription.quadrature_weights().ravel()
    return StageBlock(name="point", fn=pfn, index=idx, data=np.vstack(stage_rows), g_rows=g_rows, g_coef=g_coef,
                      f_coef=f_coef)


def mesh_path_block(routing: _PathRouting, lay: Layout, m_rows: np.ndarray) -> StageBlock:
    """The constraints on the controls' mesh values U_k (and the parameters), once per interval."""
    N, nu, n_par = lay.N, lay.nu, lay.n_params
    k_all = np.arange(N)
    mfn = ca.Function("mesh_path", [ca.vertcat(routing.u, routing.p), ca.SX.sym("none", 1)],
                      [routing.g[routing.mesh.tolist()]])
    midx = np.concatenate([lay.u(k_all[:, None], np.arange(nu)[None, :]),
                           np.broadcast_to(lay.p(np.arange(n_par))[None, :], (N, n_par))], axis=1)
    return StageBlock(name="mesh_path", fn=mfn, index=midx, data=np.zeros((1, N)), g_rows=m_rows,
                      g_coef=np.ones((N, routing.mesh.size)), f_coef=np.zeros((N, routing.mesh.size)))


def _rate_function(variables: VariableLayout, rated: list[int]) -> ca.Function:
    """du/dt of each rate-limited control between consecutive intervals, divided by its scale.

    dt = h * S_f at the mesh point separating the two intervals: |u_{k+1} - u_k| <= R dt.
    """
    nr = len(rated)
    v = ca.SX.sym("v", 4 + 2 * nr)  # vx, vy, eps, n at the mesh point; u_k; u_{k+1}
    data = ca.SX.sym("d", 2)  # kappa at the mesh point, h
    vx, vy, eps, n = v[0], v[1], v[2], v[3]
    dt = time_per_metre(vx, vy, eps, n, data[0], length=data[1])  # h * S_f, Eq. (1)
    scales = [variables.controls[i].scale for i in rated]
    rates = [(v[4 + nr + m] - v[4 + m]) / dt / scales[m] for m in range(nr)]
    return ca.Function("rate", [v, data], [ca.vertcat(*rates)])


def rate_block(lay: Layout, mesh: Mesh, kappa_mesh: np.ndarray, rated: list[int], first: int,
               linear: bool = True) -> StageBlock:
    """The rate limits of the rated controls at every mesh point (between interval k and k+1).
    The distance between U_k and U_k+1 is h_k for linear controls (values at the mesh points)
    and (h_k + h_k+1) / 2 for constant ones (each standing for its interval); the same h on a
    uniform mesh."""
    N, nr = lay.N, len(rated)
    k_all = np.arange(N)
    knext = (k_all + 1) % N
    at = lay.variables.indices("x", ("vx", "vy", "eps", "n"))
    ridx = np.concatenate([lay.x(knext[:, None], np.array(at)[None, :]),
                           lay.u(k_all[:, None], np.array(rated)[None, :]),
                           lay.u(knext[:, None], np.array(rated)[None, :])], axis=1)
    rrows = first + np.arange(nr)[None, :] * N + k_all[:, None]
    return StageBlock(name="rate", fn=_rate_function(lay.variables, rated), index=ridx,
                      data=np.vstack([np.roll(kappa_mesh, -1), mesh.sample_distances(linear)]), g_rows=rrows,
                      g_coef=np.ones((N, nr)), f_coef=np.zeros((N, nr)))


def regulariser(lay: Layout, mesh: Mesh, col: Collocation, scale: np.ndarray, reference_step: float,
                linear: bool = True) -> ca.DM:
    """Q of the quadratic regulariser |Q w|^2 (Eq. 43): sum_k (r_m d^m y / ds^m)^2 over the controls
    and algebraics, periodic finite differences per metre; each term weighted by h_k / reference
    step, so the printed sum holds at the reference step and the same integral on any grid
    (:meth:`Mesh.difference_rows`). Linear controls are samples at the mesh
    points; constant controls and the algebraics' interval means stand for their intervals."""
    N, d = lay.N, lay.d
    k_all = np.arange(N)
    qrows, qcols, qvals = [], [], []
    qn = 0
    series = [(c, linear, [(lay.u(k_all, i), np.ones(N))]) for i, c in enumerate(lay.variables.controls)]
    series += [(a, False, [(lay.z(j, k_all, i), np.full(N, col.B[j])) for j in range(d)])
               for i, a in enumerate(lay.variables.algebraics)]
    for spec, at_points, terms in series:
        for m, wgt in enumerate(spec.regularisation):
            if wgt == 0:
                continue
            rows_m = mesh.difference_rows(at_points, m, reference_step, weight=wgt, unit=spec.reg_unit)
            for shift, coef in rows_m:
                for cols_k, w_k in terms:
                    src = np.roll(cols_k, -shift)
                    qrows.append(qn + k_all); qcols.append(src)
                    qvals.append(coef * np.roll(w_k, -shift) * scale[src])
            qn += N
    return (sparse_dm(qn, lay.size, np.concatenate(qrows), np.concatenate(qcols), np.concatenate(qvals))
            if qn else ca.DM(0, lay.size))


def assemble(model: VehicleModel, track: Track, grid: GridConfig, mesh: Mesh | None = None) -> NLPProblem:
    """Build the NLP of the minimum-lap-time problem for ``model`` on ``track``, on ``mesh`` (by
    default the uniform one of ``grid.step``)."""
    col = Collocation.create(grid.degree, grid.scheme)
    if mesh is None:
        mesh = Mesh.uniform_step(track.length, grid.step)
    elif abs(mesh.length - track.length) > 1e-6 * track.length:
        raise ValueError(f"the mesh ends at {mesh.length:.3f} m, the track {track.name} at {track.length:.3f} m")
    lay = Layout(N=mesh.N, d=col.degree, variables=model.variables)
    check_end_bounds(model, track.length)
    transcription = DirectCollocation(col, mesh, lay, periodic_mask(model))
    linear = grid.controls == "linear"
    N = lay.N
    data_col = point_data(track, mesh.points(col.tau))  # (rows, d, N)
    s_col = data_col[POINT_DATA.index("s")]
    point = model.point_function()
    kap_mesh = track.curvature(mesh.s[:N])

    scale, lbx, ubx = variable_bounds(lay)
    bound_track_edges(lbx, ubx, lay, mesh, s_col, track, model.vehicle)

    rows = _Rows()
    first = {name: rows.add(name, count) for name, count in transcription.row_counts().items()}
    first["load_transfer"] = rows.add("load_transfer", lay.d * N * lay.nz)
    routing = route_path_constraints(point, lay, linear)
    first["path"] = rows.add("path", int(routing.at.sum()) * N)
    first["mesh_path"] = rows.add("mesh_path", N * routing.mesh.size)
    rated = [i for i, c in enumerate(lay.variables.controls) if c.rate_limit is not None]
    first["rate_limits"] = rows.add("rate_limits", N * len(rated))
    p_rows = path_rows(routing, first["path"], N)
    m_rows = mesh_rows(routing, first["mesh_path"], N)
    lbg, ubg, rate_rows = constraint_bounds(rows.count, point, routing, p_rows, m_rows, lay.variables.controls,
                                            rated, first["rate_limits"], N)
    end_rows = transcription.end_rows(first)
    close_free_states(lbx, ubx, lbg, ubg, lay, model, end_rows, scale)

    stage_blocks = [point_block(point, lay, transcription, data_col, linear, first, p_rows)]
    if routing.mesh.size:
        stage_blocks.append(mesh_path_block(routing, lay, m_rows))
    if rated:
        stage_blocks.append(rate_block(lay, mesh, kap_mesh, rated, first["rate_limits"], linear))
    A = sparse_dm(rows.count, lay.size, *transcription.linear_rows(first))
    Q = regulariser(lay, mesh, col, scale, grid.reg_reference_step, linear)

    snlp = StructuredNLP(n_w=lay.size, n_g=rows.count, scale=scale, blocks=tuple(stage_blocks), linear=A, quadratic=Q)
    return NLPProblem(
        structured=snlp, track=track, layout=lay, scale=scale, lbx=lbx / scale, ubx=ubx / scale, lbg=lbg, ubg=ubg,
        g_blocks=tuple(rows.blocks), mesh=mesh, data_colloc=data_col, model=model, point=point,
        collocation=col, rate_rows=rate_rows, laptime_weights=transcription.quadrature_weights(),
        controls=grid.controls, end_rows=end_rows,
        relaxed=relaxations(point.constraints, routing.at, routing.mesh, p_rows, m_rows))
