"""The aero map of a result (Figs. 7 and 8 of the study): each element's increments over its range,
and the car's total coefficients over symmetric front and rear wing angles (numpy only).

The map is the ``[aero] map`` file named in the result's resolved config (paths there are
absolute), read with :class:`aerokit.core.contract.aero.PolynomialAeroMap`. Which elements form the front
and the rear wing of Fig. 8 is read from the map itself: elements whose range starts at 0 deg
(angles of attack, not the +-tilt) are *front* when their largest increment of front-axle lift
exceeds that of rear-axle lift, else *rear*; all front elements move together (symmetric
actuation), as do all rear ones.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import attrs
import numpy as np

from aerokit.core.contract.aero import COMPONENTS, AeroCoefficients, MapElement, PolynomialAeroMap
from aerokit.core.contract.errors import ResultFileError
from aerokit.core.results.record import Result


def aero_map(result: Result) -> PolynomialAeroMap | None:
    """The result's aero map, or None when the config names none. Raises ResultFileError if the
    named file cannot be read (e.g. the result was moved to another machine)."""
    try:
        cfg = tomllib.loads(result.config_text)
    except tomllib.TOMLDecodeError as exc:
        raise ResultFileError(f"the result's embedded config is not valid TOML: {exc}") from None
    path = cfg.get("aero", {}).get("map")
    if not path:
        return None
    src = Path(path)
    if not src.is_absolute() and result.config_source:
        src = Path(result.config_source).parent / src
    try:
        return PolynomialAeroMap.load(src)
    except Exception as exc:  # ConfigError and OS errors: the map is not available here
        raise ResultFileError(f"aero map {src} of the result cannot be read: {exc}") from None


def element_curves(element: MapElement, samples: int = 61) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Angles over the element's range and each component's increment (only components it has)."""
    angle = np.linspace(element.range[0], element.range[1], samples)
    d = element.delta(angle)
    return angle, {c: np.asarray(getattr(d, c)) * np.ones_like(angle) for c in COMPONENTS
                   if c in element.polynomials}


def wing_groups(amap: PolynomialAeroMap) -> tuple[list[MapElement], list[MapElement]]:
    """The front and rear angle-of-attack elements (see the module docstring)."""
    front, rear = [], []
    for e in amap.elements.values():
        if e.range[0] != 0.0:
            continue
        _, curves = element_curves(e)
        f = float(np.max(np.abs(curves.get("CL_front", [0.0]))))
        r = float(np.max(np.abs(curves.get("CL_rear", [0.0]))))
        (front if f > r else rear).append(e)
    return front, rear


def element_title(element: MapElement) -> str:
    """A readable name of an aero-map element, read from what it does (as :func:`wing_groups`):
    front or rear wing by its larger lift increment on the front or rear axle, a left or right
    element when it loads one side (at least twice the other), a tilt when its range is about
    zero, else an angle of attack; the map's own name follows in brackets, e.g. ``front wing, left
    element: angle of attack (FW_L)``."""
    _, curves = element_curves(element)

    def peak(component):
        return float(np.max(np.abs(curves.get(component, [0.0]))))

    where = "front wing" if peak("CL_front") > peak("CL_rear") else "rear wing"
    left, right = peak("CL_left"), peak("CL_right")
    side = ", left element" if left > 2 * right else ", right element" if right > 2 * left else ""
    kind = "tilt" if element.range[0] < 0.0 < element.range[1] else "angle of attack"
    return f"{where}{side}: {kind} ({element.name})"


@attrs.frozen(kw_only=True, eq=False)
class CombinedMap:
    """Totals over a grid of front angle ``front`` (deg, columns) and rear angle ``rear`` (deg, rows):
    downforce coefficient ``CDF`` = -CL, rear share of downforce ``balance`` = CL_rear / CL, drag ``CD``."""

    front: np.ndarray
    rear: np.ndarray
    CDF: np.ndarray
    balance: np.ndarray
    CD: np.ndarray
    front_names: tuple[str, ...]
    rear_names: tuple[str, ...]


def combined_map(amap: PolynomialAeroMap, samples: int = 41) -> CombinedMap | None:
    """Fig. 8: the car's coefficients with all front and all rear elements at common angles."""
    front, rear = wing_groups(amap)
    if not front or not rear:
        return None
    fa = np.linspace(max(e.range[0] for e in front), min(e.range[1] for e in front), samples)
    ra = np.linspace(max(e.range[0] for e in rear), min(e.range[1] for e in rear), samples)
    F, R = np.meshgrid(fa, ra)
    total = AeroCoefficients.total([amap.nominal] + [e.delta(F) for e in front] + [e.delta(R) for e in rear])

    def grid(x):
        return np.asarray(x, float) * np.ones_like(F)

    cl = grid(total.CL_front) + grid(total.CL_rear)
    return CombinedMap(front=fa, rear=ra, CDF=-cl, balance=grid(total.CL_rear) / cl, CD=grid(total.CD),
                       front_names=tuple(e.name for e in front), rear_names=tuple(e.name for e in rear))
