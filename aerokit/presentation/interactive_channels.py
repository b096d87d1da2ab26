"""Every channel a result holds, as the report's lap analysis offers it: each trajectory entry
(state, control, algebraic, output) in a unit to read, the time integrals of the integrated
outputs, the design parameters of the devices as constant lines, the road and a few channels
derived from the chassis's (speed, elapsed time, total wheel torque, aero balance).

Nothing here names a plugin or a plugin's output. Each channel's group comes from the result
itself: a ``<device>.`` prefix names the device, the lap summaries name the component whose
channels they summarise, a channel ending in a wheel's suffix is that tyre's, and the rest is told
apart by its unit and description (aero coefficients and forces, the road's gravity terms, power
and torque of the drive and brakes); what is left is the chassis's.
"""

from __future__ import annotations

import re

import attrs
import numpy as np

from aerokit import analysis as an
from aerokit.analysis.integrals import cumulative, integrated_outputs, prefixed, shown_integral
from aerokit.analysis.traces import readable, wheel_torque
from aerokit.core.results.record import Result

WHEELS = ("fl", "fr", "rl", "rr")
#: the picker's tabs, in order (a device's own tab, ``device NAME``, follows them)
GROUPS = ("differences", "chassis", "tyres", "aero", "powertrain and energy", "road")
_AERO = re.compile(r"\baero|coefficient|downforce", re.I)
_ROAD = re.compile(r"\b3D\b|gravity|slope|bank|elevation", re.I)
_DRIVE = re.compile(r"motor|brake|battery|power|torque|energy|inverter", re.I)


@attrs.frozen
class Channel:
    """A channel as the report shows it: column prefix ``key``, ``label`` (the picker's, within its
    group), ``name`` (everywhere else), display ``unit``, picker tab ``group`` and column ``sub``
    within it (a tyre channel's wheel), decimals shown, and whether it is a difference."""

    key: str
    label: str
    name: str
    unit: str
    group: str
    sub: str = ""
    digits: int = 2
    delta: bool = False
    description: str = ""

    @property
    def axis(self) -> str:
        return f"{self.name} ({self.unit})" if self.unit and self.unit != "-" else self.name

    @property
    def meta(self) -> dict:
        """What the page's scripts need: axis label, name, unit, decimals, a difference or not."""
        return {"axis": self.axis, "name": self.name, "unit": "" if self.unit == "-" else self.unit,
                "digits": self.digits, "delta": self.delta}


def column_key(name: str, prefix: str = "ch_") -> str:
    """The data-source column prefix of a channel name (letters, digits and underscores only)."""
    return prefix + "".join(ch if ch.isalnum() else "_" for ch in name)


def _digits(values: np.ndarray) -> int:
    """Decimals that show about four significant figures of the channel's largest magnitude."""
    peak = float(np.nanmax(np.abs(values))) if np.size(values) and np.any(np.isfinite(values)) else 0.0
    if peak <= 0.0:
        return 2
    return int(min(5, max(0, 3 - np.floor(np.log10(peak)))))


def display(result: Result, unit: str, values: np.ndarray) -> tuple[np.ndarray, str]:
    """``values`` in ``unit`` as the report shows them: angles in deg, speeds in km/h, accelerations
    in g, and large forces, torques, powers and energies with a kilo or mega prefix."""
    v = np.asarray(values, float)
    if unit == "rad":
        return np.degrees(v), "deg"
    if unit == "rad/s" and np.nanmax(np.abs(v), initial=0.0) < 20.0:  # a rotation rate, not a shaft's speed
        return np.degrees(v), "deg/s"
    if unit == "m/s":
        return v * 3.6, "km/h"
    if unit == "m/s^2":
        return v / an.gravity(result), "g"
    if unit in ("N", "W", "N m", "J", "W s"):
        scale, shown = prefixed(unit, v)
        return v * scale, shown
    return v, unit


def _wheel(name: str) -> str:
    return next((w for w in WHEELS if name.endswith(f"_{w}")), "")


class _Owners:
    """Which group a channel of ``result`` belongs to (see the module docstring)."""

    def __init__(self, result: Result):
        self.kinds = {c["name"]: c["kind"] for c in result.components}
        self.devices = {n for n, k in self.kinds.items() if k == "device"}
        self.owner = {s.channel: s.component for s in result.summaries}
        self.states = {x["name"] for x in result.component_states}
        self.integrated = set(result.integrals)

    def group(self, name: str, unit: str, description: str) -> tuple[str, str]:
        head = name.split(".", 1)[0] if "." in name else ""
        if head:
            return f"device {head}", ""
        kind = self.kinds.get(self.owner.get(name, ""), "")
        if kind == "device":
            return f"device {self.owner[name]}", ""
        if kind == "tyre":
            return "tyres", _wheel(name)
        if kind == "powertrain" or name in self.integrated:
            return "powertrain and energy", ""
        if _AERO.search(description):
            return "aero", _wheel(name)
        if w := _wheel(name):
            return "tyres", w
        if name in self.states:
            return "powertrain and energy", ""
        if _ROAD.search(description):
            return "road", ""
        if _DRIVE.search(description) or unit == "N m":
            return "powertrain and energy", ""
        return "chassis", ""


def _label(name: str, group: str, wheel: str) -> str:
    """The picker's label: without the device's prefix in its tab, without the wheel in its column."""
    if group.startswith("device ") and "." in name:
        name = name.split(".", 1)[1]
    if wheel:
        name = name.removesuffix(f"_{wheel}")
    return name.replace("_", " ")


def catalogue(result: Result) -> list[tuple[Channel, np.ndarray]]:
    """Every channel of ``result`` with its values at the result's points, in the picker's order:
    derived chassis channels, then the trajectory in its order, the integrals, the devices'
    parameters and the road (the differences against a baseline are the report's own)."""
    out: list[tuple[Channel, np.ndarray]] = []
    owners = _Owners(result)

    def add(key, label, name, unit, group, values, sub="", description=""):
        v = np.asarray(values, float)
        out.append((Channel(key=key, label=label, name=name, unit=unit, group=group, sub=sub,
                            digits=_digits(v), description=description), v))

    add("speed", "speed", "speed", "km/h", "chassis", an.speed(result) * 3.6, description="speed over ground")
    add("time", "elapsed time", "elapsed time", "s", "chassis", result.t, description="time since the start line")
    for name, series in result.trajectory.items():
        values = np.asarray(series.values, float)
        if values.shape != np.shape(result.s) or values.dtype.kind not in "fiu":
            continue
        group, wheel = owners.group(name, series.unit, series.description)
        shown, unit = display(result, series.unit, values)
        label = _label(name, group, wheel)
        what = series.description.removesuffix(f" {wheel}") if wheel else series.description
        if what and what.replace(" ", "_") != name and len(what) <= 60:
            label = f"{label}: {what}"
        add(column_key(name), label, readable(name) if "." in name else name.replace("_", " "), unit, group,
            shown, wheel, series.description)
    if (lift := _aero_balance(result)) is not None:
        add("aero_balance", "aero balance (rear share)", "aero balance (rear share of downforce)", "%", "aero", lift,
            description="rear axle's share of the aerodynamic downforce")
    try:
        torque = wheel_torque(result)
    except (KeyError, TypeError):
        torque = None
    if torque is not None and np.shape(torque) == np.shape(result.s):
        shown, unit = display(result, "N m", torque)
        add("wheel_torque", "wheel torque, total", "wheel torque, total", unit, "powertrain and energy", shown,
            description="sum of the four wheel torques")
    for name in integrated_outputs(result):
        sh = shown_integral(result, name)
        group, _ = owners.group(name, result.trajectory[name].unit, result.trajectory[name].description)
        label = f"{_label(name, group, '')} integrated"
        add(column_key(name, "int_"), label, f"{readable(name)} integrated", sh.unit, group,
            cumulative(result, name) * sh.scale, description=f"time integral of {name} since the start line")
    for p in result.parameters:
        if "." in p.name:  # a device's design parameter (a static wing's angle): constant over the lap
            group, _ = owners.group(p.name, p.unit, "")
            add(column_key(p.name, "par_"), f"{_label(p.name, group, '')} (setting)", f"{readable(p.name)} (setting)",
                p.unit, group, np.full(np.shape(result.s), p.value), description="design parameter")
    out += _road(result)
    return out


def _aero_balance(result: Result) -> np.ndarray | None:
    """The rear axle's share of the downforce (%), from the aero lift at each wheel; None without it."""
    names = [f"F_lift_{w}" for w in WHEELS]
    if not all(n in result.trajectory for n in names):
        return None
    lift = [np.asarray(result[n], float) for n in names]
    total = sum(lift)
    with np.errstate(divide="ignore", invalid="ignore"):
        share = 100.0 * (lift[2] + lift[3]) / total
    return np.where(np.abs(total) > 1.0, share, np.nan)


def _road(result: Result) -> list[tuple[Channel, np.ndarray]]:
    """Curvature of the centre line, and elevation, slope and banking of a 3-D road, at the result's points."""
    tr = result.track

    def at(v):
        return np.interp(result.s, tr.s, np.asarray(v, float), period=tr.length)

    rows = [("kappa", "curvature", "1/km", at(tr.kappa) * 1000.0, "centre-line curvature (left +)")]
    if tr.three_dimensional:
        rows += [("elevation", "elevation", "m", at(tr.elevation - np.min(tr.elevation)), "above the lowest point"),
                 ("slope", "slope", "deg", np.degrees(at(tr.slope)), "uphill +"),
                 ("banking", "banking", "deg", np.degrees(at(tr.banking)), "right edge lower +")]
    return [(Channel(key=f"road_{k}", label=label, name=label, unit=unit, group="road", digits=_digits(v),
                     description=desc), v) for k, label, unit, v, desc in rows]


def ordered_groups(names: list[str]) -> list[str]:
    """The groups present, in the picker's order: the fixed ones, then each device's."""
    return [g for g in GROUPS if g in names] + sorted(g for g in names if g not in GROUPS)
