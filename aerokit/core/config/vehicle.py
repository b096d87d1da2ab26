"""Chassis configuration: the fixed vehicle parameters of Table 1 and the driver's steering.

The values themselves ship in ``configs/cars/*.toml``; this class only says what is needed,
in which unit, and what is allowed.
"""

from __future__ import annotations

import math

import attrs

from ..contract.fields import Param, between, field, ge, gt, one_of, optional, weights3


@attrs.frozen(kw_only=True)
class SteeringConfig:
    """Road-wheel steering angle delta (a control) and its limits (Table 5)."""

    max_angle: float = field(unit="rad", doc="largest road-wheel steering angle either way",
                             validator=[gt(0.0), between(0.0, 1.2)])
    rate_limit: float = field(unit="rad/s", doc="largest steering rate (Table 5: 0.1)", validator=gt(0.0))
    regularisation: tuple[float, ...] = field(unit="-", doc="weights r0, r1, r2 of Eq. (43) (Table 5: 0, 10, 15)",
                                              validator=weights3, default=(0.0, 10.0, 15.0))
    homotopy_rate_limit: tuple[float, ...] = field(scalar_ok=True,
        unit="rad/s", default=(), converter=lambda x: (x,) if isinstance(x, (int, float)) else tuple(x),
        doc="relaxed steering rate limits solved first, in order, each warm-starting the next ([] to skip)")
    fallback_rate_limit: float | None = field(
        unit="rad/s", default=1.0, validator=optional(gt(0.0)),
        doc="if a direct cold solve fails: solve with this relaxed limit first, then with rate_limit")


@attrs.frozen(kw_only=True)
class LoadTransferConfig:
    """How longitudinal and lateral load transfer are computed (Eqs. 20-24, 41-42)."""

    model: str = field(unit="-", default="moment_balance", validator=one_of("moment_balance", "paper"),
                       doc="'moment_balance' (aero forces at their heights, inertia at the COG) or "
                           "'paper' (Eqs. 20-21 as printed)")
    regularisation: tuple[float, ...] = field(unit="-", default=(0.0, 0.0, 1.0), validator=weights3,
                                              doc="weights r0, r1, r2 on the longitudinal load transfer (Table 5)")
    reg_unit: float = field(unit="N", default=1000.0, validator=gt(0.0),
                            doc="load transfer is divided by this before the regularisation weights apply")


@attrs.frozen(kw_only=True)
class VehicleConfig:
    """Vehicle parameters (paper Table 1) plus the few the paper leaves open."""

    name: str = field(unit="-", doc="a label for reports", default="vehicle")
    length: float = field(unit="m", doc="overall length L", validator=gt(0.0))
    width: float = field(unit="m", doc="overall width W (sets the track-edge margin)", validator=gt(0.0))
    height: float = field(unit="m", doc="overall height H", validator=gt(0.0))
    frontal_area: float = field(unit="m^2", doc="reference frontal area A_ref", validator=gt(0.0))
    ride_height: float = field(unit="m", doc="ride height h_0", validator=ge(0.0))
    mass: float = field(unit="kg", doc="total mass m", validator=gt(0.0))
    sprung_mass: float = field(unit="kg", doc="sprung mass m_s", validator=gt(0.0))
    unsprung_mass_front: float = field(unit="kg", doc="front unsprung mass m_u,f (axle)", validator=ge(0.0))
    unsprung_mass_rear: float = field(unit="kg", doc="rear unsprung mass m_u,r (axle)", validator=ge(0.0))
    yaw_inertia: float = field(unit="kg m^2", doc="yaw moment of inertia I_z", validator=gt(0.0))
    wheelbase: float = field(unit="m", doc="wheelbase l", validator=gt(0.0))
    lf: float = field(unit="m", doc="front axle to COG l_f", validator=gt(0.0))
    lr: float = field(unit="m", doc="rear axle to COG l_r", validator=gt(0.0))
    track_width: float = field(unit="m", doc="track width t_w", validator=gt(0.0))
    h_cog: float = field(unit="m", doc="height of the centre of gravity h_COG", validator=gt(0.0))
    h_unsprung_front: float = field(unit="m", doc="height of the front unsprung mass h_u,f", validator=ge(0.0))
    h_unsprung_rear: float = field(unit="m", doc="height of the rear unsprung mass h_u,r", validator=ge(0.0))
    h_roll_centre_front: float = field(unit="m", doc="front roll-centre height h_f", validator=ge(0.0))
    h_roll_centre_rear: float = field(unit="m", doc="rear roll-centre height h_r", validator=ge(0.0))
    h_rw: float = field(unit="m", doc="rear-wing height h_RW (default height of device drag and side force)",
                        validator=gt(0.0))
    roll_axis_distance: float = field(unit="m", doc="distance d between COG and roll axis", validator=ge(0.0))
    wheel_radius: float = field(unit="m", doc="wheel radius R_w", validator=gt(0.0))
    wheel_inertia: float = field(unit="kg m^2", doc="wheel rotational inertia I_w", validator=gt(0.0))
    roll_stiffness: float = field(unit="N m/rad", doc="total roll stiffness k_phi", validator=gt(0.0))
    roll_stiffness_split: Param = field(unit="-", range=(0.0, 1.0),
                                        doc="fraction of roll stiffness at the rear axle, gamma_kphi")
    rolling_resistance: float = field(unit="-", doc="rolling-resistance coefficient C_f of Eq. (19)",
                                      validator=between(0.0, 0.1))
    air_density: float = field(unit="kg/m^3", doc="air density rho", validator=gt(0.0))
    gravity: float = field(unit="m/s^2", doc="gravitational acceleration g", default=9.81, validator=gt(0.0))
    edge_margin: float = field(unit="m", default=0.0, validator=ge(0.0),
                               doc="extra distance kept from the track edges beyond half the width")
    min_wheel_load: float = field(unit="N", default=100.0, validator=ge(0.0),
                                  doc="vertical load each tyre must keep (no wheel lift)")
    steering: SteeringConfig = field(doc="steering limits")
    load_transfer: LoadTransferConfig = field(doc="load-transfer model", factory=LoadTransferConfig)

    def __attrs_post_init__(self):
        problems = []
        total = self.sprung_mass + self.unsprung_mass_front + self.unsprung_mass_rear
        if not math.isclose(total, self.mass, rel_tol=1e-3):
            problems.append(f"mass ({self.mass:g} kg) must equal sprung_mass + unsprung_mass_front + "
                            f"unsprung_mass_rear ({total:g} kg)")
        if not math.isclose(self.lf + self.lr, self.wheelbase, rel_tol=1e-3):
            problems.append(f"lf + lr ({self.lf + self.lr:g} m) must equal wheelbase ({self.wheelbase:g} m)")
        if self.roll_stiffness <= self.sprung_mass * self.gravity * self.roll_axis_distance:
            problems.append("roll_stiffness must exceed sprung_mass * gravity * roll_axis_distance "
                            "(otherwise the body rolls over, Eqs. 23-24)")
        if problems:
            raise ValueError("; ".join(problems))
