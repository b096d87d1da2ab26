"""Structuring TOML tables into frozen attrs classes, reporting every problem at once.

This is the small subset of cattrs' ideas aerokit needs (collect all errors, report key
paths, forbid unknown keys), built on ``attrs.fields`` and the field metadata of
:mod:`aerokit.core.contract.fields` (unit, description, allowed range of a :class:`Param`).
"""

from __future__ import annotations

import math
import types
import typing
from collections.abc import Mapping
from typing import Any

import attrs

from ..contract.errors import ConfigError
from ..contract.fields import KeyProblems, Param, format_value

#: the largest integer a configuration may give: integers reach C code (IPOPT, the BLAS) as a C int
C_INT_MAX = 2**31 - 1


def shown(value: Any, limit: int = 200) -> str:
    """``repr(value)`` for a message, at most ``limit`` characters (a long list is cut short)."""
    try:
        text = repr(value)
    except ValueError:  # an integer of more digits than Python converts to text
        return f"an integer of {value.bit_length()} bits" if isinstance(value, int) else "a value that cannot be shown"
    return text if len(text) <= limit else text[: limit - 3] + "..."


def finite(x: int | float) -> bool:
    """``math.isfinite(x)``, False for an integer too large for a float (not OverflowError)."""
    try:
        return math.isfinite(x)
    except OverflowError:
        return False


def _structure_param(data: Any, path: str, meta: Mapping[str, Any], problems: list[str]) -> Param | None:
    allowed = meta.get("range", (-math.inf, math.inf))
    unit = meta.get("unit", "-")
    if isinstance(data, bool) or not isinstance(data, (int, float, Mapping)):
        problems.append(f"{path}: must be a number ({unit}) or a table {{value, optimise, min, max}} "
                        f"(got {shown(data)})")
        return None
    if not isinstance(data, Mapping):
        data = {"value": data}
    known = {"value", "optimise", "min", "max"}
    ok = True
    for key in data:
        if key not in known:
            problems.append(f"{path}.{key}: unknown key; allowed: {', '.join(sorted(known))}")
            ok = False
    vals: dict[str, Any] = {}
    for key in ("value", "min", "max"):
        if key in data:
            x = data[key]
            if isinstance(x, bool) or not isinstance(x, (int, float)) or not finite(x):
                problems.append(f"{path}.{key}: must be a finite number in {unit} (got {shown(x)})")
                ok = False
            else:
                vals[key] = float(x)
    if "optimise" in data:
        if not isinstance(data["optimise"], bool):
            problems.append(f"{path}.optimise: must be true or false (got {shown(data['optimise'])})")
            ok = False
        else:
            vals["optimise"] = data["optimise"]
    if "value" not in vals and ok:
        if vals.get("optimise") and "min" in vals and "max" in vals:
            vals["value"] = 0.5 * (vals["min"] + vals["max"])
        else:
            problems.append(f"{path}.value: missing; give the fixed value (or the initial guess) in {unit}")
            ok = False
    if not ok:
        return None
    p = Param(value=vals["value"], optimise=vals.get("optimise", False), lower=vals.get("min"), upper=vals.get("max"))
    lo, hi = p.bounds(allowed)
    good = True
    for key, x in (("min", p.lower), ("max", p.upper), ("value", p.value)):
        if x is not None and not allowed[0] <= x <= allowed[1]:
            in_unit = f" {unit}" if unit and unit != "-" else ""
            problems.append(f"{path}.{key}: must be between {format_value(allowed[0])} and "
                            f"{format_value(allowed[1])}{in_unit} (got {format_value(x)})")
            good = False
    if good and not lo <= hi:
        problems.append(f"{path}: bounds are inverted: min {format_value(lo)} > max {format_value(hi)}")
        good = False
    if good and p.optimise and not lo <= p.value <= hi:
        problems.append(f"{path}.value: initial value {format_value(p.value)} lies outside [min, max] = "
                        f"[{format_value(lo)}, {format_value(hi)}]")
        good = False
    return p if good else None


_NUMBERS = frozenset({int, float})


def _all_finite(values) -> bool:
    try:
        return all(map(math.isfinite, values))
    except OverflowError:
        return False


# --- structuring -----------------------------------------------------------------------------

def _convert(value: Any, tp: Any, path: str, meta: Mapping[str, Any], problems: list[str]) -> Any:
    """Convert ``value`` to type ``tp``; on failure append a problem and return attrs.NOTHING."""
    unit = meta.get("unit", "-")
    unit_s = f" ({unit})" if unit not in ("-", "") else ""
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if value is None:
            return None
        return _convert(value, args[0], path, meta, problems)
    if tp is Param:
        p = _structure_param(value, path, meta, problems)
        return attrs.NOTHING if p is None else p
    if attrs.has(tp):
        if not isinstance(value, Mapping):
            keys = ", ".join(f.name for f in attrs.fields(tp) if f.init)
            problems.append(f"{path}: must be a table of {keys} (got {shown(value)})")
            return attrs.NOTHING
        return structure(tp, value, path=path, problems=problems)
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            problems.append(f"{path}: must be a number{unit_s} (got {shown(value)})")
            return attrs.NOTHING
        if not finite(value):
            problems.append(f"{path}: must be finite{unit_s} (got {shown(value)})")
            return attrs.NOTHING
        return float(value)
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            problems.append(f"{path}: must be an integer{unit_s} (got {shown(value)})")
            return attrs.NOTHING
        if not -C_INT_MAX - 1 <= value <= C_INT_MAX:
            bound = f"at most {C_INT_MAX}" if value > 0 else f"at least {-C_INT_MAX - 1}"
            problems.append(f"{path}: must be {bound}, a 32-bit integer as the solver takes it (got {shown(value)})")
            return attrs.NOTHING
        return value
    if tp is bool:
        if not isinstance(value, bool):
            problems.append(f"{path}: must be true or false (got {shown(value)})")
            return attrs.NOTHING
        return value
    if tp is str:
        if not isinstance(value, str):
            problems.append(f"{path}: must be a string (got {shown(value)})")
            return attrs.NOTHING
        return value
    if origin in (tuple, list):
        if isinstance(value, (int, float)) and not isinstance(value, bool) and meta.get("scalar_ok"):
            value = [value]
        if not isinstance(value, (list, tuple)):
            problems.append(f"{path}: must be a list (got {shown(value)})")
            return attrs.NOTHING
        args = typing.get_args(tp)
        item_t = args[0] if args else Any
        if item_t is float and set(map(type, value)) <= _NUMBERS and _all_finite(value):
            out = list(map(float, value))  # the common case at once (a list of 60,000 sectors)
            return tuple(out) if origin is tuple else out
        out = []
        bad = False
        for i, item in enumerate(value):
            conv = item if item_t is Any else _convert(item, item_t, f"{path}[{i}]", meta, problems)
            bad |= conv is attrs.NOTHING
            out.append(conv)
        if bad:
            return attrs.NOTHING
        return tuple(out) if origin is tuple else out
    if (tp is dict or origin is dict) and not isinstance(value, Mapping):
        problems.append(f"{path}: must be a table (got {shown(value)})")
        return attrs.NOTHING
    if tp is Any or tp is dict or origin is dict:
        return value
    return value


def structure(cls: type, data: Mapping[str, Any], *, path: str, problems: list[str]) -> Any:
    """Build ``cls`` from ``data``; append ``"path.key: message"`` problems instead of raising.

    Returns the instance, or ``attrs.NOTHING`` when any problem was found inside this table.
    """
    start = len(problems)
    attrs.resolve_types(cls)
    fields = {f.name: f for f in attrs.fields(cls) if f.init}
    prefix = f"{path}." if path else ""
    for key in data:
        if key not in fields:
            allowed = ", ".join(sorted(fields)) or "(none)"
            problems.append(f"{prefix}{key}: unknown key; allowed keys here: {allowed}")
    kwargs: dict[str, Any] = {}
    for name, f in fields.items():
        meta = f.metadata
        if name not in data:
            if f.default is attrs.NOTHING:
                unit = meta.get("unit", "-")
                what = meta.get("doc", "")
                problems.append(f"{prefix}{name}: missing (required{', ' + what if what else ''}"
                                f"{', in ' + unit if unit not in ('-', '') else ''})")
            continue
        value = _convert(data[name], f.type, f"{prefix}{name}", meta, problems)
        if value is attrs.NOTHING:
            continue
        if f.validator is not None:
            try:
                f.validator(None, f, value)
            except KeyProblems as exc:
                problems.extend(f"{prefix}{name}.{key}: {msg}" for key, msg in exc.problems.items())
                continue
            except (ValueError, TypeError) as exc:
                problems.append(f"{prefix}{name}: {exc}")
                continue
        kwargs[name] = value
    if len(problems) > start:
        return attrs.NOTHING
    try:
        return cls(**kwargs)
    except (ValueError, TypeError) as exc:
        problems.append(f"{path or '(top level)'}: {exc}")
        return attrs.NOTHING


def load_component_config(cls: type, data: Mapping[str, Any], *, path: str, source: str) -> Any:
    """Structure one component's table, raising a single ConfigError that lists every problem."""
    problems: list[str] = []
    out = structure(cls, data, path=path, problems=problems)
    if problems:
        raise ConfigError([f"{source}: {p}" for p in problems], source=source)
    return out
