"""What the components integrate over a lap and the states they carry, along the lap (numpy only).

Nothing here knows a component's channels by name: the integrated outputs are the ones the result
integrates (``Result.integrals``, declared ``integrate=True``), the states the ones it records
(``Result.component_states``), and the units they are shown in come from the lap summaries the
components declared (``Result.summaries``); see docs/analysis.md.
"""

from __future__ import annotations

import attrs
import numpy as np

from aerokit.core.results.record import Result

#: SI prefixes for a channel shown without a declared unit of display
_PREFIXES = ((1e6, "M"), (1e3, "k"))


@attrs.frozen
class Shown:
    """A channel as a figure shows it: ``values * scale`` in ``unit``, named ``label``."""

    channel: str
    label: str
    unit: str
    scale: float


def integrated_outputs(result: Result) -> list[str]:
    """The outputs the result integrates over the lap that it also samples, in its order."""
    return [k for k in result.integrals if k in result.trajectory]


def states(result: Result) -> list[dict]:
    """The component states the result records and samples (their records: name, unit, closure,
    start, bounds, end bounds, display unit and scale)."""
    return [x for x in result.component_states if x["name"] in result.trajectory]


def cumulative(result: Result, channel: str) -> np.ndarray:
    """The time integral of ``channel`` since the first point (trapezoidal in time), at the result's
    points, in the unit of its integral (``Result.integrals[channel]["unit"]``)."""
    y, t = np.asarray(result[channel], float), np.asarray(result.t, float)
    return np.concatenate([[0.0], np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(t))])


def prefixed(unit: str, values: np.ndarray) -> tuple[float, str]:
    """A scale and unit for ``values`` in ``unit``: kilo or mega when the largest magnitude calls for it."""
    peak = float(np.nanmax(np.abs(values))) if np.size(values) else 0.0
    for factor, prefix in _PREFIXES:
        if peak >= 10 * factor and unit and unit[0].isalpha():
            return 1.0 / factor, prefix + unit
    return 1.0, unit


def shown_integral(result: Result, channel: str) -> Shown:
    """How the integral of ``channel`` is shown: in the unit and scale of the first lap summary that
    takes an integral of it (a powertrain's energy in kWh), else in its own unit, prefixed."""
    for s in result.summaries:
        if s.channel == channel and s.take in ("net", "positive", "negative"):
            return Shown(channel, f"{channel} integrated", s.unit, s.scale)
    unit = result.integrals[channel]["unit"]
    scale, unit = prefixed(unit, cumulative(result, channel))
    return Shown(channel, f"{channel} integrated", unit, scale)


def shown_output(result: Result, channel: str) -> Shown:
    """How an integrated output itself is shown: in its unit, prefixed."""
    scale, unit = prefixed(result.trajectory[channel].unit, result[channel])
    return Shown(channel, channel, unit, scale)


def shown_state(record: dict) -> Shown:
    """How a component state is shown: in its display unit and scale when it declares one."""
    unit, scale = record.get("display_unit") or "", record.get("display_scale", 1.0)
    if not unit:
        unit, scale = record.get("unit", ""), 1.0
    return Shown(record["name"], record["name"], unit, float(scale))
