"""Analysis on synthetic results with known answers."""

from __future__ import annotations

import numpy as np
import pytest

from aerokit import analysis as an

from .synthetic import G, circle, stadium


def test_circle_is_one_corner_with_known_gg_point_and_sectors():
    R, v = 100.0, 20.0
    res = circle(R, v, sectors=(2 * np.pi * R / 4, 2 * np.pi * R / 2))
    cs = an.detect_corners(res)
    assert len(cs) == 1
    c = cs[0]
    assert c.length == pytest.approx(2 * np.pi * R)
    assert c.direction == "left" and c.min_radius == pytest.approx(R, rel=1e-6)
    assert c.turn_deg == pytest.approx(360.0, rel=1e-3)
    pts = an.gg_points(res, "m/s^2")
    np.testing.assert_allclose(pts.ay, v ** 2 / R)
    np.testing.assert_allclose(pts.ax, 0.0)
    gg = an.gg_summary(res)
    assert gg["max_lateral"] == pytest.approx(v ** 2 / R / G)
    # every point in one direction: one measured sector of 72, the only one in the area; pure lateral
    # is the side that was measured (the circle turns left only)
    assert gg["pure_lateral"] == pytest.approx(v ** 2 / R / G)
    assert (gg["sectors_measured"], gg["sectors"]) == (1, 72)
    assert gg["area"] == pytest.approx(0.5 * (v ** 2 / R / G) ** 2 * 2 * np.pi / 72, rel=1e-9)
    assert np.isnan(gg["pure_braking"]) and np.isnan(gg["combined_braking"])
    lap = 2 * np.pi * R / v
    assert res.laptime == pytest.approx(lap)
    np.testing.assert_allclose(an.sector_times(res), [lap / 4, lap / 4, lap / 2], rtol=1e-9)
    row, = an.corner_table(res)
    assert row["mean_speed_ms"] == pytest.approx(v) and row["time_s"] == pytest.approx(lap)


def test_delta_of_a_run_against_itself_is_zero():
    res = stadium()
    d = an.delta(res, res)
    np.testing.assert_allclose(d.dtime, 0.0, atol=1e-12)
    np.testing.assert_allclose(d.dspeed, 0.0, atol=1e-12)
    assert all(r["dt_segment_s"] == 0.0 and r["dt_corner_s"] == 0.0 for r in an.corner_table(res, res))
    gg = an.gg_summary(res)  # a car that never brakes: its braking limits are not measured (NaN)
    assert all(v == 0.0 or (np.isnan(v) and np.isnan(gg[k])) for k, v in an.gg_change(res, res).items())
    assert an.gg_change(res, res)["area"] == 0.0


def test_delta_time_grows_linearly_at_constant_speeds():
    slow, fast = circle(v=20.0), circle(v=25.0)
    d = an.delta(fast, slow)
    np.testing.assert_allclose(d.dtime, d.s / 25.0 - d.s / 20.0, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(d.dspeed, 5.0)


def test_stadium_has_two_corners_at_the_arcs():
    R, straight = 50.0, 300.0
    res = stadium(R, straight)
    cs = an.detect_corners(res)
    assert [c.number for c in cs] == [1, 2]
    for c, start in zip(cs, (straight, 2 * straight + np.pi * R)):
        assert c.start == pytest.approx(start, abs=15.0)  # within the smoothing width
        assert c.length == pytest.approx(np.pi * R, abs=25.0)
        assert c.turn_deg == pytest.approx(180.0, rel=0.03)
        assert c.direction == "left"


def test_corner_over_the_start_line_is_one_corner_numbered_last():
    R, straight = 50.0, 300.0
    res = stadium(R, straight, offset=straight + 0.5 * np.pi * R)  # start line at the first apex
    cs = an.detect_corners(res)
    assert len(cs) == 2
    last = cs[-1]
    assert last.end > res.track.length  # runs over the line
    assert last.length == pytest.approx(np.pi * R, abs=25.0)
    assert an.corner_time(res, last) == pytest.approx(last.length / 25.0, rel=1e-3)


def test_segments_partition_the_lap_so_corner_gains_add_up_to_the_lap_delta():
    base = stadium()
    faster = stadium(v=lambda s: 25.0 + 3.0 * np.sin(2 * np.pi * s / base.track.length) ** 2)
    rows = an.corner_table(faster, base)
    assert sum(r["dt_segment_s"] for r in rows) == pytest.approx(faster.laptime - base.laptime, abs=1e-9)
    cc = an.corner_comparison([("base", base), ("faster", faster)])
    classes = cc["by_class"]["faster"]
    assert classes["low"] + classes["medium"] + classes["high"] == pytest.approx(classes["lap"], abs=1e-9)


def test_classification_uses_the_33rd_and_66th_percentiles():
    v = [20.0, 21.0, 22.0, 28.0, 29.0, 30.0, 40.0, 41.0, 42.0]
    assert an.classify(v) == ["low"] * 3 + ["medium"] * 3 + ["high"] * 3
    assert an.classify([]) == []


def test_small_kinks_and_wide_bends_are_not_corners():
    s = np.arange(0.0, 2000.0, 2.0)
    kappa = np.zeros_like(s)
    kappa[(s > 100) & (s < 130)] = 1 / 100.0  # 30 m at R 100: 17 deg, a corner
    kappa[(s > 500) & (s < 510)] = 1 / 100.0  # 10 m at R 100: 6 deg, a kink
    kappa[(s > 900) & (s < 1300)] = 1 / 800.0  # R 800: never tighter than radius_on
    cs = an.detect_corners_on(s, kappa, 2000.0)
    assert len(cs) == 1 and cs[0].apex == pytest.approx(115.0, abs=10.0)


def test_close_apexes_of_one_direction_merge_and_direction_changes_split():
    s = np.arange(0.0, 2000.0, 2.0)
    kappa = np.zeros_like(s)
    kappa[(s > 100) & (s < 160)] = 1 / 50.0
    kappa[(s > 170) & (s < 230)] = 1 / 50.0  # 10 m later, same direction: one corner, two apexes
    kappa[(s > 230) & (s < 290)] = -1 / 50.0  # straight into the other direction: a second corner
    cs = an.detect_corners_on(s, kappa, 2000.0)
    assert [c.direction for c in cs] == ["left", "right"]


def test_envelope_and_hull_of_a_square():
    pts = an.GGPoints(ay=np.array([1.0, -1.0, -1.0, 1.0, 0.0]), ax=np.array([1.0, 1.0, -1.0, -1.0, 0.0]), unit="g")
    assert an.hull_area(pts) == pytest.approx(4.0)
    env = an.envelope(pts, bins=4)  # one corner point per quadrant: radius sqrt(2) everywhere
    np.testing.assert_allclose(env.r, np.sqrt(2.0))
    assert env.area == pytest.approx(np.pi * 2.0)


def test_load_transfer_and_gravity_come_from_the_result():
    res = circle(100.0, 20.0)
    lt = an.load_transfer(res)
    assert lt.weight == pytest.approx(1000.0 * G)
    np.testing.assert_allclose(lt.fraction_y, (400.0 / 100.0) / G / G)


def test_results_on_different_tracks_are_refused():
    with pytest.raises(ValueError, match="different tracks"):
        an.delta(circle(100.0), circle(150.0))


def test_sectors_without_points_are_neither_interpolated_nor_in_the_area():
    # points in two opposite quadrants only: half the sectors of 4 are measured
    pts = an.GGPoints(ay=np.array([1.0, -1.0]), ax=np.array([1.0, -1.0]), unit="g")
    env = an.envelope(pts, bins=4)
    assert env.coverage == (2, 4)
    np.testing.assert_allclose(env.r[env.measured], np.sqrt(2.0))
    assert np.all(np.isnan(env.r[~env.measured]))
    assert env.area == pytest.approx(0.5 * 2.0 * (np.pi / 2) * 2)  # two quarter-discs of radius sqrt(2)
    ey, ex = env.closed()
    assert np.isnan(ey).sum() == 2  # the drawn envelope has gaps there
    gy, gx = env.gaps()  # and the gaps, for a dotted line, run through the interpolated radius
    assert np.nanmax(np.hypot(gy, gx)) == pytest.approx(np.sqrt(2.0))
    assert np.isnan(env.mean_radius(135.0, 10.0)) and env.mean_radius(45.0, 10.0) == pytest.approx(np.sqrt(2.0))
