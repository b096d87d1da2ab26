"""The seven-degree-of-freedom double-track vehicle model in the distance domain (paper Section 4).

Every equation of the paper is written here once, with its number. Components enter only
through their interfaces: the tyre gives forces and a grip limit, the powertrain wheel torques
and limits, each device coefficient increments. :meth:`VehicleModel.point_function` returns one
CasADi Function evaluated at a single collocation point; the assembler maps it over the grid.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import attrs
import casadi as ca
import numpy as np

from ..contract.aero import AeroCoefficients
from ..contract.interfaces import WHEELS, Device, PointState, Powertrain, Tyre
from ..contract.variables import SET_BY, Constraint, Output, ParamSpec, StateSpec, VarSpec
from ..config.vehicle import VehicleConfig
from .chassis_inputs import merged
from .layout import VariableLayout
from .pointdata import POINT_DATA
from .summaries import SummarySpec, resolve


def _state_specs(v: VehicleConfig) -> list[VarSpec]:
    w_scale = 50.0 / v.wheel_radius
    specs = [
        VarSpec(name="vx", unit="m/s", lower=1.0, upper=120.0, scale=50.0, description="longitudinal speed"),
        VarSpec(name="vy", unit="m/s", lower=-15.0, upper=15.0, scale=1.0, description="lateral speed"),
        VarSpec(name="r", unit="rad/s", lower=-5.0, upper=5.0, scale=0.5, description="yaw rate"),
        VarSpec(name="n", unit="m", scale=4.0, description="lateral offset from the centre line (left +)"),
        VarSpec(name="eps", unit="rad", lower=-1.2, upper=1.2, scale=0.1,
                description="heading relative to the centre-line tangent"),
    ]
    specs += [VarSpec(name=f"omega_{w}", unit="rad/s", lower=0.0, upper=500.0, scale=w_scale,
                      description=f"wheel speed {w}") for w in WHEELS]
    return specs


ALGEBRAIC_SCALE = 4000.0


@attrs.frozen(kw_only=True)
class PointFunction:
    """The model at one point and the names, bounds and scales of what it returns."""

    function: ca.Function  # (x, u, z, p, data) -> (dxds, Sf, alg, g, out); data: the POINT_DATA rows
    constraints: tuple[Constraint, ...]  # exprs replaced by None; bounds and scales only
    outputs: tuple[Output, ...]  # exprs replaced by None
    #: the lap summaries the components declare, resolved against their outputs and states
    summaries: tuple[SummarySpec, ...] = ()

    def __call__(self, x, u, z, p, data):
        """``function`` at (x, u, z, p) and the point's ``data`` (the POINT_DATA rows)."""
        return self.function(x, u, z, p, data)

    def mapped(self, n: int) -> ca.Function:
        """``function`` mapped over ``n`` points (one column of x, u, z, p and data each)."""
        return self.function.map(n)


def time_per_metre(vx, vy, eps, n, kappa, length=1):
    """S_f = dt/ds, the inverse of Eq. (1), times ``length``: the time to cover ``length`` metres."""
    return length * (1 - n * kappa) / (vx * ca.cos(eps) - vy * ca.sin(eps))  # Eq. (1)


def chassis_variables(vehicle: VehicleConfig) -> tuple[list[VarSpec], list[VarSpec], list[VarSpec], list[ParamSpec]]:
    """The chassis's own states, algebraics, controls and design parameters (before any component's)."""
    st = vehicle.steering
    algebraics = [
        VarSpec(name="Gamma_x", unit="N", lower=-3e4, upper=3e4, scale=ALGEBRAIC_SCALE,
                regularisation=vehicle.load_transfer.regularisation, reg_unit=vehicle.load_transfer.reg_unit,
                description="longitudinal load transfer, to the rear axle (Eq. 20)"),
        VarSpec(name="Gamma_y", unit="N", lower=-3e4, upper=3e4, scale=ALGEBRAIC_SCALE,
                description="lateral load transfer, to the right wheels (Eq. 21)"),
    ]
    controls = [VarSpec(name="delta", unit="rad", lower=-st.max_angle, upper=st.max_angle, scale=0.05,
                        rate_limit=st.rate_limit, regularisation=st.regularisation, description="road-wheel steering angle")]
    rs = vehicle.roll_stiffness_split
    parameters = [rs.spec("roll_stiffness_split", "-", (0.0, 1.0), scale=1.0,
                          description="fraction of roll stiffness at the rear axle")]
    return _state_specs(vehicle), algebraics, controls, parameters


def chassis_names(vehicle: VehicleConfig) -> dict[str, str]:
    """What each of the chassis's variables is, by name: the names a powertrain's own controls,
    parameters and states (which the model does not prefix) must not repeat."""
    kinds = ("state", "algebraic variable", "control", "design parameter")
    return {x.name: f"the chassis's {kind} {x.name} ({x.description})"
            for kind, group in zip(kinds, chassis_variables(vehicle)) for x in group}


class VehicleModel:
    """Composes chassis, tyre, powertrain and devices into the point function of the OCP."""

    def __init__(self, *, vehicle: VehicleConfig, tyre: Tyre, powertrain: Powertrain,
                 devices: Sequence[Device], nominal: AeroCoefficients):
        self.vehicle = vehicle
        self.tyre = tyre
        self.powertrain = powertrain
        self.devices = tuple(devices)
        self.nominal = nominal
        self.states, self.algebraics, self.controls, self.parameters = map(list, chassis_variables(vehicle))
        self.controls += list(powertrain.controls())
        self.parameters += list(powertrain.parameters())
        self._device_controls: list[list[VarSpec]] = []
        self._device_params: list[list[ParamSpec]] = []
        for dev in self.devices:
            c = list(dev.controls())
            p = list(dev.parameters())
            self._device_controls.append(c)
            self._device_params.append(p)
            self.controls += [x.prefixed(dev.name) for x in c]
            self.parameters += [x.prefixed(dev.name) for x in p]
        # component states (a battery's energy, later temperatures): after the chassis's, each with its closure
        self._pt_states = list(powertrain.states())
        self._device_states = [list(dev.states()) for dev in self.devices]
        self.component_states: list[StateSpec] = self._pt_states + [
            x.prefixed(dev.name) for dev, xs in zip(self.devices, self._device_states) for x in xs]
        self.states += [x.var_spec() for x in self.component_states]
        # a design parameter a device sets in its place (an active brake balance) is no longer optimised
        self.driven = self._driven_parameters()
        self.parameters = [attrs.evolve(q, optimise=False, description=f"{q.description} {SET_BY}{self.driven[q.name]})")
                           if q.name in self.driven else q for q in self.parameters]
        self.variables = VariableLayout(states=tuple(self.states), controls=tuple(self.controls),
                                        algebraics=tuple(self.algebraics), parameters=tuple(self.parameters))

    def _driven_parameters(self) -> dict[str, str]:
        """The chassis and powertrain parameters devices set (name -> device)."""
        out = {}
        for dev, c, p, xs in zip(self.devices, self._device_controls, self._device_params, self._device_states):
            keys = dev.chassis_inputs({x.name: ca.SX.sym(x.name) for x in [*c, *p, *xs]})
            out.update({k.removeprefix("powertrain."): dev.name for k in keys
                        if k == "roll_stiffness_split" or k.startswith("powertrain.")})
        return out

    # -- pieces of the model, each an equation of the paper -------------------------------------

    def lateral_transfer_fractions(self, gamma_kphi: Any) -> tuple[Any, Any]:
        """Eqs. (22)-(24): share of the lateral load transfer carried by the front and rear axle."""
        v = self.vehicle
        m, ms, tw, l, g, d, k = v.mass, v.sprung_mass, v.track_width, v.wheelbase, v.gravity, \
            v.roll_axis_distance, v.roll_stiffness
        elastic = k * ms * (d / (k - ms * g * d)) / (tw * m)
        c_f = (v.h_unsprung_front * v.unsprung_mass_front / (tw * m)
               + v.lr * v.h_roll_centre_front * ms / (l * tw * m) + (1 - gamma_kphi) * elastic)  # Eq. (23)
        c_r = (v.h_unsprung_rear * v.unsprung_mass_rear / (tw * m)
               + v.lf * v.h_roll_centre_rear * ms / (l * tw * m) + gamma_kphi * elastic)  # Eq. (24)
        return c_f / (c_f + c_r), c_r / (c_f + c_r)  # Eq. (22)

    def static_wheel_loads(self) -> tuple[float, float]:
        """First term of Eq. (10): static load of one front and one rear wheel (N).

        The front axle carries the share l_r/l of the sprung mass (the paper's l_i/l with the
        opposite axle's distance; the two coincide for this car, l_f = l_r).
        """
        v = self.vehicle
        front = 0.5 * v.gravity * (v.unsprung_mass_front + v.sprung_mass * v.lr / v.wheelbase)
        rear = 0.5 * v.gravity * (v.unsprung_mass_rear + v.sprung_mass * v.lf / v.wheelbase)
        return front, rear

    @staticmethod
    def wheel_lift_coefficients(c: AeroCoefficients) -> tuple[Any, Any, Any, Any]:
        """Eq. (28): lift coefficient per wheel from the axle and side components.

        Normalised by C_L,left + C_L,right so that each axle keeps exactly its C_L,front or
        C_L,rear and the four wheels sum to C_L of Eq. (27) (the paper divides by C_L, which
        Table 4 makes differ from left + right by up to 0.04 at large rear-wing angles).
        """
        side = c.CL_left + c.CL_right
        return (c.CL_front * c.CL_left / side, c.CL_front * c.CL_right / side,
                c.CL_rear * c.CL_left / side, c.CL_rear * c.CL_right / side)

    def point_function(self) -> PointFunction:
        """The model at one point: states, controls, algebraics, parameters and the point's data
        (POINT_DATA: distance, curvature and the road's slope, banking and rates). On a flat road
        the road rows are zero and every 3-D term vanishes: the planar model of the paper."""
        v = self.vehicle
        nx, nu, nz, npar = len(self.states), len(self.controls), len(self.algebraics), len(self.parameters)
        x = ca.SX.sym("x", nx)
        u = ca.SX.sym("u", nu)
        z = ca.SX.sym("z", nz)
        p = ca.SX.sym("p", npar)
        data = ca.SX.sym("data", len(POINT_DATA))
        s, kappa, theta, phi, om_x, om_y = (data[POINT_DATA.index(name)] for name in POINT_DATA)
        var = self.variables
        X, U, Z, P = var.split("x", x), var.split("u", u), var.split("z", z), var.split("p", p)
        vx, vy, r, n, eps = X["vx"], X["vy"], X["r"], X["n"], X["eps"]
        omega = [X[f"omega_{w}"] for w in WHEELS]
        delta = U["delta"]
        gamma_x, gamma_y = Z["Gamma_x"], Z["Gamma_y"]
        pt_values = {**{c.name: U[c.name] for c in self.powertrain.controls()},
                     **{q.name: P[q.name] for q in self.powertrain.parameters()},
                     **{x.name: X[x.name] for x in self._pt_states}}
        dev_values: list[dict[str, Any]] = [
            {**{c.name: U[f"{dev.name}.{c.name}"] for c in c_specs}, **{q.name: P[f"{dev.name}.{q.name}"] for q in p_specs},
             **{x.name: X[f"{dev.name}.{x.name}"] for x in x_specs}}
            for dev, c_specs, p_specs, x_specs in zip(self.devices, self._device_controls, self._device_params,
                                                      self._device_states)]

        # --- what devices set on the chassis (docs/active-systems.md): none on the paper's car -----
        chassis = merged([dev.chassis_inputs(vals) for dev, vals in zip(self.devices, dev_values)])
        pt_values.update({k.removeprefix("powertrain."): e for k, e in chassis.items() if k.startswith("powertrain.")})
        gamma_kphi = chassis.get("roll_stiffness_split", P["roll_stiffness_split"])
        rear_steer = chassis.get("rear_steer")

        # --- aerodynamics: Eqs. (26)-(29) ------------------------------------------------------
        deltas = [dev.aero(vals) for dev, vals in zip(self.devices, dev_values)]
        coeff = self.nominal + AeroCoefficients.total(deltas)  # Eq. (26)
        cl_total = coeff.CL_front + coeff.CL_rear  # Eq. (27)
        q = 0.5 * v.air_density * v.frontal_area * vx ** 2  # dynamic pressure times area, Eq. (29)
        lift = [q * c for c in self.wheel_lift_coefficients(coeff)]  # F_L,ij, Eqs. (28)-(29)
        f_drag = q * coeff.CD
        f_side_f, f_side_r = q * coeff.CS_front, q * coeff.CS_rear
        f_side = f_side_f + f_side_r
        heights = [dev.force_height() for dev in self.devices]
        dev_drag = [q * d.CD for d in deltas]
        dev_side = [q * (d.CS_front + d.CS_rear) for d in deltas]

        s_f = time_per_metre(vx, vy, eps, n, kappa)  # S_f = dt/ds, Eq. (1)

        # --- the 3-D road: gravity in the road frame and the normal acceleration (3D-2, 3D-3) -----
        g0 = v.gravity
        gx_road, gy_road = -g0 * ca.sin(theta), -g0 * ca.cos(theta) * ca.sin(phi)  # Eq. (3D-2)
        grav_x = gx_road * ca.cos(eps) + gy_road * ca.sin(eps)  # in the vehicle frame
        grav_y = -gx_road * ca.sin(eps) + gy_road * ca.cos(eps)
        vx_road = vx * ca.cos(eps) - vy * ca.sin(eps)
        vy_road = vx * ca.sin(eps) + vy * ca.cos(eps)
        a_normal = (om_x * vy_road - om_y * vx_road) / s_f  # Eq. (3D-3): crest (Omega_y > 0) < 0
        load_factor = (g0 * ca.cos(theta) * ca.cos(phi) + a_normal) / g0  # Eq. (3D-4)

        # --- vertical loads: Eq. (10) with load transfer split by Eq. (22) -----------------------
        frac_f, frac_r = self.lateral_transfer_fractions(gamma_kphi)
        st_f, st_r = self.static_wheel_loads()
        # Eq. (3D-4): the static term of Eq. (10) carries g cos(theta) cos(phi) + a_n, not g
        st_f, st_r = st_f * load_factor, st_r * load_factor
        gy_f, gy_r = frac_f * gamma_y, frac_r * gamma_y
        fz = [st_f - lift[0] - 0.5 * gamma_x - gy_f,  # Eq. (10), fl
              st_f - lift[1] - 0.5 * gamma_x + gy_f,  # fr
              st_r - lift[2] + 0.5 * gamma_x - gy_r,  # rl
              st_r - lift[3] + 0.5 * gamma_x + gy_r]  # rr

        # --- slips: Eqs. (15)-(18) ---------------------------------------------------------------
        half_t = 0.5 * v.track_width
        pos = [(v.lf, half_t), (v.lf, -half_t), (-v.lr, half_t), (-v.lr, -half_t)]
        steer = [delta, delta, 0.0 if rear_steer is None else rear_steer, 0.0 if rear_steer is None else rear_steer]
        alpha, kappa_s = [], []
        for (px, py), d_i, w in zip(pos, steer, omega):
            vxw = vx - r * py  # contact-patch velocity in the vehicle frame
            vyw = vy + r * px
            a = d_i - ca.atan(vyw / vxw)  # Eqs. (15)-(16)
            vw = ca.cos(a) * ca.sqrt(vxw ** 2 + vyw ** 2)  # Eq. (18)
            alpha.append(a)
            kappa_s.append((v.wheel_radius * w - vw) / vw)  # Eq. (17)

        # --- tyre forces: Eqs. (11)-(14), from the tyre plugin -----------------------------------
        fx, fy = [], []
        for sr, a, load in zip(kappa_s, alpha, fz):
            fxi, fyi = self.tyre.forces(sr, a, load)
            fx.append(fxi)
            fy.append(fyi)
        f_roll = v.rolling_resistance * (fz[0] + fz[1] + fz[2] + fz[3])  # Eq. (19)

        # --- force sums in the vehicle frame -----------------------------------------------------
        cd, sd = ca.cos(delta), ca.sin(delta)
        fx_front = (fx[0] + fx[1]) * cd - (fy[0] + fy[1]) * sd
        fy_front = (fy[0] + fy[1]) * cd + (fx[0] + fx[1]) * sd
        if rear_steer is None:  # the paper's car: the rear wheels do not steer
            fx_rear, fy_rear, mz_rear = fx[2] + fx[3], fy[2] + fy[3], (fx[3] - fx[2]) * half_t
        else:  # rear forces turned by the rear steer angle, as the front's by delta
            cr, sr = ca.cos(rear_steer), ca.sin(rear_steer)
            fx_rear = (fx[2] + fx[3]) * cr - (fy[2] + fy[3]) * sr
            fy_rear = (fy[2] + fy[3]) * cr + (fx[2] + fx[3]) * sr
            mz_rear = ((fx[3] - fx[2]) * cr + (fy[2] - fy[3]) * sr) * half_t
        sum_x = fx_front + fx[2] + fx[3] if rear_steer is None else fx_front + fx_rear
        sum_y = fy_front + fy[2] + fy[3] if rear_steer is None else fy_front + fy_rear

        # --- kinematics and equations of motion: Eqs. (1), (4)-(9) ----------------------------
        m = v.mass
        torques = self.powertrain.wheel_torques(pt_values)
        if "wheel_torque_offsets" in chassis:  # torque vectoring: added at the wheels
            torques = tuple(t + o for t, o in zip(torques, chassis["wheel_torque_offsets"]))
        f_grav_x, f_grav_y = m * grav_x, m * grav_y  # Eq. (3D-5): gravity's components in the road plane
        derivative = {
            "vx": (sum_x + m * vy * r - f_drag - f_roll + f_grav_x) * s_f / m,  # Eq. (6), (3D-5)
            "vy": (sum_y - m * vx * r + f_side + f_grav_y) * s_f / m,  # Eq. (7), (3D-5)
            "r": ((fy_front + f_side_f) * v.lf - (fy_rear + f_side_r) * v.lr + mz_rear
                  + ((fx[1] - fx[0]) * cd + (fy[0] - fy[1]) * sd) * half_t) * s_f / v.yaw_inertia,  # Eq. (8)
            "n": (vx * ca.sin(eps) + vy * ca.cos(eps)) * s_f,  # Eq. (4)
            "eps": s_f * r - kappa,  # Eq. (5)
            **{f"omega_{w}": (t - f * v.wheel_radius) * s_f / v.wheel_inertia
               for w, t, f in zip(WHEELS, torques, fx)},  # Eq. (9)
        }
        ax = (sum_x - f_drag - f_roll) / m
        ay = (sum_y + f_side) / m
        demand = self.powertrain.demands(pt_values)
        point = PointState(s=s, kappa=kappa, vx=vx, vy=vy, yaw_rate=r, ax=ax, ay=ay, steer=delta,
                           drive=demand.get("drive"), brake=demand.get("brake"), wheel_torques=tuple(torques),
                           wheel_speeds=tuple(omega))
        # component states: their time derivatives times S_f = dt/ds, like the chassis's
        owners = [("", self._pt_states, lambda: self.powertrain.state_rates(pt_values, omega))]
        owners += [(f"{dev.name}.", xs, lambda dev=dev, vals=vals: dev.state_rates(vals, point))
                   for dev, xs, vals in zip(self.devices, self._device_states, dev_values) if xs]
        for prefix, specs, rates_of in owners:
            if not specs:
                continue
            rates = dict(rates_of())
            for spec in specs:
                if spec.name not in rates:
                    raise ValueError(f"state {prefix}{spec.name}: state_rates() gives no rate for it")
                derivative[prefix + spec.name] = rates[spec.name] * s_f
        dxds = ca.vertcat(*[derivative[name] for name in var.names("x")])  # d(state)/ds, in the states' order

        # --- load transfer as algebraic equalities: Eqs. (20)-(21) / (41)-(42) -------------------
        h, l = v.h_cog, v.wheelbase
        if v.load_transfer.model == "paper":
            drag_nominal = q * self.nominal.CD
            gx_expr = (sum_x + drag_nominal) * h / l + sum(dd * hh for dd, hh in zip(dev_drag, heights)) / l  # (41)
            side_nominal = q * (self.nominal.CS_front + self.nominal.CS_rear)
            gy_expr = (sum_y * h + side_nominal * v.h_rw
                       + sum(ds * hh for ds, hh in zip(dev_side, heights))) / v.track_width  # (42)
        else:
            # moment balance about the ground: inertia m*a acts at the COG, device forces at their
            # own heights, the body's nominal aero forces at the COG (see docs/modelling-choices.md)
            gx_expr = ((sum_x - f_roll) * h + sum(dd * (hh - h) for dd, hh in zip(dev_drag, heights))) / l
            gy_expr = (sum_y * h + sum(ds * (h - hh) for ds, hh in zip(dev_side, heights))) / v.track_width
        residual = {"Gamma_x": gamma_x - gx_expr, "Gamma_y": gamma_y - gy_expr}
        alg = ca.vertcat(*[residual[name] for name in var.names("z")]) / ALGEBRAIC_SCALE

        # --- path constraints: (37)-(40) and the components' own ---------------------------------
        cons: list[Constraint] = []
        for w, fxi, fyi, load, sr, sa in zip(WHEELS, fx, fy, fz, kappa_s, alpha):
            for c in self.tyre.grip_constraints(fxi, fyi, load):  # Eq. (40)
                cons.append(attrs.evolve(c, name=f"{c.name}_{w}"))
            for c in self.tyre.slip_constraints(sr, sa, load):
                cons.append(attrs.evolve(c, name=f"{c.name}_{w}"))
            cons.append(Constraint(name=f"min_load_{w}", expr=load, lower=v.min_wheel_load, upper=math.inf,
                                   scale=self.tyre.nominal_load()))
        cons += list(self.powertrain.constraints(pt_values, omega))  # Eqs. (37)-(39)
        for dev, vals in zip(self.devices, dev_values):
            cons += [attrs.evolve(c, name=f"{dev.name}.{c.name}") for c in dev.constraints(vals, point)]

        # --- outputs ------------------------------------------------------------------------------
        outs = [Output(name="time_per_metre", expr=s_f, unit="s/m", description="S_f = dt/ds"),
                Output(name="ax", expr=ax, unit="m/s^2", description="longitudinal acceleration"),
                Output(name="ay", expr=ay, unit="m/s^2", description="lateral acceleration"),
                Output(name="CL", expr=cl_total, unit="-", description="total lift coefficient"),
                Output(name="CD", expr=coeff.CD, unit="-", description="drag coefficient"),
                Output(name="CS", expr=coeff.CS_front + coeff.CS_rear, unit="-", description="side-force coefficient"),
                Output(name="F_drag", expr=f_drag, unit="N", description="aerodynamic drag"),
                Output(name="F_side", expr=f_side, unit="N", description="aerodynamic side force (left +)"),
                Output(name="F_lift", expr=q * cl_total, unit="N", description="aerodynamic lift (downforce < 0)"),
                Output(name="F_roll", expr=f_roll, unit="N", description="rolling resistance"),
                Output(name="lateral_transfer_front_fraction", expr=frac_f, unit="-",
                       description="share of lateral load transfer on the front axle (Eq. 22)")]
        for i, w in enumerate(WHEELS):
            outs += [Output(name=f"Fz_{w}", expr=fz[i], unit="N", description=f"vertical load {w}"),
                     Output(name=f"Fx_{w}", expr=fx[i], unit="N", description=f"longitudinal tyre force {w}"),
                     Output(name=f"Fy_{w}", expr=fy[i], unit="N", description=f"lateral tyre force {w}"),
                     Output(name=f"slip_ratio_{w}", expr=kappa_s[i], unit="-", description=f"slip ratio {w}"),
                     Output(name=f"slip_angle_{w}", expr=alpha[i], unit="rad", description=f"slip angle {w}"),
                     Output(name=f"torque_{w}", expr=torques[i], unit="N m", description=f"wheel torque {w}"),
                     Output(name=f"grip_usage_{w}", unit="-", description=f"tyre utilisation {w}",
                            expr=ca.sqrt(fx[i] ** 2 + fy[i] ** 2 + 1e-9) / (self.tyre.friction(fz[i]) * fz[i])),
                     Output(name=f"F_lift_{w}", expr=lift[i], unit="N", description=f"aero lift at {w}")]
        outs += [Output(name="normal_load_factor", expr=load_factor, unit="-",
                        description="(g cos(slope) cos(banking) + normal acceleration) / g (Eq. 3D-4)"),
                 Output(name="F_grade", expr=f_grav_x, unit="N",
                        description="gravity along the car's x axis (Eq. 3D-2; uphill < 0)"),
                 Output(name="F_bank", expr=f_grav_y, unit="N",
                        description="gravity along the car's y axis (Eq. 3D-2; left +)")]
        pt_outs = list(self.powertrain.outputs(pt_values, omega))
        outs += pt_outs
        summaries = resolve(self.powertrain.name, "", self.powertrain.summaries(), pt_outs, self._pt_states)
        for dev, vals, x_specs in zip(self.devices, dev_values, self._device_states):
            dev_outs = list(dev.outputs(vals, point))
            outs += [attrs.evolve(o, name=f"{dev.name}.{o.name}") for o in dev_outs]
            summaries += resolve(dev.name, f"{dev.name}.", dev.summaries(), dev_outs, x_specs)

        g = ca.vertcat(*[c.expr / c.scale for c in cons]) if cons else ca.SX(0, 1)
        out = ca.vertcat(*[o.expr for o in outs])
        f = ca.Function("vehicle_point", [x, u, z, p, data], [dxds, s_f, alg, g, out],
                        ["x", "u", "z", "p", "data"], ["dxds", "Sf", "alg", "g", "out"])
        return PointFunction(function=f, constraints=tuple(attrs.evolve(c, expr=None) for c in cons),
                             outputs=tuple(attrs.evolve(o, expr=None) for o in outs), summaries=tuple(summaries))
