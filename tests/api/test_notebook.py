"""The notebook's round trip: Result.save, aerokit.report and aerokit.compare, the HTML repr,
dir(aerokit), the corner and sector frames, and sweep indexes read from a moved folder."""

from __future__ import annotations

import subprocess
import sys

import attrs
import numpy as np
import pytest

import aerokit
from aerokit.core.contract.errors import OutputError


def test_save_writes_the_result_file_and_refuses_to_replace_it(quick_result, tmp_path):
    path = quick_result.save(tmp_path / "q.h5")
    back = aerokit.read_result(path)
    assert back.laptime == quick_result.laptime and np.array_equal(back["vx"], quick_result["vx"])
    before = path.read_bytes()
    with pytest.raises(OutputError, match="already exists"):
        quick_result.save(path)
    assert path.read_bytes() == before
    assert quick_result.save(str(path), overwrite=True) == path
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


def test_repr_html_is_a_compact_table_that_escapes_the_file_strings(quick_result):
    wing = quick_result.parameter("rear_wing.angle")
    evil = attrs.evolve(quick_result, config_source="<script>alert(1)</script>.toml",
                        invalid_reason="<img src=x onerror=alert(1)>", valid=False,
                        track=attrs.evolve(quick_result.track, name='<i onmouseover="x">t</i>'),
                        parameters=(attrs.evolve(wing, unit="<u>"),))
    html = evil._repr_html_()
    assert "<script>" not in html and "&lt;script&gt;" in html
    assert "<img" not in html and "<i " not in html and "<u>" not in html and "&lt;u&gt;" in html
    assert "not physically valid" in html
    good = quick_result._repr_html_()
    for text in (f"{quick_result.laptime:.3f} s", "success", "iterations", "wall time", "quickstart",
                 "rear_wing.angle", "physically valid"):
        assert text in good, text
    assert good.startswith("<table") and len(good) < 6000


def test_dir_lists_the_lazy_names_and_importing_aerokit_loads_no_solver_or_bokeh():
    names = dir(aerokit)
    for n in ("solve", "load_config", "Session", "Result", "report", "compare", "read_result", "default_session"):
        assert n in names, n
    code = ("import sys, aerokit; dir(aerokit); aerokit.__all__; "
            "bad = [m for m in ('aerokit.session', 'aerokit.notebook', 'aerokit.core.ocp', 'aerokit.core.solve', "
            "'aerokit.core.studies', 'bokeh', 'pandas', 'aerokit.presentation') if m in sys.modules]; "
            "print(bad); sys.exit(1 if bad else 0)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr
    assert callable(aerokit.report) and callable(aerokit.compare)


@pytest.fixture(scope="module")
def flat(quick_result):
    """A second run to compare against: the quick result with a slower lap and a flat rear wing."""
    wing = quick_result.parameter("rear_wing.angle")
    params = tuple(attrs.evolve(p, value=0.0, optimise=False) if p.name == wing.name else p
                   for p in quick_result.parameters)
    return attrs.evolve(quick_result, laptime=quick_result.laptime + 0.25, parameters=params,
                        t=quick_result.t * (quick_result.laptime + 0.25) / quick_result.laptime)


def test_compare_gives_frames_with_the_baseline_first(quick_result, flat, tmp_path):
    path = flat.save(tmp_path / "flat.h5")
    cmp = aerokit.compare([("flat", path)], baseline=("base", quick_result))
    laps, setup, devices = cmp
    assert list(laps.index) == ["base", "flat"] and laps.index.name == "configuration"
    assert laps.loc["base", "delta_s"] == 0.0 and laps.loc["flat", "delta_s"] == pytest.approx(0.25)
    assert laps.loc["flat", "delta_percent"] > 0 and laps.attrs["units"]["laptime_s"] == "s"
    assert laps.attrs["baseline"] == "base" and "sector_1_s" in laps.columns
    assert list(setup.columns[:3]) == ["brake_balance", "torque_split", "roll_stiffness_split"]
    assert setup.loc["flat", "rear_wing.angle"] == 0.0 and setup.attrs["units"]["rear_wing.angle"] == "deg"
    assert setup.attrs["units"]["brake_balance"] == "1"
    assert set(devices.columns) == {"front_wing", "rear_wing"} and devices.loc["flat", "rear_wing"] == "0.000"
    again = aerokit.compare(quick_result, flat)  # names from the config, made unique
    assert list(again.laps.index) == ["run", "run-2"]  # the config file run.toml
    with pytest.raises(TypeError, match="a result is"):
        aerokit.compare(3.0)


def test_report_writes_the_html_and_refuses_an_existing_file(quick_result, flat, tmp_path):
    pytest.importorskip("bokeh")
    out = tmp_path / "r.html"
    got = aerokit.report([flat], baseline=quick_result, path=out, title="a <b>title</b>")
    assert got == out
    text = out.read_text(encoding="utf-8")
    assert "a &lt;b&gt;title&lt;/b&gt;" in text and "<b>title</b>" not in text
    with pytest.raises(OutputError, match="already exists"):
        aerokit.report([flat], path=out)
    aerokit.report(flat, path=out, overwrite=True)
    assert out.read_text(encoding="utf-8") != text


def test_corner_and_sector_frames(quick_result, flat):
    from aerokit.analysis import corner_table, corners_frame, sectors_frame

    df = corners_frame(flat, baseline=quick_result)
    rows = corner_table(flat, baseline=quick_result)
    assert df.index.name == "corner" and list(df.index) == [r["corner"] for r in rows]
    assert np.allclose(df["time_s"], [r["time_s"] for r in rows])
    assert df.attrs["units"]["dt_segment_s"] == "s" and df.attrs["units"]["mean_speed_ms"] == "m/s"
    assert df.attrs["units"]["turn_deg"] == "deg" and df.attrs["units"]["start_m"] == "m"
    sec = sectors_frame(flat, baseline=quick_result)
    assert sec.index.name == "sector" and sec.index[0] == 1
    assert sec["time_s"].sum() == pytest.approx(flat.laptime)
    assert sec["dt_s"].sum() == pytest.approx(0.25)


def test_a_moved_sweep_folder_is_still_read_and_old_absolute_paths_too(quick_result, tmp_path):
    from aerokit.core.results.sweep_index import index_results, result_cell, write_index

    first = tmp_path / "first"
    (first / "points").mkdir(parents=True)
    quick_result.save(first / "points" / "a.h5")
    old = quick_result.save(tmp_path / "elsewhere.h5")  # an index from before relative paths: absolute
    rows = [{"point": "a", "status": "ok", "laptime_s": quick_result.laptime,
             "result": result_cell(first, first / "points" / "a.h5")},
            {"point": "b", "status": "ok", "laptime_s": quick_result.laptime, "result": str(old.resolve())},
            {"point": "c", "status": "failed", "laptime_s": "", "result": ""}]
    write_index(first / "index.csv", [], rows)
    assert "points/a.h5" in (first / "index.csv").read_text()
    moved = tmp_path / "moved"
    first.rename(moved)
    found = index_results(moved / "index.csv")
    assert found == [("a", moved / "points" / "a.h5"), ("b", old.resolve())]
    assert index_results(moved) == found  # the folder names its index
    cmp = aerokit.compare(moved / "index.csv")
    assert list(cmp.laps.index) == ["a", "b"]
