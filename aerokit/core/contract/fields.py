"""What a component's attrs ``Config`` is written with: fields with a unit and a description,
validators whose messages say what is allowed, and :class:`Param`, a design parameter.

Field metadata carries the unit and a one-line description (``field(unit="kg", doc="...")``),
used in messages, in ``aerokit check`` and in the result files. The TOML tables are turned into
these classes by :mod:`aerokit.core.config.structure`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import attrs

from .variables import ParamSpec


def field(*, unit: str = "-", doc: str = "", validator=None, default=attrs.NOTHING, range=None,
          scalar_ok: bool = False, **kw):
    """An attrs field carrying ``unit`` and ``doc`` metadata (and ``range`` for a :class:`Param`).

    ``scalar_ok``: a list-valued field also accepts a single number.
    """
    metadata = {"unit": unit, "doc": doc, "scalar_ok": scalar_ok}
    if range is not None:
        metadata["range"] = range
    return attrs.field(default=default, validator=validator, metadata=metadata, kw_only=True, **kw)


def format_value(x: Any) -> str:
    """A number or string as messages show it (floats in %g)."""
    return repr(x) if isinstance(x, str) else f"{x:g}" if isinstance(x, float) else str(x)


# --- validators with messages that say what is allowed -------------------------------------

def gt(bound: float):
    def check(_inst, attr, value):
        if not value > bound:
            raise ValueError(f"must be > {format_value(bound)} (got {format_value(value)})")
    return check


def ge(bound: float):
    def check(_inst, attr, value):
        if not value >= bound:
            raise ValueError(f"must be >= {format_value(bound)} (got {format_value(value)})")
    return check


def between(low: float, high: float):
    def check(_inst, attr, value):
        if not low <= value <= high:
            raise ValueError(f"must be between {format_value(low)} and {format_value(high)} (got {format_value(value)})")
    return check


def one_of(*choices: str):
    def check(_inst, attr, value):
        if value not in choices:
            raise ValueError(f"must be one of {', '.join(map(repr, choices))} (got {value!r})")
    return check


class KeyProblems(ValueError):
    """Raised by a validator of a table-valued field: one message per key inside the table."""

    def __init__(self, problems: Mapping[str, str]):
        self.problems = dict(problems)
        super().__init__("; ".join(f"{k}: {v}" for k, v in self.problems.items()))


def optional(check):
    """Accept None, otherwise apply ``check``."""
    def wrapped(inst, attr, value):
        if value is not None:
            check(inst, attr, value)
    return wrapped


def weights3(_inst, attr, value):
    if len(value) != 3 or any((not math.isfinite(w)) or w < 0 for w in value):
        raise ValueError(f"must be three weights >= 0 [r0, r1, r2] (got {list(value)})")


# --- design parameters ---------------------------------------------------------------------

@attrs.frozen(kw_only=True)
class Param:
    """A design parameter as a configuration gives it: a number (fixed) or a table
    ``{value, optimise, min, max}``. ``lower``/``upper`` hold the file's ``min``/``max`` (None: the
    field's allowed range applies); :meth:`spec` turns it into the model's :class:`ParamSpec`."""

    value: float
    optimise: bool = False
    lower: float | None = None
    upper: float | None = None

    def bounds(self, allowed: tuple[float, float]) -> tuple[float, float]:
        lo = allowed[0] if self.lower is None else self.lower
        hi = allowed[1] if self.upper is None else self.upper
        return lo, hi

    def spec(self, name: str, unit: str, allowed: tuple[float, float], **kw) -> ParamSpec:
        """The design parameter ``name`` of the model: this value, fixed or optimised within
        :meth:`bounds` of ``allowed``; ``kw``: the rest of :class:`ParamSpec` (scale, description)."""
        lo, hi = self.bounds(allowed)
        return ParamSpec(name=name, unit=unit, value=self.value, optimise=self.optimise, lower=lo, upper=hi, **kw)


def describe_fields(cls: type) -> list[tuple[str, str, str, Any]]:
    """(name, unit, doc, default) for each field of an attrs config class (for help and reports)."""
    return [(f.name, f.metadata.get("unit", "-"), f.metadata.get("doc", ""),
             None if f.default is attrs.NOTHING else f.default) for f in attrs.fields(cls)]
