"""The combined-slip tyre: contract, pure-slip identity with pacejka96, bounded resultant."""

import math

import casadi as ca
import numpy as np
import pytest

from aerokit.testing import build, check_tyre

pytest.importorskip("aerokit_tyre_combined", reason="install plugins_contrib/aerokit-tyre-combined")
from aerokit_tyre_combined import PacejkaCombined  # noqa: E402

TABLE3 = {"Fz0": 4905.0, "mu0": 1.41, "PD2": -0.6, "Bx": 6.0, "Cx": 2.3, "Ex": 0.9, "By": 6.0, "Cy": 2.5, "Ey": 0.5}


def _f(tyre):
    s, a, z = ca.SX.sym("s"), ca.SX.sym("a"), ca.SX.sym("z")
    return ca.Function("f", [s, a, z], list(tyre.forces(s, a, z)))


def test_contract():
    check_tyre(PacejkaCombined, TABLE3)


def test_pure_slip_matches_pacejka96():
    from aerokit.plugins.pacejka96 import Pacejka96

    comb, pure = _f(build(PacejkaCombined, TABLE3)), _f(build(Pacejka96, TABLE3))
    for s in (0.02, 0.1, 0.3):
        assert float(comb(s, 0.0, 4000.0)[0]) == pytest.approx(float(pure(s, 0.0, 4000.0)[0]), rel=1e-3)
        assert float(comb(0.0, s, 4000.0)[1]) == pytest.approx(float(pure(0.0, s, 4000.0)[1]), rel=1e-3)


def test_resultant_never_exceeds_mu_fz():
    tyre = build(PacejkaCombined, TABLE3)
    f = _f(tyre)
    for fz in (2000.0, 6000.0):
        mu = float(tyre.friction(fz))
        for s in np.linspace(-0.4, 0.4, 9):
            for a in np.linspace(-0.4, 0.4, 9):
                fx, fy = (float(v) for v in f(s, a, fz))
                assert math.hypot(fx, fy) <= mu * fz * (1 + 1e-9)
    assert tyre.grip_constraints(ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("z")) == ()
