"""Pacejka '96 pure-slip tyre with load-dependent friction (paper Eqs. 11-14, Table 3)."""

from __future__ import annotations

import math
from typing import Any

import attrs

from aerokit import Constraint, Tyre, hookimpl, magic_formula, magic_formula_angle, magic_formula_peak
from aerokit.config import field, gt, one_of, optional


@attrs.frozen(kw_only=True)
class Pacejka96Config:
    Fz0: float = field(unit="N", doc="nominal load F_z0", validator=gt(0.0))
    mu0: float = field(unit="-", doc="friction coefficient at the nominal load", validator=gt(0.0))
    PD2: float = field(unit="-", doc="variation of friction with load")
    Bx: float = field(unit="-", doc="stiffness factor, longitudinal", validator=gt(0.0))
    Cx: float = field(unit="-", doc="shape factor, longitudinal", validator=gt(1.0))
    Ex: float = field(unit="-", doc="curvature factor, longitudinal")
    By: float = field(unit="1/rad", doc="stiffness factor, lateral", validator=gt(0.0))
    Cy: float = field(unit="-", doc="shape factor, lateral", validator=gt(1.0))
    Ey: float = field(unit="-", doc="curvature factor, lateral")
    limit_slip_to_peak: bool = field(default=False,
                                     doc="keep slip ratio and slip angle within the peaks of their force curves")
    max_load: float | None = field(unit="N", default=None, validator=optional(gt(0.0)),
                                   doc="highest vertical load the fit is valid at, like FZMAX of a tyre property "
                                       "file (default: twice Fz0); never beyond the load at which Eq. (14) makes "
                                       "the friction coefficient zero")
    slip_limit_points: str = field(default="all", validator=one_of("interval", "all"),
                                   doc="where the slip limits of grip_limit = 'forces' hold: once per interval "
                                       "(a guard, the middle collocation point) or at every collocation point")
    grip_limit: str = field(default="forces", validator=one_of("forces", "angles"),
                            doc="how Eq. (40) is written: on the forces, Fx^2 + Fy^2 <= (mu Fz)^2, or on the "
                                "magic formula's angles, |phi_x| + |phi_y| <= pi/2 (the same set when the slips "
                                "stay below their peaks; needs limit_slip_to_peak)")

    def __attrs_post_init__(self):
        if self.Ex > 1 or self.Ey > 1:
            raise ValueError("curvature factors Ex and Ey must be <= 1 (the curve would fold over)")
        if self.grip_limit == "angles" and not self.limit_slip_to_peak:
            raise ValueError("grip_limit = 'angles' is the friction circle only while the slips stay below their "
                             "peaks: set limit_slip_to_peak = true, or grip_limit = 'forces'")


class Pacejka96(Tyre):
    """Pacejka '96 with D = mu(Fz) Fz; combined slip limited by the friction circle of Eq. (40)."""

    Config = Pacejka96Config
    summary = "Pacejka '96 pure-slip tyre, load-dependent friction, friction-circle grip limit"

    def friction(self, fz: Any) -> Any:
        c = self.config
        return c.mu0 + c.PD2 * (fz - c.Fz0) / c.Fz0  # Eq. (14)

    def forces(self, slip_ratio: Any, slip_angle: Any, fz: Any) -> tuple[Any, Any]:
        c = self.config
        d = self.friction(fz) * fz  # Eq. (13)
        fx = magic_formula(c.Bx, c.Cx, c.Ex, d, slip_ratio)  # Eq. (11), aerokit.magic_formula
        fy = magic_formula(c.By, c.Cy, c.Ey, d, slip_angle)  # Eq. (12)
        return fx, fy

    def grip_constraints(self, fx: Any, fy: Any, fz: Any):
        if self.config.grip_limit == "angles":
            return ()  # Eq. (40) is held on the slips' angles (slip_constraints)
        return super().grip_constraints(fx, fy, fz)

    def slip_constraints(self, slip_ratio: Any, slip_angle: Any, fz: Any):
        c = self.config
        if c.grip_limit == "angles":
            # Eq. (40) with Eqs. (11)-(13): Fx = D sin(phi_x), Fy = D sin(phi_y) with the same D, so
            # Fx^2 + Fy^2 <= D^2 is sin^2 phi_x <= cos^2 phi_y, i.e. |phi_x| + |phi_y| <= pi/2 for
            # |phi| <= pi/2; that diamond also keeps each slip below its peak. Written on the angles its
            # rows keep their gradient at the pure-slip peaks, where the force form's vanishes
            # (docs/modelling-choices.md)
            phi_x = magic_formula_angle(c.Bx, c.Cx, c.Ex, slip_ratio)
            phi_y = magic_formula_angle(c.By, c.Cy, c.Ey, slip_angle)
            half_pi = 0.5 * math.pi
            return (Constraint(name="grip_sum", expr=phi_x + phi_y, lower=-half_pi, upper=half_pi, scale=half_pi),
                    Constraint(name="grip_difference", expr=phi_x - phi_y, lower=-half_pi, upper=half_pi,
                               scale=half_pi))
        if not c.limit_slip_to_peak:
            return ()
        s_peak, a_peak = self.peak_slip()
        # they keep the iterates on the rising side of the force curves and are hardly ever active at
        # the optimum; as guards ("interval") an iteration is cheaper but more are needed
        # (BENCHMARKS.md, path constraints, has the figures)
        pts = self.config.slip_limit_points
        return (Constraint(name="slip_ratio_peak", expr=slip_ratio, lower=-s_peak, upper=s_peak, scale=s_peak,
                           points=pts),
                Constraint(name="slip_angle_peak", expr=slip_angle, lower=-a_peak, upper=a_peak, scale=a_peak,
                           points=pts))

    def nominal_load(self) -> float:
        return self.config.Fz0

    def load_range(self) -> tuple[float, float]:
        """Positive loads up to ``max_load`` (twice Fz0 unless set), capped where Eq. (14)'s friction is zero.

        Tyre data are measured up to about twice the nominal load, so that is where the fit is
        trusted by default. With PD2 < 0 the friction coefficient mu0 + PD2 (Fz - Fz0) / Fz0 reaches
        zero at Fz0 (1 - mu0 / PD2): no load beyond that can be valid, whatever ``max_load`` says.
        """
        c = self.config
        top = 2.0 * c.Fz0 if c.max_load is None else c.max_load
        if c.PD2 < 0:
            top = min(top, c.Fz0 * (1.0 - c.mu0 / c.PD2))
        return 0.0, top

    def peak_slip(self) -> tuple[float, float]:
        c = self.config
        return magic_formula_peak(c.Bx, c.Cx, c.Ex), magic_formula_peak(c.By, c.Cy, c.Ey)


@hookimpl
def aerokit_register_tyres(registry):
    """Register the ``pacejka96`` tyre."""
    registry.add_tyre("pacejka96", Pacejka96)
