"""Every figure renders with the Agg backend on a small real solution and has the expected artists."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import attrs  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.contour import QuadContourSet  # noqa: E402

from aerokit.presentation import plots  # noqa: E402


@pytest.fixture(scope="module")
def pair(quick_result):
    """The quick-start solution and a copy labelled as a second configuration (its baseline), with
    its static wing angles 1 deg lower so that both runs' lines can be told apart."""
    params = tuple(attrs.evolve(p, value=p.value - 1.0) if p.unit == "deg" else p for p in quick_result.parameters)
    return quick_result, attrs.evolve(quick_result, config_source="/x/baseline.toml", parameters=params)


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
    from aerokit.analysis.traces import static_counterpart

    assert static_counterpart(quick_result, "front_wing.angle_left").name == "front_wing.angle"
    assert static_counterpart(quick_result, "rear_wing.aoa").name == "rear_wing.angle"
    assert static_counterpart(quick_result, "rear_wing.tilt") is None


def test_track_map_draws_the_baseline_its_title_says(pair):
    from aerokit.analysis.traces import racing_line

    res, base = pair
    ax = plots.track_map(res, base).axes[0]
    line = next(ln for ln in ax.lines if ln.get_label() == "baseline (baseline)")
    x, y = racing_line(base)
    np.testing.assert_allclose(line.get_xdata()[:-1], x)
    np.testing.assert_allclose(line.get_ydata()[:-1], y)
    assert line.get_linestyle() == "--"
    assert "against baseline" in ax.get_title() and "+0.000 s" in ax.get_title()
    assert "baseline (baseline)" in [t.get_text() for t in ax.get_legend().get_texts()]


def test_titles_name_the_track_once(quick_result):
    named = attrs.evolve(quick_result, config_source="/x/quickstart.toml")  # run named like its track
    for fig in (plots.track_map(named), plots.speed_traces(named), plots.aero_controls(named)):
        title = fig.axes[0].get_title() + (fig._suptitle.get_text() if fig._suptitle else "")
        assert title.count("quickstart") == 1, title


def test_delta_axes_say_which_run_is_subtracted(pair):
    res, base = pair
    ylabels = [ax.get_ylabel() for ax in plots.speed_traces(res, base).axes]
    assert ylabels[1] == "Δspeed (km/h)\nrun − baseline"
    assert ylabels[2].startswith("Δtime (s)\nrun − baseline") and "run ahead" in ylabels[2]


def test_static_wings_of_both_runs_on_the_scale_of_their_bounds(pair):
    res, base = pair
    ax = plots.aero_controls(res, base).axes[0]
    values = sorted(round(float(ln.get_ydata()[0]), 6) for ln in ax.lines)
    expected = sorted(round(p.value, 6) for r in (res, base) for p in r.parameters if p.unit == "deg")
    assert values == expected  # front and rear wing of the run and of the baseline
    assert sorted(ln.get_linestyle() for ln in ax.lines) == ["-", "-", "--", "--"]
    lo, hi = ax.get_ylim()
    assert lo <= 0.0 and hi >= 30.0  # the bounds of both angles, not a 1-degree window
    assert not [t for t in ax.texts if not t.get_text().isdigit()]  # only corner numbers on the axes
    assert "no active aero controls" in ax.get_legend().get_title().get_text()


def test_gg_sectors_without_points_are_dotted_and_not_counted():
    from .synthetic import circle

    fig = plots.gg_diagram(circle())  # every point in one direction
    ax = fig.axes[0]
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("1 of 72 sectors with data" in t for t in legend)
    assert any("no data" in t for t in legend)
    envelope = next(ln for ln in ax.lines if ln.get_linestyle() == "-")
    assert np.isnan(envelope.get_xdata()).sum() == 71  # drawn only where measured
    dotted = [ln for ln in ax.lines if ln.get_linestyle() == ":"]
    assert len(dotted) == 1 and np.isfinite(dotted[0].get_xdata()).sum() > 71


def test_aero_element_panels_have_readable_names(quick_result):
    titles = {ax.get_title() for ax in plots.aero_elements(quick_result).axes if ax.get_visible()}
    assert titles == {"front wing, left element: angle of attack (FW_L)",
                      "front wing, right element: angle of attack (FW_R)",
                      "rear wing: angle of attack (RW)", "rear wing: tilt (TW)"}


def test_svg_text_stays_text(quick_result, tmp_path):
    svg = plots.save_figure(plots.gg_diagram(quick_result), tmp_path / "gg.svg").read_text(encoding="utf-8")
    assert "<text" in svg and "GG diagram" in svg and "lateral acceleration" in svg
