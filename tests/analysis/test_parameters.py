"""Design parameters at a bound are found with a tolerance of the bound's scale, so their
sensitivity is shown; every column of the console's parameter table has a header."""

from __future__ import annotations

import math

import attrs
import pytest
from rich.console import Console

from aerokit.analysis.parameters import bound_reached, parameter_rows, sensitivity_text
from aerokit.core.results.record import Parameter
from aerokit.presentation.console import summary

from .synthetic import circle


def _p(value, lower=0.0, upper=10.0, optimised=True, sensitivity=float("nan"), name="front_wing.angle"):
    return Parameter(name=name, value=value, unit="deg", optimise=optimised, lower=lower, upper=upper,
                     sensitivity=sensitivity)


@pytest.mark.parametrize("value, lower, upper, expected", [
    (9.999983, 0.0, 10.0, "upper"),  # an interior point stops just inside an active bound
    (10.0, 0.0, 10.0, "upper"),
    (0.0004, 0.0, 30.0, "lower"),  # 1e-4 of a 30-degree range is 0.003 deg
    (9.99, 0.0, 10.0, None),  # a millidegree-scale tolerance, not a sloppy one
    (5.0, 0.0, 10.0, None),
    (0.50006, 0.5, 0.9, None), (0.50003, 0.5, 0.9, "lower"),  # a split in [0.5, 0.9]: 4e-5 of its range
    (5e-5, 0.0, math.inf, "lower"),  # an open range: of the bound's size, at least 1
])
def test_at_bound_relative_to_the_range(value, lower, upper, expected):
    assert bound_reached(_p(value, lower, upper)) == expected


def test_fixed_parameters_are_never_at_a_bound():
    assert bound_reached(_p(10.0, optimised=False)) is None


def test_rows_say_what_the_sensitivity_is_of():
    res = attrs.evolve(circle(), parameters=(
        _p(9.999983, sensitivity=-0.0105), _p(7.5, 0.0, 30.0, sensitivity=1e-9, name="rear_wing.angle"),
        _p(0.7, 0.0, 1.0, optimised=False, sensitivity=2.5, name="brake_balance")))
    at, inside, fixed = parameter_rows(res)
    assert at["bound"] == "upper" and at["sensitivity"] == -0.0105 and at["of"] == "the upper bound"
    assert sensitivity_text(at) == "-0.0105 s/deg (of the upper bound)"
    assert math.isnan(inside["sensitivity"]) and sensitivity_text(inside) == "0 (optimum inside the bounds)"
    assert fixed["of"] == "the value" and fixed["setting"] == "fixed"


def test_console_summary_shows_the_sensitivity_at_the_bound_under_headed_columns():
    res = attrs.evolve(circle(), parameters=(_p(9.999983, sensitivity=-0.0105),))
    console = Console(width=200, record=True)
    console.print(summary(res))
    text = console.export_text()
    assert "-0.0105 s/deg (of the upper bound)" in text
    assert "optimised in [0, 10], at the upper bound" in text
    header = next(line for line in text.splitlines() if "parameter" in line and "value" in line)
    assert "how it was set" in header and "d lap / d value" in header
    cols = [c.strip() for c in header.strip().strip("┃│").split("┃" if "┃" in header else "│")]
    assert all(cols), header  # no column without a header
