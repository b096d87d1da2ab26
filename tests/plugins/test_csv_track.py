"""The CSV track reader: the self-crossing check against a test of every pair, and large files."""

import math
import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aerokit.plugins.csv_track import first_crossing, read_centreline


def every_pair(xy):
    """The first crossing by testing every pair of non-adjacent segments (the definition)."""
    n = len(xy)
    b = np.roll(xy, -1, axis=0)

    def orient(p, q, r):  # a point on the line counts as on its left
        return np.sign((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])) or 1.0

    for i in range(n):
        for j in range(i + 2, n):
            if i == 0 and j == n - 1:
                continue
            p, q, r, s = xy[i], b[i], xy[j], b[j]
            if orient(p, q, r) * orient(p, q, s) < 0 and orient(r, s, p) * orient(r, s, q) < 0:
                return i, j
    return None


coords = st.one_of(st.integers(-5, 5).map(float),  # collinear and touching segments
                   st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False))


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(coords, coords), min_size=4, max_size=40))
def test_the_grid_finds_the_same_first_crossing_as_every_pair(points):
    xy = np.array(points, float)
    assert first_crossing(xy) == every_pair(xy)


@settings(max_examples=50, deadline=None)
@given(st.integers(8, 400), st.floats(0.05, 50.0), st.integers(0, 10_000))
def test_uneven_spacing(n, stretch, seed):
    """Points bunched on one side of a loop (spacing varying by orders of magnitude), one swap."""
    rng = np.random.default_rng(seed)
    t = np.sort(rng.random(n)) ** stretch * 2 * math.pi
    xy = np.c_[np.cos(t), np.sin(t)] * 100
    k = int(rng.integers(0, n - 1))
    xy[[k, k + 1]] = xy[[k + 1, k]]
    assert first_crossing(xy) == every_pair(xy)


def test_a_swapped_pair_in_half_a_million_points():
    """Swapping points k and k + 1 of a circle makes segments k - 1 and k + 1 cross (a bow tie)."""
    n, k = 500_000, 123_456
    t = np.linspace(0, 2 * math.pi, n, endpoint=False)
    xy = np.c_[np.cos(t), np.sin(t)] * 800.0
    assert first_crossing(xy) is None
    xy[[k, k + 1]] = xy[[k + 1, k]]
    assert first_crossing(xy) == (k - 1, k + 1)


def test_a_large_clean_file_is_read_whole(tmp_path):
    n = 200_000
    t = np.linspace(0, 2 * math.pi, n, endpoint=False)
    data = np.c_[500 * np.cos(t), 300 * np.sin(t), np.full(n, 5.0), np.linspace(4, 6, n)]
    path = tmp_path / "oval.csv"
    path.write_text("x,y,right,left\n" + "\n".join(f"{x},{y},{r},{l}" for x, y, r, l in data) + "\n")
    xy, wr, wl, notes = read_centreline(path)
    assert xy.shape == (n, 2) and not notes
    np.testing.assert_allclose(xy, data[:, :2], rtol=1e-12)
    np.testing.assert_allclose(wl, data[:, 3], rtol=1e-12)


def test_the_series_evaluates_as_the_direct_sum_on_a_real_track():
    """FourierSeries.__call__ (grid and Taylor series, O(K log K + m)) against the direct sum over
    every coefficient, O(K m): Catalunya's curvature, heading and widths, at and off the lap."""
    from aerokit import CentrelineTrack
    from aerokit.core.contract.centreline import DIRECT_TERMS

    from tests.conftest import ROOT

    folders = os.environ.get("AEROKIT_TRACK_PATH", "").split(os.pathsep) + [str(ROOT.parent / "shared" / "tracks")]
    path = next((Path(f) / "Catalunya.csv" for f in folders if f and (Path(f) / "Catalunya.csv").is_file()), None)
    if path is None:
        pytest.skip("the TUM tracks (../shared/tracks) are not here")
    xy, wr, wl, _ = read_centreline(path)
    for smoothing in (5.0, 0.0):
        track = CentrelineTrack(name="c", xy=xy, width_right=wr, width_left=wl, smoothing=smoothing)
        s = np.r_[np.arange(0.0, track.length, 1.37), [-3.0, track.length + 2.5]]
        assert s.size * track.line.theta.coeffs.size > DIRECT_TERMS  # the fast path
        for series, derivative in ((track.line.theta, 1), (track.line.theta, 0), (track.line.width_left, 0)):
            w = 2 * np.pi * np.arange(series.coeffs.size) / series.period
            c = series.coeffs * (1j * w) ** derivative
            direct = np.concatenate([np.real(np.exp(1j * np.multiply.outer(part, w)) @ c)
                                     for part in np.array_split(s, 64)])
            fast = series(s, derivative)
            assert np.abs(fast - direct).max() <= 1e-12 * np.abs(direct).max()


def test_the_lap_length_cap_is_one_number():
    from aerokit.core.host.tracks import MAX_LAP_LENGTH
    from aerokit.plugins.track_files import MAX_LENGTH

    assert MAX_LAP_LENGTH == MAX_LENGTH == 50_000.0


@pytest.mark.parametrize("make, fragment", [
    (lambda d: Path("/proc/self/environ"), "not a regular file on disk"),
    (lambda d: Path("/dev/zero"), "a character device"),
    (lambda d: (os.mkfifo(d / "pipe.csv"), d / "pipe.csv")[1], "a FIFO"),
])
def test_the_reader_itself_refuses_what_is_not_a_regular_file_without_blocking_or_quoting(tmp_path, make, fragment):
    from aerokit import TrackError

    path = make(tmp_path)
    if not os.path.exists(path):
        pytest.skip(f"{path} is not on this system")
    with pytest.raises(TrackError) as err:
        read_centreline(path)
    assert fragment in str(err.value) and "=" not in str(err.value)
