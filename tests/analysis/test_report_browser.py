"""The HTML report in a real browser (headless Chromium): no console error, no request leaves the
file, every figure is drawn, and the interactions work: hovering a trace marks that distance on
the track map and shows the values, dragging zooms every trace, the check box hides the baseline.

Needs Debian's chromium (`.ci/run` installs it) and playwright (a test dependency); skipped when
the browser is missing, except under CI, where that is a failure."""

from __future__ import annotations

import os

import attrs
import numpy as np
import pytest

from .browser import chromium, open_report

if chromium() is None:
    if os.environ.get("CI"):
        raise RuntimeError("CI: chromium is missing (.ci/run installs Debian's chromium package)")
    pytest.skip("chromium is not installed (apt-get install chromium)", allow_module_level=True)

#: each figure, and how many pixels of the first run's colour (Category10's first) it must show: its
#: lines in the traces and the GG diagram; the map colours the line by speed, the aero maps are the car's
FIGURES = {"fig-traces": 2000, "fig-track_map": 0, "fig-gg": 300, "fig-aero_elements": 0, "fig-aero_combined": 0}
RUN_COLOUR = (0x1F, 0x77, 0xB4)


@pytest.fixture(scope="module")
def report(quick_result, tmp_path_factory):
    """The quick start against a baseline: the same lap with its wing angles 1 deg lower (labels)."""
    from aerokit.presentation.html_report import build_report, write_report

    params = tuple(attrs.evolve(p, value=p.value - 1.0) if p.unit == "deg" else p for p in quick_result.parameters)
    base = attrs.evolve(quick_result, config_source="/x/baseline.toml", parameters=params)
    path = tmp_path_factory.mktemp("report") / "report.html"
    return write_report(build_report([("quick", quick_result)], ("baseline", base)), path), quick_result


def _drawn(png_path) -> dict:
    from PIL import Image

    img = np.asarray(Image.open(png_path).convert("RGB")).astype(int)
    ink = np.any(img < 235, axis=2)  # anything darker than the near-white background
    run = np.all(np.abs(img - np.array(RUN_COLOUR)) < 40, axis=2)
    colours = len(np.unique(img.reshape(-1, 3)[::7], axis=0))
    return {"ink": float(ink.mean()), "run_pixels": int(run.sum()), "colours": colours,
            "size": img.shape[:2]}


def _array(column) -> np.ndarray:
    """A column of a data source read from the page (a typed array arrives as an index -> value object)."""
    return np.asarray(list(column.values()) if isinstance(column, dict) else column, float)


def _js_data(page, name):
    return page.evaluate(f"() => Bokeh.documents[0].get_model_by_name('{name}').data")


def test_report_in_chromium(report, tmp_path):
    path, result = report
    with open_report(path) as pg:
        page = pg.page
        # every figure is drawn: ink, many colours (the map's speed scale, the aero maps' colour maps),
        # and the run's own colour where its lines are
        for fig, run_pixels in FIGURES.items():
            loc = page.locator(f"#{fig}")
            loc.scroll_into_view_if_needed()
            shot = tmp_path / f"{fig}.png"
            loc.screenshot(path=str(shot))
            d = _drawn(shot)
            assert d["size"][0] > 200 and d["size"][1] > 300, (fig, d)
            assert d["ink"] > 0.03 and d["colours"] > 30, (fig, d)
            assert d["run_pixels"] >= run_pixels, (fig, d)

        # hovering the speed trace: the map's dot goes to the racing line at that distance, values shown
        traces = page.locator("#fig-traces")
        traces.evaluate("e => e.scrollIntoView()")  # its top at the top of the window
        box = traces.bounding_box()
        grid = _js_data(page, "trace_data")
        s_seen = []
        for frac in (0.3, 0.7):
            page.mouse.move(box["x"] + 100 + frac * (box["width"] - 150), box["y"] + 140)
            page.wait_for_timeout(200)
            cur = _js_data(page, "map_cursor_r0")
            assert len(cur["x"]) == 1
            s = cur["s"][0]
            k = int(np.argmin(np.abs(_array(grid["s"]) - s)))
            assert cur["x"][0] == pytest.approx(_array(grid["x_r0"])[k], abs=1e-3)
            assert cur["y"][0] == pytest.approx(_array(grid["y_r0"])[k], abs=1e-3)
            s_seen.append(s)
            tip = page.locator(".bk-Tooltip").filter(has_text="km/h").filter(has_text="quick")
            assert tip.filter(has_text="baseline").count() >= 1  # both runs' speeds at that distance
        assert 0.0 < s_seen[0] < s_seen[1] < result.track.length  # the dot follows the mouse along the lap

        # dragging across the speed trace zooms the shared distance axis
        x0, x1 = box["x"] + 100 + 0.4 * (box["width"] - 150), box["x"] + 100 + 0.6 * (box["width"] - 150)
        page.mouse.move(x0, box["y"] + 140)
        page.mouse.down()
        page.mouse.move(x1, box["y"] + 140, steps=8)
        page.mouse.up()
        page.wait_for_timeout(300)
        rng = page.evaluate("() => { const r = Bokeh.documents[0].get_model_by_name('distance'); "
                            "return [r.start, r.end] }")
        assert 0.1 * result.track.length < rng[1] - rng[0] < 0.35 * result.track.length, rng

        # the check box hides the baseline in every figure
        hidden = "() => [...Bokeh.documents[0].all_models].filter(m => m.tags && m.tags.includes('baseline'))" \
                 ".map(m => m.visible)"
        before = page.evaluate(hidden)
        assert len(before) >= 10 and all(before)
        page.get_by_role("checkbox").click()
        page.wait_for_timeout(200)
        assert not any(page.evaluate(hidden))

        assert not pg.errors, pg.errors
        assert not pg.requests, pg.requests
