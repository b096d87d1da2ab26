"""Aerodynamic coefficients and polynomial aero maps (paper Section 4.3, Eqs. 25-26).

A device reports its effect as an :class:`AeroCoefficients` of coefficient *increments*; the
model sums them with the body's nominal coefficients (Eq. 26) and turns them into forces
(Eqs. 27-29, in :mod:`aerokit.core.ocp.model`). Maps are data: :class:`PolynomialAeroMap` reads the
polynomials of Eq. (25) from a TOML file, so a user's own CFD fit replaces Table 4 without code.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import attrs

from . import datafiles
from .errors import ConfigError

#: The force components of Eq. (25)/(26): lift per axle and per side, drag, side force per axle.
COMPONENTS = ("CL_front", "CL_rear", "CL_left", "CL_right", "CD", "CS_front", "CS_rear")


@attrs.frozen(kw_only=True)
class AeroCoefficients:
    """Coefficients (or increments) of the seven components; values may be floats or CasADi expressions."""

    CL_front: Any = 0.0
    CL_rear: Any = 0.0
    CL_left: Any = 0.0
    CL_right: Any = 0.0
    CD: Any = 0.0
    CS_front: Any = 0.0
    CS_rear: Any = 0.0

    def __add__(self, other: "AeroCoefficients") -> "AeroCoefficients":
        return AeroCoefficients(**{c: getattr(self, c) + getattr(other, c) for c in COMPONENTS})

    def scaled(self, factor: Any) -> "AeroCoefficients":
        return AeroCoefficients(**{c: getattr(self, c) * factor for c in COMPONENTS})

    @staticmethod
    def total(items: Iterable["AeroCoefficients"]) -> "AeroCoefficients":
        out = AeroCoefficients()
        for item in items:
            out = out + item
        return out


def _finite(x: int | float) -> bool:
    try:
        return math.isfinite(x)
    except OverflowError:  # an integer too large for a float
        return False


def _fits(x: int | float) -> bool:
    """Whether ``float(x)`` can be taken (not an integer too large for a float)."""
    return isinstance(x, float) or _finite(x)


def polynomial(coefficients: tuple[float, ...], angle: Any) -> Any:
    """Eq. (25): sum_{l=1..N} P(l) * angle**l (no constant term), by Horner's rule."""
    acc = 0.0
    for p in reversed(coefficients):
        acc = (acc + p) * angle
    return acc


@attrs.frozen(kw_only=True)
class MapElement:
    """The polynomials of one aero element (Table 4 row group), for its input in ``unit`` over ``range``."""

    name: str
    unit: str
    range: tuple[float, float]
    polynomials: Mapping[str, tuple[float, ...]]

    def delta(self, angle: Any) -> AeroCoefficients:
        """Eq. (25) for every component: the coefficient increments at ``angle`` (in ``unit``)."""
        return AeroCoefficients(**{c: polynomial(p, angle) for c, p in self.polynomials.items()})


@attrs.frozen(kw_only=True)
class PolynomialAeroMap:
    """Nominal body coefficients plus the polynomial elements of one vehicle's aero data."""

    source: str
    nominal: AeroCoefficients
    elements: Mapping[str, MapElement]
    description: str = ""

    def element(self, name: str, *, where: str = "") -> MapElement:
        try:
            return self.elements[name]
        except KeyError:
            avail = ", ".join(sorted(self.elements)) or "(none)"
            raise ConfigError(f"{where}: aero map {self.source} has no element {name!r}; it has: {avail}") from None

    @classmethod
    def load(cls, path: str | Path) -> "PolynomialAeroMap":
        """The map of TOML file ``path``: a regular text file of at most
        :data:`~.datafiles.AERO_MAP_MAX_BYTES` (ConfigError naming the file, never quoting it)."""
        path = Path(path)
        try:
            data = datafiles.parse_toml(datafiles.read_text(path, limit=datafiles.AERO_MAP_MAX_BYTES))
        except datafiles.Refused as exc:
            if str(exc) == "file not found":
                raise ConfigError(f"aero map file not found: {path}") from None
            raise ConfigError(f"aero map {path}: {exc}" + ("" if str(exc).startswith("not valid TOML") else
                                                           "; an aero map is a TOML text file")) from None
        return cls.from_mapping(data, source=str(path))

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], *, source: str) -> "PolynomialAeroMap":
        problems: list[str] = []
        allowed_top = {"description", "nominal", "elements"}
        for key in data:
            if key not in allowed_top:
                problems.append(f"{source}: {key}: unknown key; allowed: {', '.join(sorted(allowed_top))}")
        nominal, element_tables = data.get("nominal", {}), data.get("elements", {})
        for key, table, what in (("nominal", nominal, "the body's coefficients, e.g. CD = 0.36"),
                                 ("elements", element_tables, "one [elements.NAME] table per element")):
            if not isinstance(table, Mapping):
                problems.append(f"{source}: {key}: must be a table of {what} (got {table!r})")
        nominal = nominal if isinstance(nominal, Mapping) else {}
        element_tables = element_tables if isinstance(element_tables, Mapping) else {}
        nom: dict[str, float] = {}
        for key, val in nominal.items():
            if key not in COMPONENTS:
                problems.append(f"{source}: nominal.{key}: unknown component; allowed: {', '.join(COMPONENTS)}")
            elif not isinstance(val, (int, float)) or isinstance(val, bool) or not _finite(val):
                problems.append(f"{source}: nominal.{key}: must be a finite number (got {val!r})")
            else:
                nom[key] = float(val)
        elements: dict[str, MapElement] = {}
        for name, table in element_tables.items():
            where = f"{source}: elements.{name}"
            if not isinstance(table, Mapping):
                problems.append(f"{where}: must be a table")
                continue
            polys: dict[str, tuple[float, ...]] = {}
            unit, rng = "deg", None
            for key, val in table.items():
                if key == "unit":
                    if not isinstance(val, str):
                        problems.append(f"{where}.unit: must be a string, the unit of the angle, e.g. \"deg\" "
                                        f"(got {val!r})")
                    unit = str(val)
                elif key == "range":
                    if (not isinstance(val, list) or len(val) != 2
                            or not all(isinstance(x, (int, float)) and _fits(x) for x in val)
                            or not val[0] < val[1]):
                        problems.append(f"{where}.range: must be [low, high] with low < high (got {val!r})")
                    else:
                        rng = (float(val[0]), float(val[1]))
                elif key in COMPONENTS:
                    if not isinstance(val, list) or not all(isinstance(x, (int, float)) and not isinstance(x, bool)
                                                            and _fits(x) for x in val):
                        problems.append(f"{where}.{key}: must be a list of polynomial coefficients "
                                        f"P(1), P(2), ... (got {val!r})")
                    else:
                        polys[key] = tuple(float(x) for x in val)
                else:
                    problems.append(f"{where}.{key}: unknown key; allowed: unit, range, {', '.join(COMPONENTS)}")
            if rng is None and not any(p.startswith(f"{where}.range") for p in problems):
                problems.append(f"{where}.range: missing; give the angle range the polynomials were fitted over")
            if rng is not None:
                elements[name] = MapElement(name=name, unit=unit, range=rng, polynomials=polys)
        if problems:
            raise ConfigError(problems, source=source)
        return cls(source=source, nominal=AeroCoefficients(**nom), elements=elements,
                   description=str(data.get("description", "")))
