"""What the figures draw, as numpy: the racing line, the total wheel torque, the aero controls and
the static parameters that stand in for another run's controls, and the names used in titles and
labels. Shared by the matplotlib figures (:mod:`aerokit.presentation.plots`) and the interactive report
(:mod:`aerokit.presentation.interactive`), so both show the same thing."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

import numpy as np

from aerokit.core.contract.errors import ResultFileError
from aerokit.core.results.columns import racing_line
from aerokit.core.results.record import Parameter, Result

T = TypeVar("T")


def label(result: Result) -> str:
    """Short name of a result: its config file's stem, else the track name."""
    return Path(result.config_source).stem if result.config_source else result.track.name


def subject(result: Result, baseline: Result | None = None) -> str:
    """What a figure shows, for its title: ``c4 against c1 on catalunya``; the track is named only
    when it is not already the run's name (``quickstart``, not ``quickstart on quickstart``)."""
    names = label(result) + (f" against {label(baseline)}" if baseline is not None else "")
    track = result.track.name
    return names if names == track else f"{names} on {track}"


def readable(name: str) -> str:
    """A control or parameter name for a label: ``front_wing.angle_left`` -> ``front wing: angle left``."""
    return ": ".join(part.replace("_", " ") for part in name.split(".", 1))


def wheel_torque(result: Result) -> np.ndarray:
    """Total wheel torque (N m): the four wheel torques, else every control in N m."""
    names = [f"torque_{w}" for w in ("fl", "fr", "rl", "rr")]
    if all(n in result.trajectory for n in names):
        return sum(result[n] for n in names)
    return sum(result[n] for n in result.groups.get("controls", ()) if result.trajectory[n].unit == "N m")


def device_controls(result: Result) -> list[str]:
    """The controls of the result's devices (``<device>.<name>``, e.g. ``rear_wing.aoa``)."""
    return [n for n in result.groups.get("controls", ()) if "." in n]


def static_counterpart(result: Result, control: str) -> Parameter | None:
    """The static design parameter of ``result`` that plays the part of another run's aero
    control ``<device>.<name>``: the parameter of the same name, or for an angle of attack
    (``aoa``, ``angle``, ``angle_left``, ``angle_right``) the device's static ``angle``/``aoa``
    (a static front wing's ``front_wing.angle`` beside an active ``front_wing.angle_left``).
    A tilt has no counterpart in a wing that does not tilt."""
    device, name = control.split(".", 1)
    base = name.removesuffix("_left").removesuffix("_right")
    wanted = [control, f"{device}.{base}"] + ([f"{device}.angle", f"{device}.aoa"] if base in ("aoa", "angle") else [])
    for w in wanted:
        for p in result.parameters:
            if p.name == w:
                return p
    return None


def static_angles(result: Result) -> list[Parameter]:
    """The result's static device angles (design parameters ``<device>.<name>`` in deg)."""
    return [p for p in result.parameters if "." in p.name and p.unit == "deg"]


def unless_unreadable(name: str, draw: Callable[[], T], skipped: list[str] | None) -> T | None:
    """``draw()``, or None with ``"<name>: <reason>"`` appended to ``skipped`` when a file the
    figure needs (the result's aero map) cannot be read on this machine."""
    try:
        return draw()
    except ResultFileError as exc:
        if skipped is not None:
            skipped.append(f"{name}: {exc}")
        return None
