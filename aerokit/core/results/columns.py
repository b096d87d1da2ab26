"""The columns of a result's tables (``Result.to_pandas``, ``to_xarray``, CSV and Parquet): the
time, quantities derived from the chassis (speed, the racing line, curvatures, accelerations in
g), then the trajectory, with units written CF-style (``1`` for a dimensionless value) and every
angle in one unit, ``rad`` or ``deg`` (docs/results-format.md, "Tables").

Only the chassis's own channels (``vx``, ``vy``, ``r``, ``n``, ``ax``, ``ay``, ``time_per_metre``)
are used; a derived column whose inputs a result lacks is left out, and one whose name a
trajectory channel already has gives way to it.
"""

from __future__ import annotations

import math
import re
import tomllib
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .record import Parameter, Result

#: gravitational acceleration for g units when the result's config does not say otherwise
STANDARD_GRAVITY = 9.81
ANGLE_UNITS = ("rad", "deg")
#: a unit factor: an angle, an optional power (rad^2), separated by spaces, '*' or '/'
_TOKEN = re.compile(r"(?P<sep>^|[ */])(?P<angle>rad|deg)(?:\^(?P<power>-?\d))?(?=$|[ */^])")


def gravity(result: Result) -> float:
    """The run's gravitational acceleration (m/s^2), read from its resolved config."""
    try:
        g = tomllib.loads(result.config_text).get("vehicle", {}).get("gravity", STANDARD_GRAVITY)
        return float(g)
    except (tomllib.TOMLDecodeError, TypeError, ValueError, AttributeError):
        return STANDARD_GRAVITY


def racing_line(result: Result) -> tuple[np.ndarray, np.ndarray]:
    """(x, y) of the car at its collocation points: the centre line offset by n along its normal."""
    tr = result.track
    L = tr.length
    h = np.interp(result.s, tr.s, np.unwrap(tr.heading))
    xc = np.interp(result.s, tr.s, tr.x, period=L)
    yc = np.interp(result.s, tr.s, tr.y, period=L)
    n = result["n"]
    return xc - n * np.sin(h), yc + n * np.cos(h)


def _periodic_gradient(values: np.ndarray, s: np.ndarray, length: float) -> np.ndarray:
    """d(values)/ds at the points ``s`` of a closed lap (central differences across the start line)."""
    if s.size < 3:
        return np.full(s.shape, np.nan)
    ext_s = np.concatenate([[s[-1] - length], s, [s[0] + length]])
    ext_v = np.concatenate([[values[-1]], values, [values[0]]])
    return np.gradient(ext_v, ext_s)[1:-1]


def path_curvature(result: Result) -> np.ndarray:
    """Curvature (1/m, left +) of the path the car's centre of gravity drives: the rate of its
    course angle (heading plus slip angle beta = atan2(vy, vx)) per metre driven, (r + dbeta/dt) / V."""
    s = np.asarray(result.s, float)
    vx, vy = np.asarray(result["vx"], float), np.asarray(result["vy"], float)
    v = np.hypot(vx, vy)
    beta = np.unwrap(np.arctan2(vy, vx))
    if "time_per_metre" in result.trajectory:
        s_f = np.asarray(result["time_per_metre"], float)
    else:
        s_f = _periodic_gradient(np.asarray(result.t, float), s, result.track.length)
    beta_rate = _periodic_gradient(beta, s, result.track.length) / s_f
    with np.errstate(divide="ignore", invalid="ignore"):
        return (np.asarray(result["r"], float) + beta_rate) / v


def _derived(result: Result) -> dict[str, tuple[str, str, object]]:
    """name -> (unit, description, what computes its values from the result, or None)."""
    tr = result.track

    def has(*names: str) -> bool:
        return all(n in result.trajectory for n in names)

    g = gravity(result)
    return {
        "speed": ("m/s", "speed over ground, sqrt(vx^2 + vy^2)",
                  (lambda: np.hypot(result["vx"], result["vy"])) if has("vx", "vy") else None),
        "x": ("m", "x of the racing line (the centre line offset by n)",
              (lambda: racing_line(result)[0]) if has("n") else None),
        "y": ("m", "y of the racing line (the centre line offset by n)",
              (lambda: racing_line(result)[1]) if has("n") else None),
        "kappa": ("1/m", "curvature of the centre line at s (left +)",
                  lambda: np.interp(result.s, tr.s, tr.kappa, period=tr.length)),
        "kappa_path": ("1/m", "curvature of the path the car drives (left +), (r + dbeta/dt) / speed",
                       (lambda: path_curvature(result)) if has("vx", "vy", "r") else None),
        "g_long": ("1", f"longitudinal acceleration ax in units of gravity ({g:g} m/s^2, forward +)",
                   (lambda: np.asarray(result["ax"], float) / g) if has("ax") else None),
        "g_lat": ("1", f"lateral acceleration ay in units of gravity ({g:g} m/s^2, left +)",
                  (lambda: np.asarray(result["ay"], float) / g) if has("ay") else None),
    }


def convert_unit(unit: str, angles: str = "rad") -> tuple[str, float]:
    """(the unit as a table writes it, the factor its values are multiplied by): ``-`` (and an
    empty unit) becomes ``1``; every ``rad`` or ``deg`` factor becomes ``angles``
    (``deg/s`` -> ``rad/s`` with pi/180)."""
    if angles not in ANGLE_UNITS:
        raise ValueError(f"angles: one of {', '.join(ANGLE_UNITS)} (got {angles!r})")
    if unit in ("-", ""):
        return "1", 1.0
    factor = 1.0
    per = math.pi / 180.0 if angles == "rad" else 180.0 / math.pi  # of a unit of the other kind

    def swap(m: re.Match) -> str:
        nonlocal factor
        if m["angle"] != angles:
            below = m["sep"] == "/"
            power = int(m["power"] or 1)
            factor *= per ** (-power if below else power)
        return m["sep"] + angles + (f"^{m['power']}" if m["power"] else "")

    return _TOKEN.sub(swap, unit), factor


def table_columns(result: Result, angles: str = "rad") -> dict[str, tuple[np.ndarray, str, str]]:
    """Every column of the result's table in order, as name -> (values, unit, description): ``t``,
    the derived quantities, then the trajectory (states, controls, algebraics, outputs)."""
    out: dict[str, tuple[np.ndarray, str, str]] = {
        "t": (np.asarray(result.t, float), "s", "time since the start of the lap")}
    for name, (unit, description, compute) in _derived(result).items():
        if compute is not None and name not in result.trajectory:
            out[name] = (np.asarray(compute(), float), unit, description)
    for name, series in result.trajectory.items():
        out[name] = (np.asarray(series.values), series.unit, series.description)
    converted = {}
    for name, (values, unit, description) in out.items():
        unit, factor = convert_unit(unit, angles)
        converted[name] = (values * factor if factor != 1.0 else values, unit, description)
    return converted


def table_parameters(result: Result, angles: str = "rad") -> dict[str, dict]:
    """The design parameters in the table's units: value, unit, optimised, lower, upper and the
    sensitivity in s per (table) unit."""
    out = {}
    for p in result.parameters:
        unit, f = convert_unit(p.unit, angles)
        out[p.name] = {"value": p.value * f, "unit": unit, "optimised": p.optimise, "lower": p.lower * f,
                       "upper": p.upper * f, "sensitivity_s_per_unit": p.sensitivity / f}
    return out

