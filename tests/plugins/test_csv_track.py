"""The CSV track reader: the self-crossing check against a test of every pair, and large files."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from aerokit.plugins.csv_track import first_crossing, read_centreline


def every_pair(xy):
    """The first crossing by testing every pair of non-adjacent segments (the definition)."""
    n = len(xy)
    b = np.roll(xy, -1, axis=0)

    def orient(p, q, r):
        return np.sign((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]))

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
