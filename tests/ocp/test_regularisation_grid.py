"""Eq. (43) on different grids: with a reference step the regulariser is a per-metre integral (one
problem on every grid, which a grid study needs); as a plain sum it grows with the number of
intervals."""

import math

import numpy as np
import pytest

from aerokit.core.ocp.build import build_problem
from tests.conftest import quickstart_config


def _regulariser(prob) -> float:
    """Eq. (43)'s value for smooth periodic control and algebraic profiles (one period per lap)."""
    lay = prob.layout
    L = prob.mesh.length

    def wave(s, amp):
        return amp * np.sin(2 * math.pi * s / L) + 0.3 * amp * np.cos(4 * math.pi * s / L)

    x = np.zeros((lay.nx, lay.N))
    xc = np.zeros((lay.d, lay.nx, lay.N))
    z = np.stack([np.vstack([wave(prob.s_colloc[j], 1000.0) for _ in range(lay.nz)]) for j in range(lay.d)])
    u = np.vstack([wave(prob.s_mesh[:-1], 0.1) for _ in range(lay.nu)])
    p = np.zeros(lay.n_params)
    w = lay.pack(x, xc, z, u, p) / prob.scale
    qw = np.asarray(prob.structured.quadratic @ w).reshape(-1)
    return float(qw @ qw)


@pytest.mark.parametrize("ref", [10.0, 0.0])
def test_regulariser_per_metre_or_per_interval(tmp_path, session_plugins, ref):
    body = f"reg_reference_step = {ref}\n"  # appended to the [grid] table
    coarse = build_problem(quickstart_config(tmp_path, session_plugins, "c", body, step=10.0), session_plugins)
    fine = build_problem(quickstart_config(tmp_path, session_plugins, "f", body, step=5.0), session_plugins)
    r10, r5 = _regulariser(coarse), _regulariser(fine)
    assert r10 > 0
    # halving the step: the same integral (ratio 1), or twice the terms of a plain sum (ratio 2);
    # the finite differences of a smooth profile agree to O(h^2) between the grids
    expected = 1.0 if ref > 0 else coarse.mesh.step / fine.mesh.step
    assert r5 / r10 == pytest.approx(expected, rel=0.02)


def test_reference_step_leaves_the_printed_sum_at_that_step(tmp_path, session_plugins):
    """At step == reg_reference_step the weights are Eq. (43) as printed (the plain sum)."""
    step = 10.0
    a = build_problem(quickstart_config(tmp_path, session_plugins, "a", "reg_reference_step = 0.0\n", step=step),
                      session_plugins)
    b = build_problem(quickstart_config(tmp_path, session_plugins, "b", f"reg_reference_step = {a.mesh.step!r}\n", step=step),
                      session_plugins)
    assert _regulariser(b) == pytest.approx(_regulariser(a), rel=1e-12)
