"""One sign convention for every difference (run minus baseline: negative is faster), checked in each
place that shows one: the analysis, `compare` (plain data, JSON and its tables), the figures, and the
HTML report's tables and interactive figures."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from aerokit import analysis as an
from aerokit.core.results.sign import delta_label, difference, percent_difference

from .synthetic import stadium


@pytest.fixture(scope="module")
def runs():
    """A baseline at 25 m/s and a faster run at 27 m/s on the same stadium."""
    base = stadium(v=lambda s: np.full_like(s, 25.0), source="/x/base.toml")
    fast = stadium(v=lambda s: np.full_like(s, 27.0), source="/x/fast.toml")
    assert fast.laptime < base.laptime
    return fast, base


def test_the_convention_itself():
    assert difference(9.0, 10.0) == -1.0 and percent_difference(9.0, 10.0) == pytest.approx(-10.0)
    assert percent_difference(0.0, 0.0) == 0.0 and np.isnan(percent_difference(1.0, 0.0))
    assert delta_label("time", "c4", "c1", "s") == "Δtime (s): c4 − c1"


def test_analysis_deltas_are_run_minus_baseline(runs):
    fast, base = runs
    gain = fast.laptime - base.laptime
    d = an.delta(fast, base)
    assert np.all(d.dspeed > 0) and d.dtime[-1] < 0
    cc = an.corner_comparison([("base", base), ("fast", fast)])
    assert cc["by_class"]["fast"]["lap"] == pytest.approx(gain)
    assert all(r["dt_segment_s"]["fast"] < 0 for r in cc["corners"])
    rows = an.gg_rows([("base", base), ("fast", fast)])  # the faster car corners harder: a larger area
    area, base_area = rows[1]["area"], rows[0]["area"]
    assert rows[1]["change_percent"]["area"] == pytest.approx(100 * (area - base_area) / base_area)
    assert rows[1]["change_percent"]["area"] > 0


def test_compare_data_json_and_tables(runs, tmp_path):
    from click.testing import CliRunner

    from aerokit.cli import cli
    from aerokit.core.results.hdf5 import write_result
    from aerokit.core.results.compare import comparison

    fast, base = runs
    gain = fast.laptime - base.laptime
    row = comparison([("base", base), ("fast", fast)])["table6"][1]
    assert row["delta_s"] == pytest.approx(gain) and row["delta_s"] < 0
    assert row["delta_percent"] == pytest.approx(100 * gain / base.laptime)
    paths = [write_result(r, tmp_path / f"{n}.h5") for n, r in (("base", base), ("fast", fast))]
    res = CliRunner().invoke(cli, ["compare", *map(str, paths), "--json"])
    data = json.loads(res.output)
    assert data["table6"][1]["delta_s"] == pytest.approx(gain)
    assert data["analysis"]["corners"]["by_class"]["fast"]["lap"] == pytest.approx(gain)
    res = CliRunner().invoke(cli, ["compare", *map(str, paths)], terminal_width=200)
    assert res.exit_code == 0, res.output
    assert f"{gain:+.3f}" in res.output and "negative is faster" in res.output
    assert "Δ lap time (s)" in res.output


def test_figures_draw_run_minus_baseline(runs):
    import matplotlib

    matplotlib.use("Agg")
    from aerokit.presentation import plots

    fast, base = runs
    axes = plots.speed_traces(fast, base).axes
    dspeed, dtime = axes[1].lines[0].get_ydata(), axes[2].lines[0].get_ydata()
    assert np.all(dspeed > 0) and dtime[-1] < 0
    assert axes[2].get_ylabel().startswith("Δtime (s)\nfast − base")
    title = plots.track_map(fast, base).axes[0].get_title()
    assert f"({fast.laptime - base.laptime:+.3f} s)" in title


def test_report_tables_and_figures_agree(runs):
    from aerokit.presentation.html_report import build_report
    from aerokit.presentation.interactive import ReportData, runs_of

    fast, base = runs
    gain = fast.laptime - base.laptime
    html = build_report([("fast", fast)], ("base", base))
    cells = re.findall(r'<span class="(neg|pos)">([^<]+)</span>', html)
    table6 = cells[0]
    assert table6 == ("neg", f"{gain:+.3f}")  # Δ lap time of the faster run: negative
    whole_lap = f"{gain:+.3f}"
    assert html.count(f'<span class="neg">{whole_lap}</span>') >= 2  # Table 6 and the corner table's whole lap
    assert "run − baseline: negative is faster" in html
    fig = ReportData(runs_of([("fast", fast)], ("base", base)))
    assert fig.source.data["delta_time_r0"][-1] == pytest.approx(an.delta(fast, base, fig.s).dtime[-1], abs=1e-4)
    assert fig.source.data["delta_time_r0"][-1] < 0 and np.all(fig.source.data["delta_speed_r0"] > 0)
