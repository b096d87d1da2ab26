"""`aerokit plot` and `aerokit report`: files, refusals, errors, and a self-contained HTML report."""

from __future__ import annotations

from html.parser import HTMLParser

import pytest
from click.testing import CliRunner

from aerokit.cli import cli


@pytest.fixture(scope="module")
def result_file(quick_result, tmp_path_factory):
    from aerokit.core.results.hdf5 import write_result

    return write_result(quick_result, tmp_path_factory.mktemp("res") / "quick.h5")


@pytest.fixture
def runner():
    return CliRunner()


class _Collect(HTMLParser):
    """Tags, every attribute that could load something (src, href, srcset, data), style sheets and
    inline scripts of a page."""

    def __init__(self):
        super().__init__()
        self.tags, self.refs, self.styles, self.scripts, self.tables = [], [], [], 0, 0
        self._in = None

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        self.refs += [v for k, v in attrs if k in ("src", "href", "srcset", "data", "poster") and v]
        self.tables += tag == "table"
        self.scripts += tag == "script"
        self._in = tag

    def handle_data(self, data):
        if self._in == "style":
            self.styles.append(data)


def test_report_is_self_contained_interactive_html(runner, result_file, tmp_path):
    out = tmp_path / "report.html"
    res = runner.invoke(cli, ["report", str(result_file), "--baseline", str(result_file), "-o", str(out)])
    assert res.exit_code == 0, res.output
    text = out.read_text(encoding="utf-8")
    p = _Collect()
    p.feed(text)
    p.close()
    assert p.tags[0] == "html" and "body" in p.tags
    assert not p.refs  # no script, style sheet, image or link is loaded from anywhere
    assert "link" not in p.tags and "img" not in p.tags and "iframe" not in p.tags
    assert not [s for s in p.styles if "url(http" in s or "@import" in s]
    assert p.scripts >= 2 and "Bokeh" in text  # Bokeh's own code, inlined, and the document
    assert p.tables >= 8
    for heading in ("Lap and sector times", "Optimised setup", "Design parameters", "Physics checks", "GG envelope",
                    "Corners", "Solver", "Resolved configurations", "Figures"):
        assert f"<h2>{heading}" in text
    for fig in ("fig-run_toggles", "fig-channel_picker", "fig-traces", "fig-readout", "fig-map_controls",
                "fig-track_map", "fig-gg", "fig-aero_elements", "fig-aero_combined"):
        assert f'id="{fig}"' in text
    assert "Δtime" in text and "stack_picker" in text
    assert not list(tmp_path.glob(".*.tmp"))


def test_report_without_bokeh_says_how_to_install_it(runner, result_file, tmp_path, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "bokeh", None)  # import bokeh now raises ImportError
    out = tmp_path / "r.html"
    res = runner.invoke(cli, ["report", str(result_file), "-o", str(out)])
    assert res.exit_code == 2 and "pip install 'aerokit[report]'" in res.output and not out.exists()  # as README says


def test_report_refuses_to_overwrite(runner, result_file, tmp_path):
    out = tmp_path / "r.html"
    out.write_text("keep")
    res = runner.invoke(cli, ["report", str(result_file), "-o", str(out)])
    assert res.exit_code == 2 and "already exists" in res.output and out.read_text() == "keep"
    res = runner.invoke(cli, ["report", str(result_file), "-o", str(out), "--overwrite"])
    assert res.exit_code == 0 and out.read_text() != "keep"


@pytest.mark.parametrize("command", ["plot", "report"])
def test_missing_and_corrupt_files_are_named(runner, tmp_path, command, result_file):
    bad = tmp_path / "bad.h5"
    bad.write_bytes(b"not hdf5")
    for path in (tmp_path / "missing.h5", bad):
        args = [command, str(path)] + (["-o", str(tmp_path / "x.html")] if command == "report" else
                                        ["--out", str(tmp_path / "figs")])
        res = runner.invoke(cli, args)
        assert res.exit_code == 2, res.output
        assert str(path) in res.output
    res = runner.invoke(cli, [command, str(result_file), "--baseline", str(bad)]
                        + (["-o", str(tmp_path / "x.html")] if command == "report" else ["--out", str(tmp_path / "f")]))
    assert res.exit_code == 2 and str(bad) in res.output
    assert not (tmp_path / "x.html").exists()


def test_plot_writes_figures_and_refuses_to_overwrite(runner, result_file, tmp_path):
    out = tmp_path / "figs"
    res = runner.invoke(cli, ["plot", str(result_file), "--out", str(out), "--format", "svg"])
    assert res.exit_code == 0, res.output
    assert (out / "track_map.svg").is_file() and (out / "gg.svg").is_file()
    before = (out / "gg.svg").stat().st_mtime_ns
    res = runner.invoke(cli, ["plot", str(result_file), "--out", str(out), "--format", "svg"])
    assert res.exit_code == 2 and "already exist" in res.output and "--overwrite" in res.output
    assert (out / "gg.svg").stat().st_mtime_ns == before


def test_show_and_compare_print_corners_and_gg(runner, result_file):
    res = runner.invoke(cli, ["show", str(result_file)])
    assert res.exit_code == 0 and "corners" in res.output and "GG" in res.output and "g^2" in res.output
    res = runner.invoke(cli, ["compare", str(result_file), str(result_file)])
    assert res.exit_code == 0 and "GG envelope" in res.output and "per corner" in res.output
    import json

    res = runner.invoke(cli, ["compare", str(result_file), str(result_file), "--json"])
    data = json.loads(res.output)
    assert data["analysis"]["gg"][1]["change_percent"]["area"] == 0.0
    assert data["analysis"]["corners"]["corners"]


def test_matplotlib_and_bokeh_are_not_imported_with_aerokit():
    import subprocess
    import sys

    code = ("import sys, aerokit, aerokit.analysis, aerokit.presentation.console, aerokit.presentation.html_report; "
            "print('matplotlib' in sys.modules, 'bokeh' in sys.modules)")
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True).stdout.strip() == "False False"


def test_help_summaries_are_not_cut_after_an_abbreviation(runner):
    import click

    def commands(group, prefix=""):
        for name, cmd in group.commands.items():
            yield prefix + name, cmd
            if isinstance(cmd, click.Group):
                yield from commands(cmd, f"{prefix}{name} ")

    cut = [(name, cmd.get_short_help_str(limit=200)) for name, cmd in commands(cli)
           if cmd.get_short_help_str(limit=200).rsplit(" ", 1)[-1] in ("Eq.", "Eqs.", "Fig.", "Figs.", "e.g.", "cf.")]
    assert not cut
    res = runner.invoke(cli, ["--help"], terminal_width=120)
    assert "Aero maps: fit the Eq. (25) polynomials to CFD samples." in res.output
    assert "Write every figure of a result (the study's Figs. 7-12)." in res.output


def test_report_of_four_runs_gives_each_a_name_and_a_colour(runner, result_file, tmp_path):
    """Any number of runs: the same file four times (baseline included) is four runs, named apart."""
    import re

    out = tmp_path / "four.html"
    res = runner.invoke(cli, ["report", str(result_file), str(result_file), str(result_file),
                              "--baseline", str(result_file), "-o", str(out)])
    assert res.exit_code == 0, res.output
    text = out.read_text(encoding="utf-8")
    for name in ("quick (2)", "quick (3)", "quick (4)"):
        assert name in text
    for key in ("b", "r0", "r1", "r2"):
        assert f"map_cursor_{key}" in text


def test_report_channels_come_from_the_result(quick_result):
    """The picker's channels: every trajectory entry, grouped, with a unit; each run's colour distinct."""
    from aerokit.presentation.interactive_channels import catalogue
    from aerokit.presentation.interactive_data import BASE_COLOUR, run_colours

    chans = {c.key: c for c, _ in catalogue(quick_result)}
    for name in quick_result.trajectory:
        assert "ch_" + "".join(ch if ch.isalnum() else "_" for ch in name) in chans
    groups = {c.group for c in chans.values()}
    assert {"chassis", "tyres", "aero", "powertrain and energy", "road"} <= groups
    assert {c.sub for c in chans.values() if c.group == "tyres"} == {"fl", "fr", "rl", "rr"}
    assert chans["ch_delta"].unit == "deg" and chans["speed"].unit == "km/h"
    colours = run_colours(25)
    assert len(set(colours)) == 25 and BASE_COLOUR not in colours


def test_report_of_a_sweep_index_reports_its_solved_points_from_a_moved_folder(runner, quick_result, tmp_path):
    import shutil

    from aerokit.core.results.hdf5 import write_result
    from aerokit.core.results.sweep_index import write_index

    folder = tmp_path / "sweep"
    (folder / "points").mkdir(parents=True)
    for p in ("a", "b"):
        write_result(quick_result, folder / "points" / f"{p}.h5")
    rows = [{"point": p, "status": s, "laptime_s": 32.3, "result": f"points/{p}.h5"}
            for p, s in (("a", "ok"), ("b", "ok"), ("c", "failed"))]
    write_index(folder / "index.csv", [], rows)
    moved = tmp_path / "elsewhere"
    shutil.move(folder, moved)  # relative paths: the folder reports wherever it is
    out = tmp_path / "sweep.html"
    res = runner.invoke(cli, ["report", str(moved / "index.csv"), "-o", str(out)])
    assert res.exit_code == 0, res.output
    text = out.read_text(encoding="utf-8")
    assert text.count(">a<") + text.count('"a"') >= 1 and text.count('"b"') >= 1
    empty = tmp_path / "empty.csv"
    write_index(empty, [], rows[2:])
    res = runner.invoke(cli, ["report", str(empty), "-o", str(tmp_path / "e.html")])
    assert res.exit_code == 2 and "no solved point" in res.output and not (tmp_path / "e.html").exists()

