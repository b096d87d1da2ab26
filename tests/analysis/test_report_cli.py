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
    def __init__(self):
        super().__init__()
        self.tags, self.srcs, self.hrefs, self.tables = [], [], [], 0

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        a = dict(attrs)
        if tag == "img":
            self.srcs.append(a.get("src", ""))
        if "href" in a:
            self.hrefs.append(a["href"])
        self.tables += tag == "table"


def test_report_is_self_contained_html(runner, result_file, tmp_path):
    out = tmp_path / "report.html"
    res = runner.invoke(cli, ["report", str(result_file), "--baseline", str(result_file), "-o", str(out)])
    assert res.exit_code == 0, res.output
    text = out.read_text(encoding="utf-8")
    p = _Collect()
    p.feed(text)
    p.close()
    assert p.tags[0] == "html" and "body" in p.tags
    assert len(p.srcs) >= 6 and all(s.startswith("data:image/png;base64,") for s in p.srcs)
    assert p.tables >= 6 and not p.hrefs
    assert "http://" not in text and "https://" not in text
    for heading in ("Lap and sector times", "Optimised setup", "GG envelope", "Corners", "Solver"):
        assert heading in text
    assert not list(tmp_path.glob(".*.tmp"))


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


def test_matplotlib_is_not_imported_with_aerokit():
    import subprocess
    import sys

    code = "import sys, aerokit, aerokit.analysis, aerokit.report; print('matplotlib' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True).stdout.strip() == "False"
