"""The one sign convention of every difference aerokit shows: the run minus its baseline.

A Δ of a time is therefore negative when the run is faster (it needs less time), a Δ of a speed
positive when it is faster, and a percentage is of the baseline's value. ``aerokit compare``,
``show``, ``plot``, the HTML report and the analysis functions all compute their differences
with :func:`difference` and :func:`percent_difference` and name them with :func:`delta_label`,
so a number means the same thing wherever it is shown.
"""

from __future__ import annotations

from typing import Any

#: how every time difference reads (for table headers and notes)
TIME_NOTE = "run − baseline: negative is faster"


def difference(value: Any, baseline: Any) -> Any:
    """``value - baseline`` (numbers or numpy arrays): the run minus its baseline."""
    return value - baseline


def percent_difference(value: float, baseline: float) -> float:
    """100 (value - baseline) / baseline; 0 when both are 0, NaN when only the baseline is."""
    if baseline == 0.0:
        return 0.0 if value == 0.0 else float("nan")
    return 100.0 * difference(value, baseline) / baseline


def delta_label(quantity: str, run: str, baseline: str, unit: str = "") -> str:
    """The name of a difference, saying which run is subtracted: ``Δspeed (km/h): c4 − c1``."""
    return f"Δ{quantity}" + (f" ({unit})" if unit else "") + f": {run} − {baseline}"
