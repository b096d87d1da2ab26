"""Electric four-wheel drive: one motor, single-speed gear, central differential (Section 4.4).

Optionally (``regeneration = true``) the motor also brakes: its torque may be negative within
its torque and power limits and the battery's charge-power limit, the friction brakes add the
rest. The battery's power at its terminals is the motor's mechanical power through the motor
and inverter efficiency (a constant or a map over motor speed and torque); with an energy
budget per lap (or a battery that may run out mid-lap) the energy used becomes a state of the
problem (docs/modelling-choices.md, energy-limited laps).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import attrs
import numpy as np

import casadi as ca

from aerokit import Constraint, Output, ParamSpec, Powertrain, StateSpec, Summary, VarSpec, hookimpl
from aerokit.config import Param, between, field, ge, gt, one_of, optional, weights3

#: J per kWh
KWH = 3.6e6


def _axis(_inst, attr, value):
    if value is not None and (len(value) < 4 or any(b <= a for a, b in zip(value, value[1:]))
                              or any(x < 0 for x in value)):  # a cubic B-spline needs four points per axis
        raise ValueError(f"must be at least four increasing numbers >= 0 (got {list(value)})")


def _table(_inst, attr, value):
    if value is None:
        return
    if any(not 0.3 <= x <= 1.0 for row in value for x in row):
        raise ValueError("efficiencies must lie between 0.3 and 1")


@attrs.frozen(kw_only=True)
class Electric4WDConfig:
    max_power: float = field(unit="W", doc="maximum motor power P_e,max", validator=gt(0.0))
    max_torque: float = field(unit="N m", doc="maximum motor torque T_e,max", validator=gt(0.0))
    max_speed_rpm: float = field(unit="rpm", doc="maximum motor speed Omega_e,max", validator=gt(0.0))
    gear_ratio: float = field(unit="-", doc="final gear ratio gamma_g", validator=gt(0.0))
    max_brake_torque: float = field(unit="N m", doc="largest total brake torque (all four wheels)",
                                    validator=gt(0.0))
    torque_split: Param = field(unit="-", range=(0.0, 1.0), doc="fraction of drive torque to the rear axle, gamma_T")
    brake_balance: Param = field(unit="-", range=(0.0, 1.0), doc="fraction of brake torque to the front axle, gamma_b")
    drive_rate_limit: float | None = field(unit="N m/s", default=2e4, validator=optional(gt(0.0)),
                                           doc="rate limit of the motor torque (Table 5); none for unlimited")
    brake_rate_limit: float | None = field(unit="N m/s", default=2e4, validator=optional(gt(0.0)),
                                           doc="rate limit of the brake torque (Table 5); none for unlimited")
    drive_regularisation: tuple[float, ...] = field(unit="-", default=(0.0, 0.0, 0.0), validator=weights3,
                                                    doc="weights r0, r1, r2 on the motor torque")
    brake_regularisation: tuple[float, ...] = field(unit="-", default=(0.0, 0.0, 0.0), validator=weights3,
                                                    doc="weights r0, r1, r2 on the brake torque")
    complementarity: float = field(unit="-", default=1e-3, validator=ge(0.0),
                                   doc="relaxation of Te*Tb = 0 (Eq. 39): -Te*Tb <= this * Te,max * Tb,max")
    exclusive_relaxed_start: bool | None = field(
        unit="-", default=None,
        doc="a cold start first solves the lap without Eq. (39), then with it, warm (default: with regeneration, "
            "where it takes half the iterations; without, it takes more: docs/solve-speed.md)")
    exclusive_at: str = field(unit="-", default="all", validator=one_of("mesh", "all"),
                              doc="where Eq. (39) holds: on the mesh values of the torques (between them they "
                                  "blend linearly) or at every collocation point")
    regeneration: bool = field(unit="-", default=False,
                               doc="the motor may brake (negative torque), recovering energy; the friction "
                                   "brakes add the rest")
    max_regen_torque: float | None = field(unit="N m", default=None, validator=optional(gt(0.0)),
                                           doc="largest braking motor torque (default: max_torque)")
    max_regen_power: float | None = field(unit="W", default=None, validator=optional(gt(0.0)),
                                          doc="largest braking motor power, mechanical (default: max_power)")
    max_charge_power: float | None = field(unit="W", default=None, validator=optional(gt(0.0)),
                                           doc="largest power the battery accepts at its terminals; none: "
                                               "limited by the motor only")
    efficiency: float = field(unit="-", default=0.93, validator=between(0.3, 1.0),
                              doc="motor and inverter efficiency, driving and regenerating (unless a map is given)")
    efficiency_speeds_rpm: tuple[float, ...] | None = field(unit="rpm", default=None, validator=_axis,
                                                            doc="motor speeds of the efficiency map's rows")
    efficiency_torques: tuple[float, ...] | None = field(unit="N m", default=None, validator=_axis,
                                                         doc="motor torques (magnitude) of the map's columns")
    efficiency_map: tuple[tuple[float, ...], ...] | None = field(
        unit="-", default=None, validator=_table,
        doc="motor and inverter efficiency at each speed (rows) and torque magnitude (columns); "
            "a smooth cubic B-spline through the table")
    internal_resistance: float = field(unit="ohm", default=0.0, validator=ge(0.0),
                                       doc="battery internal resistance: loss R (P / U)^2 on top of the "
                                           "terminal power")
    battery_voltage: float = field(unit="V", default=800.0, validator=gt(0.0),
                                   doc="battery open-circuit voltage U (for the internal-resistance loss)")
    energy_budget: float | None = field(unit="kWh", default=None, validator=optional(gt(0.0)),
                                        doc="largest net energy per lap taken from the battery")
    battery_energy: float | None = field(unit="kWh", default=None, validator=optional(gt(0.0)),
                                         doc="energy the battery can give from the lap's start: the energy used "
                                             "may never exceed it, anywhere in the lap")
    power_smoothing: float = field(unit="W", default=10000.0, validator=gt(0.0),
                                   doc="width of the smooth switch between driving and regenerating losses")

    def __attrs_post_init__(self):
        given = [x is not None for x in (self.efficiency_speeds_rpm, self.efficiency_torques, self.efficiency_map)]
        if any(given) and not all(given):
            raise ValueError("efficiency_speeds_rpm, efficiency_torques and efficiency_map go together: give all "
                             "three or none")
        if all(given):
            rows, cols = len(self.efficiency_speeds_rpm), len(self.efficiency_torques)
            if len(self.efficiency_map) != rows or any(len(r) != cols for r in self.efficiency_map):
                raise ValueError(f"efficiency_map must have {rows} rows (efficiency_speeds_rpm) of {cols} values "
                                 "(efficiency_torques)")
            if self.efficiency_speeds_rpm[-1] < self.max_speed_rpm or self.efficiency_torques[-1] < self.max_torque:
                raise ValueError("the efficiency map must cover the motor's speeds up to max_speed_rpm and torques "
                                 "up to max_torque")


class Electric4WD(Powertrain):
    """Motor torque Te (>= 0, or down to -max_regen_torque with regeneration) and total friction brake
    torque Tb <= 0, split by gamma_T and gamma_b (Eqs. 30-31)."""

    Config = Electric4WDConfig
    summary = "electric motor, single-speed gear, central differential, fixed torque split and brake balance"

    @property
    def max_speed(self) -> float:
        return self.config.max_speed_rpm * 2 * math.pi / 60

    @property
    def exclusive_relaxed_start(self) -> bool:
        """Whether a cold start solves the lap without Eq. (39) first (docs/solve-speed.md)."""
        c = self.config
        return c.regeneration if c.exclusive_relaxed_start is None else c.exclusive_relaxed_start

    @property
    def regen_torque(self) -> float:
        c = self.config
        return (c.max_torque if c.max_regen_torque is None else c.max_regen_torque) if c.regeneration else 0.0

    @property
    def regen_power(self) -> float:
        c = self.config
        return (c.max_power if c.max_regen_power is None else c.max_regen_power) if c.regeneration else 0.0

    @property
    def has_energy_state(self) -> bool:
        return self.config.energy_budget is not None or self.config.battery_energy is not None

    def controls(self) -> Sequence[VarSpec]:
        c = self.config
        return (VarSpec(name="Te", unit="N m", lower=-self.regen_torque, upper=c.max_torque, scale=c.max_torque / 2,
                        rate_limit=c.drive_rate_limit, regularisation=c.drive_regularisation,
                        description="motor torque"),
                VarSpec(name="Tb", unit="N m", lower=-c.max_brake_torque, upper=0.0, scale=c.max_brake_torque / 3,
                        rate_limit=c.brake_rate_limit, regularisation=c.brake_regularisation,
                        description="total brake torque (negative)"))

    def parameters(self) -> Sequence[ParamSpec]:
        out = []
        for name, p, doc in (("torque_split", self.config.torque_split, "drive torque fraction to the rear axle"),
                             ("brake_balance", self.config.brake_balance, "brake torque fraction to the front axle")):
            out.append(p.spec(name, "-", (0.0, 1.0), description=doc))
        return tuple(out)

    def demands(self, values: Mapping[str, Any]) -> Mapping[str, Any]:
        """drive = Te / max_torque (below 0 when regenerating), brake = -Tb / max_brake_torque."""
        c = self.config
        return {"drive": values["Te"] / c.max_torque, "brake": -values["Tb"] / c.max_brake_torque}

    def wheel_torques(self, values: Mapping[str, Any]) -> tuple[Any, Any, Any, Any]:
        te, tb = values["Te"], values["Tb"]
        g_t, g_b, g_g = values["torque_split"], values["brake_balance"], self.config.gear_ratio
        front = 0.5 * ((1 - g_t) * te * g_g + tb * g_b)  # Eq. (30)
        rear = 0.5 * (g_t * te * g_g + tb * (1 - g_b))  # Eq. (31)
        return front, front, rear, rear

    def motor_speed(self, values: Mapping[str, Any], wheel_speeds: Sequence[Any]) -> Any:
        """Motor speed behind a central differential of torque split gamma_T (power-consistent)."""
        g_t = values["torque_split"]
        front = 0.5 * (wheel_speeds[0] + wheel_speeds[1])
        rear = 0.5 * (wheel_speeds[2] + wheel_speeds[3])
        return self.config.gear_ratio * ((1 - g_t) * front + g_t * rear)

    def constraints(self, values: Mapping[str, Any], wheel_speeds: Sequence[Any]) -> Sequence[Constraint]:
        c = self.config
        w_e = self.motor_speed(values, wheel_speeds)
        te, tb = values["Te"], values["Tb"]
        cons = [Constraint(name="motor_power", expr=w_e * te - c.max_power,  # Eq. (37), and braking power
                           lower=-(self.regen_power + c.max_power) if c.regeneration else -math.inf,
                           scale=c.max_power),
                Constraint(name="motor_speed", expr=w_e - self.max_speed, scale=self.max_speed),  # Eq. (38)
                # Eq. (39) relaxed: Te >= 0 and Tb <= 0 make -Te*Tb >= 0; allow a sliver above zero. A braking
                # motor (Te < 0) makes it negative: regeneration and the friction brakes may act together
                Constraint(name="drive_brake_exclusive", expr=-te * tb / (c.max_torque * c.max_brake_torque),
                           upper=c.complementarity, scale=max(c.complementarity, 1e-6), points=c.exclusive_at,
                           homotopy=((-math.inf, math.inf),) if self.exclusive_relaxed_start else ())]
        if c.regeneration and c.max_charge_power is not None:
            cons.append(Constraint(name="charge_power", expr=self.terminal_power(values, wheel_speeds),
                                   lower=-c.max_charge_power, upper=math.inf, scale=c.max_charge_power))
        return tuple(cons)

    # -- energy: motor and inverter losses, battery terminal power ------------------------------

    def efficiency(self, w_e: Any, te: Any) -> Any:
        """Motor and inverter efficiency at motor speed ``w_e`` (rad/s) and torque ``te`` (N m)."""
        c = self.config
        if c.efficiency_map is None:
            return c.efficiency
        speeds = [x * 2 * math.pi / 60 for x in c.efficiency_speeds_rpm]
        values = np.array(c.efficiency_map, float)  # rows: speeds, columns: torques
        spline = ca.interpolant("efficiency", "bspline", [speeds, list(c.efficiency_torques)],
                                values.ravel(order="F").tolist())
        return spline(ca.vertcat(w_e, ca.sqrt(te ** 2 + 1.0)))

    def terminal_power(self, values: Mapping[str, Any], wheel_speeds: Sequence[Any]) -> Any:
        """Battery power at the terminals (W, > 0 discharging): P / eta driving, P eta regenerating.

        Written smoothly as a P + b |P| with a = (1/eta + eta)/2, b = (1/eta - eta)/2 and
        |P| ~ P tanh(P / power_smoothing), within 1e-4 of |P| beyond 5 smoothing widths (relative).
        """
        c = self.config
        w_e = self.motor_speed(values, wheel_speeds)
        p_m = w_e * values["Te"]
        eta = self.efficiency(w_e, values["Te"])
        a, b = 0.5 * (1 / eta + eta), 0.5 * (1 / eta - eta)
        return a * p_m + b * p_m * ca.tanh(p_m / c.power_smoothing)

    def battery_power(self, values: Mapping[str, Any], wheel_speeds: Sequence[Any]) -> tuple[Any, Any]:
        """(terminal power, internal loss R (P / U)^2), W: the battery's store gives their sum."""
        c = self.config
        p_t = self.terminal_power(values, wheel_speeds)
        return p_t, c.internal_resistance * (p_t / c.battery_voltage) ** 2

    def states(self) -> Sequence[StateSpec]:
        c = self.config
        if not self.has_energy_state:
            return ()
        v = self.context.vehicle
        eta_max = c.efficiency if c.efficiency_map is None else max(max(r) for r in c.efficiency_map)
        return (StateSpec(name="battery_energy_used", unit="J", scale=1e6, closure="free", start=0.0,
                          upper=math.inf if c.battery_energy is None else c.battery_energy * KWH,
                          end_upper=math.inf if c.energy_budget is None else c.energy_budget * KWH,
                          # any lap at least overcomes the rolling resistance of the car's weight
                          least_rise_per_metre=v.rolling_resistance * v.mass * v.gravity / eta_max,
                          bound_key="powertrain.energy_budget", display_scale=1 / KWH, display_unit="kWh",
                          description="net energy taken from the battery since the lap's start"),)

    def state_rates(self, values: Mapping[str, Any], wheel_speeds: Sequence[Any]) -> Mapping[str, Any]:
        if not self.has_energy_state:
            return {}
        p_t, loss = self.battery_power(values, wheel_speeds)
        return {"battery_energy_used": p_t + loss}

    def outputs(self, values: Mapping[str, Any], wheel_speeds: Sequence[Any]) -> Sequence[Output]:
        w_e = self.motor_speed(values, wheel_speeds)
        p_m = w_e * values["Te"]
        p_t, loss = self.battery_power(values, wheel_speeds)
        brakes = self.wheel_torques({**values, "Te": 0.0})
        p_brake = sum(-t * w for t, w in zip(brakes, wheel_speeds))
        return (Output(name="motor_speed", expr=w_e, unit="rad/s", description="motor speed"),
                Output(name="motor_power", expr=p_m, unit="W", integrate=True,
                       description="motor power, mechanical (< 0 regenerating)"),
                Output(name="battery_power", expr=p_t + loss, unit="W", integrate=True,
                       description="power taken from the battery's store (terminal power and internal loss)"),
                Output(name="battery_terminal_power", expr=p_t, unit="W", integrate=True,
                       description="battery power at its terminals (< 0 charging)"),
                Output(name="powertrain_loss", expr=p_t + loss - p_m, unit="W", integrate=True,
                       description="motor, inverter and battery losses"),
                Output(name="friction_brake_power", expr=p_brake, unit="W", integrate=True,
                       description="power dissipated by the friction brakes"))

    def summaries(self) -> Sequence[Summary]:
        """The lap's energy at the battery, in kWh: drawn while discharging, recovered by
        regeneration, net; the losses, the motor's net work and what the friction brakes dissipate."""
        kwh = 1 / KWH
        return (Summary(name="energy_drawn", channel="battery_power", take="positive", unit="kWh", scale=kwh,
                        label="energy drawn", description="energy drawn from the battery (discharging)"),
                Summary(name="energy_recovered", channel="battery_power", take="negative", unit="kWh", scale=-kwh,
                        label="energy recovered", description="energy returned to the battery (regeneration)"),
                Summary(name="energy_net", channel="battery_power", take="net", unit="kWh", scale=kwh,
                        label="net energy", description="net energy taken from the battery, drawn - recovered"),
                Summary(name="losses", channel="powertrain_loss", take="net", unit="kWh", scale=kwh,
                        label="losses", description="motor, inverter and battery losses"),
                Summary(name="motor_work", channel="motor_power", take="net", unit="kWh", scale=kwh,
                        label="motor work", description="net mechanical work of the motor"),
                Summary(name="friction_brakes", channel="friction_brake_power", take="net", unit="kWh", scale=kwh,
                        label="friction brakes", description="energy dissipated by the friction brakes"),
                Summary(name="terminal_energy", channel="battery_terminal_power", take="net", unit="kWh",
                        scale=kwh, label="at the terminals", description="net energy at the battery's terminals"))

    def max_drive_torque(self, wheel_speed: np.ndarray, params: Mapping[str, float]) -> np.ndarray:
        c = self.config
        w_e = np.maximum(np.asarray(wheel_speed, float) * c.gear_ratio, 1e-6)
        te = np.minimum(c.max_torque, c.max_power / w_e)
        return np.where(w_e < self.max_speed, te * c.gear_ratio, 0.0)

    def guess_controls(self, total_torque: np.ndarray, params: Mapping[str, float]) -> dict[str, np.ndarray]:
        t = np.asarray(total_torque, float)
        c = self.config
        return {"Te": np.clip(t, 0.0, None) / c.gear_ratio, "Tb": np.clip(t, -c.max_brake_torque, 0.0)}


@hookimpl
def aerokit_register_powertrains(registry):
    """Register the ``electric_4wd`` powertrain."""
    registry.add_powertrain("electric_4wd", Electric4WD)
