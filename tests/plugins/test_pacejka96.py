"""Pacejka '96 (Eqs. 11-14) against hand-checkable numbers."""

import math

import attrs
import casadi as ca
import numpy as np
import pytest

from aerokit import magic_formula_peak
from aerokit.core.config.load import load_config
from aerokit.plugins.pacejka96 import Pacejka96
from tests.conftest import CONFIGS


@pytest.fixture
def tyre(plugins):
    cfg = load_config(CONFIGS / "quickstart.toml", plugins.registry)
    return Pacejka96(name="tyre", config=cfg.tyre.config, context=None)


def _forces(tyre, sr, sa, fz):
    fx, fy = tyre.forces(ca.DM(sr), ca.DM(sa), ca.DM(fz))
    return float(fx), float(fy)


def test_friction_is_mu0_at_the_nominal_load_and_falls_with_load(tyre):
    assert float(tyre.friction(4905.0)) == pytest.approx(1.41)
    # Eq. (14): mu = 1.41 - 0.6 (Fz - 4905) / 4905
    assert float(tyre.friction(2 * 4905.0)) == pytest.approx(1.41 - 0.6)
    assert float(tyre.friction(3000.0)) == pytest.approx(1.41 + 0.6 * 1905 / 4905)


def test_valid_loads_end_at_twice_the_nominal_load_and_never_beyond_zero_friction(tyre):
    lo, hi = tyre.load_range()
    assert lo == 0.0 and hi == pytest.approx(2 * 4905.0)  # the fit's default range: up to twice Fz0
    assert float(tyre.friction(hi)) == pytest.approx(1.41 - 0.6)  # Eq. (14) still well above zero there
    zero = 4905.0 * (1 + 1.41 / 0.6)  # Eq. (14): mu = 0 at 16.43 kN
    assert float(tyre.friction(zero)) == pytest.approx(0.0, abs=1e-12)
    wide = Pacejka96(name="t", config=attrs.evolve(tyre.config, max_load=30000.0), context=None)
    assert wide.load_range() == (0.0, pytest.approx(zero))  # a wider max_load is capped at zero friction
    narrow = Pacejka96(name="t", config=attrs.evolve(tyre.config, max_load=7000.0), context=None)
    assert narrow.load_range() == (0.0, 7000.0)
    rising = Pacejka96(name="t", config=attrs.evolve(tyre.config, PD2=0.1), context=None)
    assert rising.load_range() == (0.0, 2 * 4905.0)


@pytest.mark.parametrize("fz", [2000.0, 4905.0, 8000.0])
def test_peak_force_is_mu_times_load_at_the_peak_slip(tyre, fz):
    sr_peak, sa_peak = tyre.peak_slip()
    mu = float(tyre.friction(fz))
    fx, _ = _forces(tyre, sr_peak, 0.0, fz)
    _, fy = _forces(tyre, 0.0, sa_peak, fz)
    assert fx == pytest.approx(mu * fz, rel=1e-9)
    assert fy == pytest.approx(mu * fz, rel=1e-9)
    # and it is the maximum: nearby slips give less
    for ds in (-0.02, 0.02):
        assert _forces(tyre, sr_peak + ds, 0.0, fz)[0] < fx
        assert _forces(tyre, 0.0, sa_peak + ds, fz)[1] < fy


def test_peak_slip_by_hand():
    # C atan(phi) = pi/2 with phi = Bx - E(Bx - atan Bx): for B=6, C=2.5, E=0.5, phi = tan(pi/5)
    x = magic_formula_peak(6.0, 2.5, 0.5)
    bx = 6 * x
    assert bx - 0.5 * (bx - math.atan(bx)) == pytest.approx(math.tan(math.pi / 5))


def test_forces_are_odd_and_zero_at_zero_slip(tyre):
    assert _forces(tyre, 0.0, 0.0, 4000.0) == (0.0, 0.0)
    for s in (0.03, 0.1, 0.3):
        assert _forces(tyre, -s, -s, 4000.0) == pytest.approx(tuple(-f for f in _forces(tyre, s, s, 4000.0)))


def test_friction_circle_is_eq_40_without_division(tyre):
    forces = Pacejka96(name="t", config=attrs.evolve(tyre.config, grip_limit="forces"), context=None)
    fx, fy, fz = ca.SX.sym("fx"), ca.SX.sym("fy"), ca.SX.sym("fz")
    (c,) = forces.grip_constraints(fx, fy, fz)
    f = ca.Function("g", [fx, fy, fz], [c.expr / c.scale])
    for args in [(3000.0, 4000.0, 4000.0), (0.0, 100.0, 6000.0)]:
        mu = float(tyre.friction(args[2]))
        eq40 = (args[0] ** 2 + args[1] ** 2) / args[2] ** 2 - mu ** 2
        assert np.sign(float(f(*args))) == np.sign(eq40)
        assert float(f(*args)) == pytest.approx(eq40 * args[2] ** 2 / 4905.0 ** 2)


def test_grip_limit_on_the_angles_is_the_friction_circle_within_the_peaks(tyre):
    """|phi_x| + |phi_y| <= pi/2 holds exactly where Fx^2 + Fy^2 <= (mu Fz)^2, for slips below their peaks."""
    angles = Pacejka96(name="t", config=attrs.evolve(tyre.config, grip_limit="angles"), context=None)
    assert angles.grip_constraints(ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("z")) == ()
    sr, sa, fz = ca.SX.sym("sr"), ca.SX.sym("sa"), ca.SX.sym("fz")
    rows = angles.slip_constraints(sr, sa, fz)
    assert [c.name for c in rows] == ["grip_sum", "grip_difference"]
    g = ca.Function("g", [sr, sa, fz], [ca.vertcat(*[c.expr for c in rows])])
    sr_peak, sa_peak = tyre.peak_slip()
    # at a pure-slip peak the angle is pi/2 exactly: the row is active there, as the circle is
    assert np.asarray(g(sr_peak, 0.0, 4000.0)).ravel() == pytest.approx([math.pi / 2, math.pi / 2])
    rng = np.random.default_rng(7)
    agree = 0
    for x, y in rng.uniform(-1.0, 1.0, (400, 2)):
        s, a, load = x * sr_peak, y * sa_peak, 4000.0
        fx, fy = _forces(tyre, s, a, load)
        circle = fx ** 2 + fy ** 2 <= (float(tyre.friction(load)) * load) ** 2
        v = np.asarray(g(s, a, load)).ravel()
        diamond = bool(np.all(np.abs(v) <= math.pi / 2))
        assert circle == diamond, (s, a)
        agree += circle
    assert 0 < agree < 400  # both inside and outside points were tried
    # and beyond a peak the angle exceeds pi/2: the diamond also keeps each slip below its peak
    assert float(g(1.05 * sr_peak, 0.0, 4000.0)[0]) > math.pi / 2


def test_grip_limit_on_the_angles_needs_the_slip_limits(tyre):
    with pytest.raises(ValueError, match="limit_slip_to_peak"):
        attrs.evolve(tyre.config, grip_limit="angles", limit_slip_to_peak=False)
