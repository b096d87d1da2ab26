"""A track and its mirror image give the same lap and a mirrored solution.

Mirroring (x, y) -> (x, -y) turns every left corner into a right one and swaps the left and
right widths. Every sign convention of the model (steering, lateral offset, yaw, side slip,
side force, tilt, left/right wing elements) must flip with it, so the lap time is the same to
solver tolerance. The C4 case checks the asymmetric devices too: the left front element of one
run is the right element of the other, and the tilt changes sign.
"""

import numpy as np
import pytest

from aerokit.core.config.load import load_config
from aerokit.core.ocp.build import load_track
from aerokit.core.studies.run import run
from tests.conftest import C4_DEVICES, wings, write_config

SETUP = "[vehicle]\nroll_stiffness_split = 0.46\n[powertrain]\ntorque_split = 0.73\nbrake_balance = 0.68\n"


def _export(track, path, mirror):
    s = np.arange(0.0, track.length, 2.0)
    x, y = track.position(s)
    wl, wr = track.width_left(s), track.width_right(s)
    if mirror:
        y, wl, wr = -y, wr, wl
    rows = "\n".join(f"{a:.6f},{b:.6f},{c:.4f},{d:.4f}" for a, b, c, d in zip(x, y, wr, wl))
    path.write_text("# x_m,y_m,w_tr_right_m,w_tr_left_m\n" + rows + "\n")


def _pair(tmp_path, plugins, devices, step):
    base = load_config(write_config(tmp_path, '[track]\nname = "quickstart"\n' + wings(), "base.toml"),
                       plugins.registry)
    track = load_track(base, plugins)
    out = []
    for mirror in (False, True):
        csv = tmp_path / f"track-{mirror}.csv"
        _export(track, csv, mirror)
        cfg_path = write_config(tmp_path, f'[track]\npath = "{csv.as_posix()}"\n[grid]\nstep = {step}\n'
                                + SETUP + devices, f"run-{mirror}.toml")
        out.append(run(load_config(cfg_path, plugins.registry), plugins, command="pytest"))
    return out


def test_mirrored_track_gives_the_same_lap_and_mirrored_line(tmp_path, session_plugins):
    a, b = _pair(tmp_path, session_plugins, wings(), 20.0)
    assert a.success and b.success
    assert abs(a.laptime - b.laptime) < 1e-3
    for name in ("n", "delta", "vy", "r"):
        assert np.allclose(a[name], -b[name], atol=1e-3 * max(1.0, np.abs(a[name]).max())), name
    assert np.allclose(a["vx"], b["vx"], atol=1e-2)


@pytest.mark.slow
def test_mirrored_track_mirrors_the_asymmetric_devices(tmp_path, session_plugins):
    a, b = _pair(tmp_path, session_plugins, C4_DEVICES, 20.0)
    assert a.success and b.success
    assert abs(a.laptime - b.laptime) < 2e-3
    # the two solves take different pivots, so controls that barely change the lap (a few tenths
    # of a degree in transitions) differ a little: compare them in the mean, not point by point
    for x, y in ((a["rear_wing.tilt"], -b["rear_wing.tilt"]), (a["front_wing.angle_left"], b["front_wing.angle_right"]),
                 (a["front_wing.angle_right"], b["front_wing.angle_left"])):
        assert np.sqrt(np.mean((x - y) ** 2)) < 0.3  # deg, against +-12 deg of tilt and 0-10 deg of flap
    assert np.sqrt(np.mean((a["rear_wing.tilt"]) ** 2)) > 3.0  # and the tilt is really used
