"""Strings from files printed literally: emoji codes, line breaks and invisible characters in names."""

import math

import pytest

from aerokit.presentation.safetext import escape, escape_line
from tests.hostile.harness import Case, config, run_case


def _circle(folder, name):
    rows = ["x_m,y_m,w_tr_right_m,w_tr_left_m"] + [
        f"{100 * math.cos(t):.3f},{100 * math.sin(t):.3f},6,6" for t in (2 * math.pi * i / 400 for i in range(400))]
    (folder / name).write_text("\n".join(rows) + "\n", encoding="utf-8")
    return config(folder, f'[track]\npath = "{name.encode("unicode_escape").decode()}"\n[grid]\nstep = 10.0\n')


def _named(name):
    return lambda d: ["check", _circle(d, name)]


CASES = [
    Case("emoji codes in a track file's name", _named(":x: :white_check_mark: circle.csv"), 0,
         (":x: :white_check_mark: circle",), refuse=("\u274c", "\u2705")),
    Case("a zero-width space and a byte-order mark in a track file's name", _named("cir\u200bcle\ufeff.csv"), 0,
         ("cir\\u200bcle\\ufeff",), refuse=("cir\u200bcle",)),
    Case("a line break in a track file's name", _named("first\nsecond.csv"), 0, ("on first\\nsecond",)),
]


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_printed_literally(tmp_path, case):
    run_case(case, tmp_path)


def test_names_stay_on_one_line_and_invisible_characters_show():
    assert escape_line("a\nb\tc") == "a\\nb\\tc"
    assert escape("x\u200by\u2060z\u00ad") == "x\\u200by\\u2060z\\xad"
    assert escape("[bold]:x:[/]") == "\\[bold]:x:\\[/]"  # markup escaped; emoji codes are off in every console
