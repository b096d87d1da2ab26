"""The DRS flap keeps aerokit's plugin contract and is found through its entry point."""

import casadi as ca
import numpy as np
import pytest

from aerokit.testing import build, check_device

pytest.importorskip("aerokit_drs", reason="install plugins_contrib/aerokit-drs to run its tests")
from aerokit_drs import DRSFlap  # noqa: E402

ZONES = {"zones": [[0.0, 500.0], [900.0, 1000.0]]}


def test_contract():
    check_device(DRSFlap, ZONES, symmetric=True)
    check_device(DRSFlap, {**ZONES, "max_lateral_acceleration": 8.0}, symmetric=True)


def test_open_flap_cuts_drag_and_rear_downforce():
    dev = build(DRSFlap, ZONES)
    o = ca.SX.sym("o")
    c = dev.aero({"open": o})
    f = ca.Function("f", [o], [c.CD, c.CL_rear])
    cd, cl = (float(v) for v in f(1.0))
    assert cd == pytest.approx(-0.045) and cl == pytest.approx(0.08)
    assert [float(v) for v in f(0.0)] == [0.0, 0.0]


def test_flap_is_allowed_only_in_its_zones():
    dev = build(DRSFlap, ZONES)
    s = ca.SX.sym("s")
    f = ca.Function("f", [s], [dev.allowed(s)])
    assert [float(f(x)) for x in (100.0, 499.0, 600.0, 950.0, 1200.0)] == [1, 1, 0, 1, 0]


def test_bad_zone_is_reported():
    from aerokit import ConfigError

    with pytest.raises(ConfigError, match="start < end"):
        build(DRSFlap, {"zones": [[500.0, 100.0]]})


def test_registered_through_its_entry_point():
    from importlib.metadata import entry_points

    eps = [ep for ep in entry_points(group="aerokit") if ep.name == "drs_flap"]
    assert len(eps) == 1 and eps[0].dist.name == "aerokit-drs"
    assert eps[0].load().DRSFlap is DRSFlap
