"""Every figure renders with the Agg backend on a small real solution and has the expected artists."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import attrs  # noqa: E402
import pytest  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.contour import QuadContourSet  # noqa: E402

from aerokit import plots  # noqa: E402


@pytest.fixture(scope="module")
def pair(quick_result):
    """The quick-start solution and a copy labelled as a second configuration (its baseline)."""
    return quick_result, attrs.evolve(quick_result, config_source="/x/baseline.toml")


def _labels(fig):
    return [ax.get_xlabel() for ax in fig.axes] + [ax.get_ylabel() for ax in fig.axes]


def test_track_map_has_speed_coloured_line_colourbar_and_corner_numbers(quick_result):
    fig = plots.track_map(quick_result)
    ax = fig.axes[0]
    assert any(isinstance(c, LineCollection) and c.get_array() is not None for c in ax.collections)
    assert len(fig.axes) == 2 and "km/h" in fig.axes[1].get_ylabel()  # the colourbar
    assert ax.get_xlabel() == "x (m)" and ax.get_ylabel() == "y (m)"
    numbers = {t.get_text() for t in ax.texts}
    from aerokit.analysis import detect_corners

    assert {str(c.number) for c in detect_corners(quick_result)} <= numbers
    assert "start / S1" in numbers


def test_speed_traces_against_a_baseline(pair):
    res, base = pair
    fig = plots.speed_traces(res, base)
    assert len(fig.axes) == 5
    ylabels = [ax.get_ylabel() for ax in fig.axes]
    assert ylabels[0] == "speed (km/h)" and "Δspeed" in ylabels[1] and "Δtime" in ylabels[2]
    assert "(deg)" in ylabels[3] and "(kN m)" in ylabels[4]
    assert all(len(ax.lines) >= 1 for ax in fig.axes)
    assert len(fig.axes[0].lines) == 2 and fig.axes[0].get_legend() is not None
    assert "(m)" in fig.axes[-1].get_xlabel()
    assert len(plots.speed_traces(res).axes) == 3  # no baseline: no delta panels


def test_gg_diagram_has_points_envelopes_and_areas(pair):
    res, base = pair
    fig = plots.gg_diagram(res, base)
    ax = fig.axes[0]
    assert len(ax.collections) == 2 and len(ax.lines) >= 2
    assert "(g" in ax.get_xlabel() and "(g" in ax.get_ylabel()
    assert "area" in ax.get_title() and "+0.00 %" in ax.get_title()
    assert all("area" in t.get_text() for t in ax.get_legend().get_texts())


def test_aero_controls_and_load_transfer(pair):
    res, base = pair
    fig = plots.aero_controls(res, base)
    ylabels = [ax.get_ylabel() for ax in fig.axes]
    assert "Γx, to the rear (kN)" in ylabels and "Γy, to the right (kN)" in ylabels
    assert all(ax.lines for ax in fig.axes)  # static wings are drawn as constant lines


def test_aero_map_figures(quick_result):
    fig7 = plots.aero_elements(quick_result)
    visible = [ax for ax in fig7.axes if ax.get_visible()]
    assert len(visible) == 4  # FW_L, FW_R, RW, TW of Table 4
    assert all(ax.lines and "angle (deg)" == ax.get_xlabel() for ax in visible)
    fig8 = plots.aero_combined(quick_result)
    contours = [c for ax in fig8.axes for c in ax.collections if isinstance(c, QuadContourSet)]
    assert len(contours) >= 3 and len(fig8.axes) == 6  # three maps and their colourbars
    assert all("deg" in lbl for lbl in _labels(fig8)[:3])


def test_save_figures_writes_every_figure(pair, tmp_path):
    res, base = pair
    paths = plots.save_figures(res, tmp_path, baseline=base, fmt="png")
    assert sorted(p.name for p in paths) == sorted(f"{n}.png" for n in plots.FIGURES)
    assert all(p.stat().st_size > 1000 for p in paths)
    assert not list(tmp_path.glob(".*.tmp"))


@pytest.mark.parametrize("fmt", ["svg", "pdf"])
def test_vector_formats(quick_result, tmp_path, fmt):
    path = plots.save_figure(plots.gg_diagram(quick_result), tmp_path / f"gg.{fmt}")
    head = path.read_bytes()[:200]
    assert (b"<svg" in head or b"<?xml" in head) if fmt == "svg" else head.startswith(b"%PDF")
    with pytest.raises(ValueError, match="format"):
        plots.save_figure(plots.gg_diagram(quick_result), tmp_path / "gg.bmp")


def test_static_wing_stands_in_for_an_active_angle_but_not_for_a_tilt(quick_result):
    from aerokit.plots import _static_counterpart

    assert _static_counterpart(quick_result, "front_wing.angle_left").name == "front_wing.angle"
    assert _static_counterpart(quick_result, "rear_wing.aoa").name == "rear_wing.angle"
    assert _static_counterpart(quick_result, "rear_wing.tilt") is None
