"""The HTML report in a real browser (headless Chromium): no console error, no request leaves the
file, every figure is drawn, and the lap analysis works with three runs: each run in a colour of
its own, a channel ticked in the picker appears in the stack, the map recolours by Δtime, dragging
zooms every trace and fits each y axis to the data shown, the read-out shows every run's value at
the cursor, and a run's tick box hides it.

Needs Debian's chromium (`.ci/run` installs it) and playwright (a test dependency); skipped when
the browser is missing, except under CI, where that is a failure. Screenshots go to
``$AEROKIT_SCREENS`` when it is set (a folder to keep them in), else the test's tmp folder."""

from __future__ import annotations

import os
from pathlib import Path

import attrs
import numpy as np
import pytest

from .browser import chromium, open_report

if chromium() is None:
    if os.environ.get("CI"):
        raise RuntimeError("CI: chromium is missing (.ci/run installs Debian's chromium package)")
    pytest.skip("chromium is not installed (apt-get install chromium)", allow_module_level=True)

#: each figure, and how many pixels of the runs' colours (Category10's first two) it must show: their
#: lines in the traces and the GG diagram; the map colours the line by speed, the aero maps are the car's
FIGURES = {"fig-traces": 1000, "fig-track_map": 0, "fig-gg": 300, "fig-aero_elements": 0, "fig-aero_combined": 0}
RUN_COLOURS = ((0x1F, 0x77, 0xB4), (0xFF, 0x7F, 0x0E))


def variant(result, amplitude: float, name: str):
    """``result`` driven ``1 + amplitude sin(2 pi s / L)`` times as fast (its time follows), labelled ``name``."""
    f = 1.0 + amplitude * np.sin(2 * np.pi * np.asarray(result.s) / result.track.length)
    traj = dict(result.trajectory)
    traj["vx"] = attrs.evolve(traj["vx"], values=traj["vx"].values * f)
    t = np.cumsum(np.diff(np.concatenate([[0.0], result.t])) / f)
    return attrs.evolve(result, trajectory=traj, t=t, laptime=float(result.laptime + t[-1] - result.t[-1]),
                        config_source=f"/x/{name}.toml")


def screens(tmp_path) -> Path:
    if not os.environ.get("AEROKIT_SCREENS"):
        return tmp_path
    folder = Path(os.environ["AEROKIT_SCREENS"])
    try:
        folder.mkdir(parents=True, exist_ok=True)
        return folder
    except OSError:
        return tmp_path


@pytest.fixture(scope="module")
def report(quick_result, tmp_path_factory):
    """The quick start as the baseline of two runs, one faster in the first half lap, one slower."""
    from aerokit.presentation.html_report import build_report, write_report

    runs = [("ahead", variant(quick_result, 0.03, "ahead")), ("behind", variant(quick_result, -0.02, "behind"))]
    path = tmp_path_factory.mktemp("report") / "report.html"
    return write_report(build_report(runs, ("baseline", quick_result)), path), quick_result


def _drawn(png_path) -> dict:
    from PIL import Image

    img = np.asarray(Image.open(png_path).convert("RGB")).astype(int)
    ink = np.any(img < 235, axis=2)  # anything darker than the near-white background
    run = np.any([np.all(np.abs(img - np.array(c)) < 40, axis=2) for c in RUN_COLOURS], axis=0)
    colours = len(np.unique(img.reshape(-1, 3)[::7], axis=0))
    return {"ink": float(ink.mean()), "run_pixels": int(run.sum()), "colours": colours,
            "size": img.shape[:2]}


def _array(column) -> np.ndarray:
    """A column of a data source read from the page (a typed array arrives as an index -> value object)."""
    return np.asarray(list(column.values()) if isinstance(column, dict) else column, float)


_MODEL = "(n) => Bokeh.documents[0].get_model_by_name(n)"


def _eval(page, body: str, arg=None):
    return page.evaluate(f"([arg]) => {{ const get = {_MODEL}; {body} }}", [arg])


def _slots(page) -> list[dict]:
    """Every shown slot of the stack: its axis label, y range, and the columns of its shown lines."""
    return _eval(page, "const out = []; for (let i = 0; ; i++) { const f = get('slot_' + i); if (!f) break; "
                       "if (!f.visible) continue; out.push({axis: f.left[0].axis_label, y: [f.y_range.start, "
                       "f.y_range.end], cols: f.renderers.filter(r => r.tags.includes('trace') && r.visible)"
                       ".map(r => r.glyph.y.field), colours: f.renderers.filter(r => r.tags.includes('trace'))"
                       ".map(r => { const c = r.glyph.line_color; return typeof c == 'string' ? c : c.value; })}); } "
                       "return out;")


def test_report_in_chromium(report, tmp_path):
    path, result = report
    shots = screens(tmp_path)
    with open_report(path) as pg:
        page = pg.page
        # every figure is drawn: ink, many colours (the map's speed scale, the aero maps' colour maps),
        # and the first run's own colour where its lines are
        for fig, run_pixels in FIGURES.items():
            loc = page.locator(f"#{fig}")
            loc.scroll_into_view_if_needed()
            shot = tmp_path / f"{fig}.png"
            loc.screenshot(path=str(shot))
            d = _drawn(shot)
            assert d["size"][0] > 200 and d["size"][1] > 300, (fig, d)
            assert d["ink"] > 0.03 and d["colours"] > 30, (fig, d)
            assert d["run_pixels"] >= run_pixels, (fig, d)
        grid = _eval(page, "return get('trace_data').data;")
        s = _array(grid["s"])

        # the default stack: speed and Δtime first, then the driver's controls; three runs, three colours
        slots = _slots(page)
        assert [x["axis"] for x in slots[:2]] == ["speed (km/h)", "Δtime (s)"]
        assert any(x["axis"].startswith("delta") for x in slots)
        assert len(slots[0]["cols"]) == 3 and len(set(slots[0]["colours"])) == 3
        assert len(slots[1]["cols"]) == 2  # no Δ of the baseline against itself
        assert len({tuple(x["colours"]) for x in slots}) == 1  # a run has one colour everywhere

        # ticking a channel in the picker's tyre tab adds its trace at the bottom of the stack
        page.locator("#fig-channel_picker").scroll_into_view_if_needed()
        page.get_by_text("tyres", exact=True).click()
        page.get_by_label("Fz: vertical load").first.check()
        page.wait_for_timeout(300)
        slots = _slots(page)
        assert slots[-1]["axis"].startswith("Fz fl"), slots[-1]
        assert sorted(slots[-1]["cols"]) == ["ch_Fz_fl_b", "ch_Fz_fl_r0", "ch_Fz_fl_r1"]
        assert _eval(page, "return get('stack_picker').value;")[-1] == "ch_Fz_fl"

        # hovering the speed trace: the map's dot goes to the racing line at that distance, and the
        # read-out lists every shown channel's value of every run there
        traces = page.locator("#fig-traces")
        traces.evaluate("e => e.scrollIntoView()")
        box = page.locator("#fig-traces").bounding_box()
        for frac in (0.3, 0.7):
            page.mouse.move(box["x"] + 100 + frac * (box["width"] - 300), box["y"] + 120)
            page.wait_for_timeout(200)
            cur = _eval(page, "return get('map_cursor_r0').data;")
            k = int(np.argmin(np.abs(s - cur["s"][0])))
            assert cur["x"][0] == pytest.approx(_array(grid["x_r0"])[k], abs=1e-3)
            text = _eval(page, "return get('readout').text;")
            assert all(n in text for n in ("baseline", "ahead", "behind", "speed (km/h)", "Fz fl"))
            for key in ("b", "r0", "r1"):
                assert f"<td>{_array(grid[f'speed_{key}'])[k]:.1f}</td>" in text
            assert f"<td>{_array(grid['delta_time_r0'])[k]:+.3f}</td>" in text
        top = page.evaluate("() => document.getElementById('fig-run_toggles').getBoundingClientRect().top + scrollY")
        bottom = page.evaluate("() => document.getElementById('fig-traces').getBoundingClientRect().bottom + scrollY")
        page.screenshot(path=str(shots / "report-three-runs-stack.png"), full_page=True,
                        clip={"x": 0, "y": top - 10, "width": 1500, "height": bottom - top + 20})

        # dragging across the speed trace zooms the shared distance axis, and each y axis fits the data shown
        full = slots[0]["y"]
        x0, x1 = box["x"] + 100 + 0.4 * (box["width"] - 300), box["x"] + 100 + 0.55 * (box["width"] - 300)
        page.mouse.move(x0, box["y"] + 120)
        page.mouse.down()
        page.mouse.move(x1, box["y"] + 120, steps=8)
        page.mouse.up()
        page.wait_for_timeout(400)
        a, b = _eval(page, "const r = get('distance'); return [r.start, r.end];")
        assert 0.05 * result.track.length < b - a < 0.3 * result.track.length, (a, b)
        inside = np.flatnonzero((s >= a) & (s <= b))
        window = slice(max(inside[0] - 1, 0), min(inside[-1] + 2, s.size))
        for slot in _slots(page):
            vals = np.concatenate([_array(grid[c])[window] for c in slot["cols"]])
            lo, hi = np.nanmin(vals), np.nanmax(vals)
            assert slot["y"][0] <= lo and slot["y"][1] >= hi, slot
            pad = 0.06 * (hi - lo) if hi > lo else (abs(hi) * 0.05 or 1.0)
            assert slot["y"][0] == pytest.approx(lo - pad, abs=1e-3 * (abs(lo) + 1))
            assert slot["y"][1] == pytest.approx(hi + pad, abs=1e-3 * (abs(hi) + 1))
        zoomed = _slots(page)[0]["y"]
        assert zoomed[1] - zoomed[0] < 0.9 * (full[1] - full[0])

        # the map, coloured by Δtime of a run against the baseline: diverging and symmetric about zero
        ctl = page.locator("#fig-map_controls")
        ctl.scroll_into_view_if_needed()
        ctl.locator("select").first.select_option(label="Δtime (s)")
        page.wait_for_timeout(300)
        dots = _eval(page, "const g = get('map_dots').glyph; const m = g.fill_color.transform; "
                           "return {field: g.fill_color.field, low: m.low, high: m.high, title: "
                           "get('map_colour_bar').title};")
        assert dots["field"] == "delta_time_r0" and "Δtime" in dots["title"]
        assert dots["low"] == pytest.approx(-dots["high"]) and dots["high"] > 0
        page.locator("#fig-track_map").scroll_into_view_if_needed()
        page.screenshot(path=str(shots / "report-map-dtime.png"))
        ctl.locator("select").nth(1).select_option(label="behind")
        page.wait_for_timeout(200)
        assert _eval(page, "return get('map_dots').glyph.fill_color.field;") == "delta_time_r1"

        # a run's tick box hides it in every figure
        page.locator("#fig-run_toggles").scroll_into_view_if_needed()
        page.get_by_label("behind").uncheck()
        page.wait_for_timeout(300)
        assert all("_r1" not in c for slot in _slots(page) for c in slot["cols"])
        shown = _eval(page, "return [...Bokeh.documents[0].all_models].filter(m => m.tags && "
                            "m.tags.includes('run:r1')).map(m => m.visible);")
        assert len(shown) >= 10 and not any(shown)

        assert not pg.errors, pg.errors
        assert not pg.requests, pg.requests
