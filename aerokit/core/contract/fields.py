"""What a component's attrs ``Config`` is written with: fields with a unit and a description,
validators whose messages say what is allowed, and :class:`Param`, a design parameter.

Field metadata carries the unit and a one-line description (``field(unit="kg", doc="...")``),
used in messages, in ``aerokit check`` and in the result files. The TOML tables are turned into
these classes by :mod:`aerokit.core.config.structure`.
"""

from __future__ import annotations

import math
import types
import typing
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

# each validator carries ``allowed``: what it accepts, as `aerokit plugins NAME` lists it

def _allowing(text: str):
    def mark(check):
        check.allowed = text
        return check
    return mark


def gt(bound: float):
    @_allowing(f"> {format_value(bound)}")
    def check(_inst, attr, value):
        if not value > bound:
            raise ValueError(f"must be > {format_value(bound)} (got {format_value(value)})")
    return check


def ge(bound: float):
    @_allowing(f">= {format_value(bound)}")
    def check(_inst, attr, value):
        if not value >= bound:
            raise ValueError(f"must be >= {format_value(bound)} (got {format_value(value)})")
    return check


def between(low: float, high: float):
    @_allowing(f"{format_value(low)} to {format_value(high)}")
    def check(_inst, attr, value):
        if not low <= value <= high:
            raise ValueError(f"must be between {format_value(low)} and {format_value(high)} (got {format_value(value)})")
    return check


def one_of(*choices: str):
    @_allowing(f"one of {', '.join(map(repr, choices))}")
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
    if allowed(check):
        wrapped.allowed = allowed(check)
    return wrapped


@_allowing("three weights >= 0 [r0, r1, r2]")
def weights3(_inst, attr, value):
    if len(value) != 3 or any((not math.isfinite(w)) or w < 0 for w in value):
        raise ValueError(f"must be three weights >= 0 [r0, r1, r2] (got {list(value)})")


def allowed(validator) -> str:
    """What ``validator`` accepts, in words ("" when it does not say): the ``allowed`` of the
    validators above, joined for a list of them."""
    if validator is None:
        return ""
    if hasattr(validator, "allowed"):
        return validator.allowed
    parts = getattr(validator, "_validators", None)  # attrs' and_ of a list of validators
    if parts:
        return ", ".join(a for a in map(allowed, parts) if a)
    return ""


def height_field(doc: str = "height at which its drag and side force act (default: vehicle h_rw)"):
    """The optional ``height`` (m) of a device's Config: where its drag and side force act (load
    transfer, Eqs. 20-21). ``Device.force_height()`` returns it when set, else the vehicle's
    rear-wing height ``h_rw``: a device that declares this field needs no ``force_height()``."""
    return field(unit="m", default=None, validator=optional(gt(0.0)), doc=doc)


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


def _plural(text: str) -> str:
    """'number' -> 'numbers', 'list of numbers' -> 'lists of numbers' (the first noun only)."""
    head, sep, rest = text.partition(" ")
    return (head if head.endswith("s") else head + "s") + sep + rest


def _type_text(tp: Any) -> str:
    """A field's type as a configuration writes it."""
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        return " or ".join(_type_text(a) for a in typing.get_args(tp) if a is not type(None))
    if tp is Param:
        return "number, or {value, optimise, min, max}"
    if origin in (tuple, list) or tp in (tuple, list):
        args = [a for a in typing.get_args(tp) if a is not Ellipsis]
        return f"list of {_plural(_type_text(args[0]))}" if args else "list"
    if tp is dict or origin is dict or tp is Mapping:
        return "table"
    return {float: "number", int: "integer", bool: "true or false", str: "string"}.get(tp, getattr(tp, "__name__",
                                                                                                 str(tp)))


def _plain(x: Any) -> Any:
    """A default as plain data (JSON and TOML): tuples as lists, a Param as its table."""
    if isinstance(x, Param):
        return {k: v for k, v in (("value", x.value), ("optimise", x.optimise), ("min", x.lower),
                                  ("max", x.upper)) if v is not None}
    if isinstance(x, (tuple, list)):
        return [_plain(v) for v in x]
    return x


def config_options(cls: type, prefix: str = "") -> list[dict[str, Any]]:
    """The keys of an attrs Config class, nested tables flattened to dotted keys: for each its
    ``key``, ``type``, ``default`` (plain data; absent when ``required``), ``range`` (what its
    validators or a Param's range allow, in words), ``unit`` and ``description``."""
    try:
        attrs.resolve_types(cls)
    except Exception:  # noqa: S110 - unresolved annotations are shown as written
        pass
    rows = []
    for f in attrs.fields(cls):
        if not f.init:
            continue
        key, meta, tp = prefix + f.name, f.metadata, f.type
        default = f.default
        if isinstance(default, attrs.Factory):  # type: ignore[arg-type]
            default = default.factory() if not default.takes_self else attrs.NOTHING
        if isinstance(tp, type) and attrs.has(tp) and tp is not Param:
            rows += config_options(tp, prefix=f"{key}.")
            continue
        rng = meta.get("range")
        rows.append({"key": key, "type": _type_text(tp) if not isinstance(tp, str) else tp,
                     "required": default is attrs.NOTHING,
                     "default": None if default is attrs.NOTHING else _plain(default),
                     "range": (f"{format_value(float(rng[0]))} to {format_value(float(rng[1]))}" if rng is not None
                               else allowed(f.validator)),
                     "unit": meta.get("unit", ""), "description": meta.get("doc", "")})
    return rows
