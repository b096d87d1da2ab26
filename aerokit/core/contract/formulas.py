"""Formulas that several plugins use, written once: the magic formula of the tyre (paper Eqs.
11-12) and the slip at which it peaks. Exported by :mod:`aerokit` for plugin authors."""

from __future__ import annotations

import math
from typing import Any

import casadi as ca


def magic_formula_angle(B: float, C: float, E: float, x: Any) -> Any:
    """The argument of the sine in Eqs. (11)-(12), C atan(Bx - E(Bx - atan(Bx))) (rad).

    It rises monotonically with the slip ``x`` and is pi/2 at the force peak
    (:func:`magic_formula_peak`), so a limit on it is a limit on the slip.
    """
    bx = B * x
    return C * ca.atan(bx - E * (bx - ca.atan(bx)))


def magic_formula(B: float, C: float, E: float, D: Any, x: Any) -> Any:
    """Eqs. (11)-(12): D sin(C atan(Bx - E(Bx - atan(Bx)))), a CasADi expression of the slip ``x``.

    ``B`` stiffness, ``C`` shape and ``E`` curvature factor (numbers); ``D`` the peak force (an
    expression, e.g. mu(Fz) Fz, Eq. 13).
    """
    return D * ca.sin(magic_formula_angle(B, C, E, x))


def magic_formula_peak(B: float, C: float, E: float) -> float:
    """The slip at which :func:`magic_formula` peaks: C atan(phi) = pi/2, i.e. phi(x) = tan(pi/2C),
    solved by Newton's method (numbers in, a number out; needs C > 1 and E <= 1)."""
    target = math.tan(math.pi / (2 * C))
    x = target / B
    for _ in range(50):
        bx = B * x
        phi = bx - E * (bx - math.atan(bx))
        dphi = B * (1 - E) + E * B / (1 + bx * bx)
        step = (phi - target) / dphi
        x -= step
        if abs(step) < 1e-14:
            break
    return x
