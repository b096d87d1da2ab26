"""Initial guess: a quasi-steady speed profile on the centre line, then per point the load
transfer, wheel loads, wheel forces and the slips that produce them (tyre inverted).

Numeric only (numpy plus evaluations of the model's own CasADi functions, so plugins are
respected). The grip limits used for the speed profile are the model's: vertical loads from
the point function (aero and load transfer included), load-dependent friction from the tyre,
the brake balance and torque split from the powertrain; the car is treated as a point mass on
the centre line that shares lateral force between the axles by yaw balance. The lap is driven
forward (traction and power limited) and backward (braking limited) until periodic.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from .assembler import NLPProblem
from .batch import Batch
from .pointdata import POINT_DATA, at_rest, point_data
from .states import integrate_free_states
from ..contract.interfaces import WHEELS

#: share of the quasi-steady grip limit the guess uses, leaving room for transients
GRIP_MARGIN = 0.92


#: the outputs of the point function the speed tables use
LOADS = (*(f"Fz_{w}" for w in WHEELS), "F_drag", "F_roll")


def _rows_of(fn: ca.Function, k: int, rows: list[int]) -> ca.Function:
    """``fn`` (an SX function) with output ``k``'s ``rows`` as its only output: the same operations
    for those rows, none of the others."""
    ins = [ca.SX.sym(fn.name_in(i), fn.sparsity_in(i)) for i in range(fn.n_in())]
    return ca.Function(f"{fn.name()}_rows", ins, [fn.call(ins)[k][rows]])


def _bisect(fun, lo: np.ndarray, hi: np.ndarray, iters: int = 40) -> np.ndarray:
    """Largest x in [lo, hi] with fun(x) <= 0, fun increasing (elementwise)."""
    a, b = lo.copy(), hi.copy()
    ok_hi = fun(b) <= 0
    for _ in range(iters):
        m = 0.5 * (a + b)
        good = fun(m) <= 0
        a = np.where(good, m, a)
        b = np.where(good, b, m)
    return np.where(ok_hi, hi, a)


class _Car:
    """Evaluates the model's vertical loads, aero forces and tyre limits for batches of points."""

    def __init__(self, prob: NLPProblem, params: np.ndarray, controls: np.ndarray, compile_code: bool = True):
        from .compiled import compile_function

        self.prob = prob
        self.model = model = prob.model
        self.v = model.vehicle
        self.params = params
        self.controls = controls
        names = [o.name for o in prob.point.outputs]
        self.idx = {nm: i for i, nm in enumerate(names)}
        self.fn = compile_function(prob.point.function, enabled=compile_code)
        self.batch = Batch(self.fn)
        # the speed tables need the wheel loads and the resistances only: a function of those
        # alone skips the tyres and the dynamics at each of their points
        self.loads = Batch(compile_function(_rows_of(prob.point.function, 4, [self.idx[nm] for nm in LOADS]),
                                            enabled=compile_code))
        self.var = var = model.variables
        self.x0 = var.values("x", "initial")
        fz = ca.SX.sym("fz")
        self.mu_fn = Batch(compile_function(ca.Function("guess_mu", [fz], [model.tyre.friction(fz)]),
                                            enabled=compile_code))
        sr, sa = ca.SX.sym("sr"), ca.SX.sym("sa")
        forces = model.tyre.forces(sr, sa, fz)
        # one force per function: the guess inverts Fx(slip ratio) and Fy(slip angle) separately
        self.fx_fn = Batch(compile_function(ca.Function("guess_fx", [sr, sa, fz], [forces[0]]), enabled=compile_code))
        self.fy_fn = Batch(compile_function(ca.Function("guess_fy", [sr, sa, fz], [forces[1]]), enabled=compile_code))
        self.pvals = dict(zip(var.names("p"), params))
        self.pt = model.powertrain
        self.pt_specs = list(self.pt.controls())
        #: rows of the powertrain's controls in the control vector
        self.i_pt = var.indices("u", [c.name for c in self.pt_specs])
        self.i_vx = var.index("x", "vx")
        self.i_omega = var.indices("x", [f"omega_{w}" for w in WHEELS])
        # wheel shares of a drive and of a brake torque, from the powertrain itself
        self.drive_share = self._torque_share(+1000.0)
        self.brake_share = self._torque_share(-1000.0)

    def controls_for(self, torque: np.ndarray) -> np.ndarray:
        u = np.tile(self.controls[:, None], (1, torque.size))
        ctrl = self.pt.guess_controls(torque, self.pvals)
        for i, c in zip(self.i_pt, self.pt_specs):
            u[i] = np.clip(ctrl[c.name], c.lower, c.upper)
        return u

    def evaluate(self, vx, gx, gy, data=None, u=None, x=None):
        """Outputs and load-transfer residuals at speeds ``vx`` and load transfers ``gx``, ``gy``, at
        points of ``data`` (POINT_DATA rows; by default at rest on a straight, flat road)."""
        res = self.batch(*self._inputs(vx, gx, gy, data, u, x))
        return res[4], res[2]

    def _inputs(self, vx, gx, gy, data=None, u=None, x=None):
        """The point function's inputs (x, u, z, p, data) for :meth:`evaluate`."""
        n = vx.size
        if x is None:
            x = np.tile(self.x0[:, None], (1, n))
            x[self.i_vx] = vx
            x[self.i_omega] = vx / self.v.wheel_radius
        if u is None:
            u = np.tile(self.controls[:, None], (1, n))
        z = self.var.fill("z", {"Gamma_x": gx, "Gamma_y": gy}, np.zeros((self.var.size("z"), n)))
        data = at_rest(n) if data is None else data
        return x, u, z, self.params[:, None], data

    def out(self, outs, name):
        return outs[self.idx[name]]

    def _torque_share(self, total: float) -> np.ndarray:
        u = self.controls_for(np.array([total]))
        outs, _ = self.evaluate(np.array([30.0]), np.zeros(1), np.zeros(1), u=u)
        t = np.array([self.out(outs, f"torque_{w}")[0] for w in WHEELS])
        return t / t.sum()

    def mu(self, fz):
        return self.mu_fn(fz.reshape(1, -1))[0].reshape(fz.shape)

    def limits(self, vx, ax, ay):
        """Lateral usage (-), braking and drive force capacity (N) at speed vx with accelerations ax, ay."""
        v, m = self.v, self.v.mass
        gx = v.h_cog * m * ax / v.wheelbase
        gy = v.h_cog * m * ay / v.track_width
        loads = self.loads(*self._inputs(vx, gx, gy))[0]  # rows: LOADS
        fz = np.maximum(loads[:4], 1.0)
        cap = GRIP_MARGIN * self.mu(fz) * fz
        cap_f, cap_r = cap[0] + cap[1], cap[2] + cap[3]
        fy_f = np.abs(m * ay) * v.lr / v.wheelbase
        fy_r = np.abs(m * ay) * v.lf / v.wheelbase
        usage = np.maximum(fy_f / cap_f, fy_r / cap_r)
        fy = np.vstack([fy_f * cap[0] / cap_f, fy_f * cap[1] / cap_f, fy_r * cap[2] / cap_r, fy_r * cap[3] / cap_r])
        avail = np.sqrt(np.maximum(cap ** 2 - fy ** 2, 0.0))
        brake = np.min(avail / np.maximum(self.brake_share[:, None], 1e-9), axis=0)
        drive_grip = np.min(np.where(self.drive_share[:, None] > 1e-9,
                                     avail / np.maximum(self.drive_share[:, None], 1e-9), np.inf), axis=0)
        drive_pt = self.pt.max_drive_torque(vx / v.wheel_radius, self.pvals) / v.wheel_radius
        resist = loads[4] + loads[5]
        return usage, brake, np.minimum(drive_grip, drive_pt), resist, fz, fy


def _limits_table(car: _Car, vx: np.ndarray, ax: np.ndarray, ay: np.ndarray, chunk: int = 16384):
    """:meth:`_Car.limits` (usage, brake, drive, resistance) point by point, evaluated in chunks so
    that a long table does not hold every intermediate output of the model at once."""
    parts = [car.limits(vx[k:k + chunk], ax[k:k + chunk], ay[k:k + chunk])[:4] for k in range(0, vx.size, chunk)]
    return tuple(np.concatenate([p[i] for p in parts]) for i in range(4))


def _profile(car: _Car, s: np.ndarray, kappa: np.ndarray, length: float, iterations: int = 2,
             grade: np.ndarray | float = 0.0):
    """Quasi-steady periodic speed and longitudinal acceleration on a uniform periodic grid ``s``;
    ``grade`` (N) the force gravity takes from the car along the road (m g sin(slope), Eq. 3D-2)."""
    grade = np.broadcast_to(np.asarray(grade, float), s.shape)
    v, m = car.v, car.v.mass
    n = s.size
    ds = np.diff(np.concatenate([s, [length]]))
    speeds = np.linspace(2.0, 120.0, 40)
    # the speed at which the powertrain stops pulling bounds everything
    t_drive = car.pt.max_drive_torque(speeds / v.wheel_radius, car.pvals)
    v_top = float(speeds[np.argmax(t_drive <= 0)]) * 0.995 if np.any(t_drive <= 0) else speeds[-1]
    speeds = np.linspace(2.0, v_top, 40)
    ak = np.abs(kappa)
    ax = np.zeros(n)
    vel = np.full(n, v_top)
    for _ in range(iterations):
        # tables over speed for every point, at the current acceleration estimate
        V = np.repeat(speeds[None, :], n, axis=0)
        AX = np.repeat(ax[:, None], speeds.size, axis=1)
        usage, brake, drive, resist = _limits_table(car, V.ravel(), AX.ravel(), (V ** 2 * ak[:, None]).ravel())
        usage, brake, drive, resist = (a.reshape(n, -1) for a in (usage, brake, drive, resist))
        # cornering limit: the largest table speed with lateral usage <= 1, refined by interpolation
        over = usage > 1.0
        first = np.where(over.any(axis=1), np.argmax(over, axis=1), speeds.size)
        v_lat = np.full(n, v_top)
        for i in np.nonzero(first < speeds.size)[0]:
            k = first[i]
            if k == 0:
                v_lat[i] = speeds[0]
            else:
                u0, u1 = usage[i, k - 1], usage[i, k]
                v_lat[i] = speeds[k - 1] + (1 - u0) / (u1 - u0) * (speeds[k] - speeds[k - 1])
        vel = v_lat.copy()
        start = int(np.argmin(vel))
        for _sweep in range(2):
            for step in range(n):  # forward: traction and power
                i = (start + step) % n
                j = (i + 1) % n
                a = (np.interp(vel[i], speeds, drive[i]) - np.interp(vel[i], speeds, resist[i]) - grade[i]) / m
                vel[j] = min(vel[j], np.sqrt(max(vel[i] ** 2 + 2 * a * ds[i], 4.0)))
            for step in range(n):  # backward: braking
                j = (start - step) % n
                i = (j - 1) % n
                a = (np.interp(vel[j], speeds, brake[j]) + np.interp(vel[j], speeds, resist[j]) + grade[j]) / m
                vel[i] = min(vel[i], np.sqrt(vel[j] ** 2 + 2 * a * ds[i]))
        dv = np.gradient(np.concatenate([vel[-1:], vel, vel[:1]]), np.concatenate([[s[-1] - length], s, [length]]))
        ax = vel * dv[1:-1]
    return vel, ax


def _invert(fun, target: np.ndarray, peak: float) -> np.ndarray:
    """Slip in [-peak, peak] at which the (odd, increasing) force curve ``fun`` meets ``target``."""
    lo = np.full(target.shape, -peak)
    hi = np.full(target.shape, peak)
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        low = fun(mid) < target
        lo = np.where(low, mid, lo)
        hi = np.where(low, hi, mid)
    return 0.5 * (lo + hi)


def speed_profile(prob: NLPProblem, *, step: float = 2.0, compile_code: bool = True):
    """The quasi-steady speed profile of the initial guess on a uniform periodic grid of about
    ``step`` metres: (s, curvature, speed m/s, longitudinal acceleration m/s^2), for placing an
    adaptive mesh before any solve."""
    var = prob.model.variables
    car = _Car(prob, var.values("p", "value"), var.values("u", "initial"), compile_code)
    L = prob.mesh.length
    s_f = np.linspace(0.0, L, max(int(L / step), 64), endpoint=False)
    kap_f = prob.track.curvature(s_f)
    vel_f, ax_f = _profile(car, s_f, kap_f, L)
    return s_f, kap_f, vel_f, ax_f


def initial_guess(prob: NLPProblem, *, compile_code: bool = True) -> np.ndarray:
    """A scaled decision vector to start IPOPT from."""
    model = prob.model
    lay = prob.layout
    v = model.vehicle
    m = v.mass
    N, d = lay.N, lay.d
    L = prob.mesh.length
    var = model.variables
    params = var.values("p", "value")
    u_init = var.values("u", "initial")
    car = _Car(prob, params, u_init, compile_code)

    # speed profile on a fine periodic grid: half the typical (median) interval, at most 5 m; on a
    # non-uniform mesh the shortest interval would make the speed tables many times larger for no
    # better a start (the profile is interpolated onto every point anyway)
    s_f = np.linspace(0.0, L, max(int(L / min(float(np.median(prob.mesh.h)) / 2, 5.0)), 64), endpoint=False)
    s_all = np.concatenate([prob.s_colloc.T.reshape(-1)])
    k_all = prob.kappa_colloc.T.reshape(-1)
    kap_f = np.interp(s_f, s_all, k_all, period=L)
    grade_f = m * v.gravity * np.sin(prob.track.slope(s_f))  # Eq. (3D-2); zero on a flat road
    vel_f, ax_f = _profile(car, s_f, kap_f, L, grade=grade_f)

    # every point of the grid: mesh points (N) and collocation points (d, N)
    s_pts = np.concatenate([prob.s_mesh[:N], prob.s_colloc.reshape(-1)])
    kap = np.interp(s_pts, s_all, k_all, period=L)
    data = point_data(prob.track, s_pts, kappa=kap)
    vel = np.interp(s_pts, s_f, vel_f, period=L)
    ax = np.interp(s_pts, s_f, ax_f, period=L)
    ay = vel ** 2 * kap
    npts = s_pts.size
    usage, brake, drive, resist, fz, fy_abs = car.limits(vel, ax, ay)
    grade = m * v.gravity * np.sin(data[POINT_DATA.index("slope")])  # Eq. (3D-2)
    fx_total = np.clip(m * ax + resist + grade, -brake, drive)
    u_pts = car.controls_for(fx_total * v.wheel_radius)
    gx = v.h_cog * m * ax / v.wheelbase
    gy = v.h_cog * m * ay / v.track_width
    outs, _ = car.evaluate(vel, gx, gy, data, u=u_pts)
    torques = np.vstack([car.out(outs, f"torque_{w}") for w in WHEELS])
    fz = np.maximum(np.vstack([car.out(outs, f"Fz_{w}") for w in WHEELS]), 1.0)
    fx_w = torques / v.wheel_radius
    fy_w = np.sign(ay)[None, :] * fy_abs
    cap = 0.98 * car.mu(fz) * fz
    fy_w = np.sign(fy_w) * np.minimum(np.abs(fy_w), np.sqrt(np.maximum(cap ** 2 - fx_w ** 2, 0.0)))

    peak_sr, peak_sa = model.tyre.peak_slip()
    flat_fz = fz.reshape(1, -1)
    zeros = np.zeros_like(flat_fz)

    def fx_of(slip):
        return car.fx_fn(slip.reshape(1, -1), zeros, flat_fz)[0].reshape(-1)

    # the slip angles that give the lateral forces; the slip ratios follow below, from the torques
    # of the interval's controls
    slip_angle = _invert(lambda x: car.fy_fn(zeros, x.reshape(1, -1), flat_fz)[0].reshape(-1),
                         fy_w.reshape(-1), peak_sa).reshape(fz.shape)

    r = vel * kap
    alpha_f = 0.5 * (slip_angle[0] + slip_angle[1])
    alpha_r = 0.5 * (slip_angle[2] + slip_angle[3])
    vy = r * v.lr - vel * np.tan(alpha_r)  # alpha_r = atan((r l_r - v_y) / v_x), Eq. (16)
    delta = alpha_f + np.arctan((vy + r * v.lf) / vel)  # Eq. (15)
    u_pts[var.index("u", "delta")] = delta

    # controls are constant over an interval: average the points' demands (quadrature weights)
    Bw = prob.collocation.B
    u = np.zeros((u_pts.shape[0], N))
    torque_k = np.zeros(N)
    for j in range(d):
        u += Bw[j] * u_pts[:, N + j * N: N + (j + 1) * N]
        torque_k += Bw[j] * fx_total[N + j * N: N + (j + 1) * N] * v.wheel_radius
    u[car.i_pt] = car.controls_for(torque_k)[car.i_pt]
    for i, c in enumerate(model.controls):
        u[i] = np.clip(u[i], c.lower, c.upper)
    # with the interval's torques, each wheel is in balance: F_x = T / R_w (Eq. 9 with dOmega = 0)
    interval = np.concatenate([np.arange(N), np.tile(np.arange(N), d)])
    outs_u, _ = car.evaluate(vel, gx, gy, data, u=u[:, interval])
    torques = np.vstack([car.out(outs_u, f"torque_{w}") for w in WHEELS])
    fx_w = np.clip(torques / v.wheel_radius, -0.98 * car.mu(fz) * fz, 0.98 * car.mu(fz) * fz)
    slip_ratio = _invert(fx_of, fx_w.reshape(-1), peak_sr).reshape(fz.shape)
    half_t = 0.5 * v.track_width
    ywheel = np.array([half_t, -half_t, half_t, -half_t])[:, None]
    omega = (vel[None, :] - r[None, :] * ywheel) * (1 + slip_ratio) / v.wheel_radius

    x_all = var.fill("x", {"vx": vel, "vy": vy, "r": r, "n": 0.0, "eps": 0.0}, np.tile(car.x0[:, None], (1, npts)))
    x_all[car.i_omega] = omega
    # load transfer consistent with the forces at these states: a few fixed-point passes on Eqs. (41)-(42)
    i_gx, i_gy = var.indices("z", ("Gamma_x", "Gamma_y"))
    z = var.fill("z", {"Gamma_x": gx, "Gamma_y": gy}, np.zeros((var.size("z"), npts)))
    for _ in range(4):
        _, alg = car.evaluate(vel, z[i_gx], z[i_gy], data, u=u[:, interval], x=x_all)
        z = z - alg * var.values("z", "scale")[:, None]

    xm = x_all[:, :N]
    xc = x_all[:, N:].reshape(var.size("x"), d, N).transpose(1, 0, 2)
    zc = z[:, N:].reshape(var.size("z"), d, N).transpose(1, 0, 2)
    w_phys = integrate_free_states(prob, lay.pack(xm, xc, zc, u, params))
    return np.clip(w_phys / prob.scale, prob.lbx, prob.ubx)
