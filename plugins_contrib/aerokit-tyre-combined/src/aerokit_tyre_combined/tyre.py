"""Combined slip by the similarity method, on the same Pacejka '96 coefficients as the built-in.

Each slip is normalised by its peak value, sigma_x = s / s_peak, sigma_y = alpha / alpha_peak;
the combined slip sigma = |(sigma_x, sigma_y)| drives each magic-formula curve at the same
relative position, and the resultant is split along the slip vector:

    Fx = (sigma_x / sigma) * MF_x(sigma * s_peak),  Fy = (sigma_y / sigma) * MF_y(sigma * alpha_peak)

so pure slip gives exactly the Pacejka '96 curves and |F| never exceeds mu Fz: the grip limit is
built into the force law and no friction-circle constraint is added (Eq. 40 is not used). Unlike
the friction circle, a tyre sliding in one direction loses force in the other, which costs lap time
where the car brakes or drives while cornering.

Uses only aerokit's public API (``aerokit.Tyre``, ``aerokit.magic_formula`` and
``magic_formula_peak``, ``aerokit.config``).
"""

from __future__ import annotations

from typing import Any

import attrs
import casadi as ca

from aerokit import Tyre, magic_formula, magic_formula_peak
from aerokit.config import field, gt

_EPS = 1e-4  # smooths |sigma| at zero slip (derivatives stay finite)


@attrs.frozen(kw_only=True)
class PacejkaCombinedConfig:
    Fz0: float = field(unit="N", doc="nominal load F_z0", validator=gt(0.0))
    mu0: float = field(unit="-", doc="friction coefficient at the nominal load", validator=gt(0.0))
    PD2: float = field(unit="-", doc="variation of friction with load")
    Bx: float = field(unit="-", doc="stiffness factor, longitudinal", validator=gt(0.0))
    Cx: float = field(unit="-", doc="shape factor, longitudinal", validator=gt(1.0))
    Ex: float = field(unit="-", doc="curvature factor, longitudinal")
    By: float = field(unit="1/rad", doc="stiffness factor, lateral", validator=gt(0.0))
    Cy: float = field(unit="-", doc="shape factor, lateral", validator=gt(1.0))
    Ey: float = field(unit="-", doc="curvature factor, lateral")


class PacejkaCombined(Tyre):
    Config = PacejkaCombinedConfig
    summary = "Pacejka '96 with combined slip by the similarity method (no friction circle needed)"

    def __init__(self, *, name, config, context):
        super().__init__(name=name, config=config, context=context)
        c = config
        self._sx = magic_formula_peak(c.Bx, c.Cx, c.Ex)
        self._sy = magic_formula_peak(c.By, c.Cy, c.Ey)

    def friction(self, fz: Any) -> Any:
        c = self.config
        return c.mu0 + c.PD2 * (fz - c.Fz0) / c.Fz0

    def forces(self, slip_ratio: Any, slip_angle: Any, fz: Any) -> tuple[Any, Any]:
        c = self.config
        d = self.friction(fz) * fz
        nx, ny = slip_ratio / self._sx, slip_angle / self._sy
        sigma = ca.sqrt(nx ** 2 + ny ** 2 + _EPS ** 2)
        fx = nx / sigma * magic_formula(c.Bx, c.Cx, c.Ex, d, sigma * self._sx)
        fy = ny / sigma * magic_formula(c.By, c.Cy, c.Ey, d, sigma * self._sy)
        return fx, fy

    def grip_constraints(self, fx, fy, fz):
        return ()  # the force law itself never exceeds mu Fz

    def nominal_load(self) -> float:
        return self.config.Fz0

    def peak_slip(self) -> tuple[float, float]:
        return self._sx, self._sy
