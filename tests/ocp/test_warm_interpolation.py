"""A solution interpolated onto another grid (aerokit run --init, grid studies): values carried over
distance, the vector inside the new bounds, and the lap it describes still the old lap."""

import numpy as np
import pytest

from aerokit.core.ocp.build import build_problem
from aerokit.core.ocp.sample import sample_solution
from aerokit.core.studies.run import run
from aerokit.core.ocp.warmstart import warm_start_vector
from tests.conftest import quickstart_config


def _cfg(tmp_path, plugins, step):
    return quickstart_config(tmp_path, plugins, f"s{step:g}", step=step)


def test_solution_interpolated_onto_a_finer_grid(tmp_path, session_plugins):
    coarse = run(_cfg(tmp_path, session_plugins, 20.0), session_plugins)
    fine = build_problem(_cfg(tmp_path, session_plugins, 10.0), session_plugins)
    w, lam_x, lam_g = warm_start_vector(fine, coarse)
    assert lam_x is None and lam_g is None  # another structure: primal only, the duals do not carry over
    assert w.shape == (fine.n_w,) and np.all(w >= fine.lbx - 1e-12) and np.all(w <= fine.ubx + 1e-12)
    parts = fine.layout.unpack(w * fine.scale)
    L = coarse.track.length
    for name in ("vx", "r", "n"):  # each state at the new mesh points is the old trajectory there
        i = [v.name for v in fine.model.states].index(name)
        expected = np.interp(fine.s_mesh[:-1] / L, coarse.s / L, coarse[name], period=1.0)
        assert parts["x"][i] == pytest.approx(expected, abs=1e-9)
    # the interpolated point drives (nearly) the same lap: time from the new grid's quadrature
    lap = sample_solution(fine, w * fine.scale).laptime
    assert lap == pytest.approx(coarse.laptime, rel=5e-3)
    # design parameters carry over as they are
    for p, v in zip(fine.model.parameters, parts["p"]):
        assert v == pytest.approx(coarse.parameter(p.name).value)
