"""The defaults a configuration relies on: every value of a validated configuration that none of
its files sets, filled in by aerokit's schema or by a plugin's ``Config`` (``aerokit check
--defaults``)."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import attrs

from ..contract.fields import Param
from .load import RunConfig


def filled_defaults(cfg: RunConfig) -> list[dict[str, Any]]:
    """One row per default in use: ``key`` (its key path, ``devices.NAME.…`` by device name),
    ``value`` (plain data, None for "none"), ``unit`` and ``description``; sections in file order
    (vehicle, track, grid, solver, tyre, powertrain, devices)."""
    rows: list[dict[str, Any]] = []
    for prefix, obj in _sections(cfg):
        given = cfg.document.lookup(prefix)
        _walk(obj, given if isinstance(given, Mapping) else {}, prefix, rows)
    return rows


def _sections(cfg: RunConfig) -> list[tuple[str, Any]]:
    """(key path, validated object) of each section whose fields declare units and defaults."""
    return [("vehicle", cfg.vehicle), ("track", cfg.track), ("grid", cfg.grid), ("solver", cfg.solver),
            ("tyre", cfg.tyre.config), ("powertrain", cfg.powertrain.config),
            *[(f"devices.{d.name}", d.config) for d in cfg.devices]]


def value_unit(cfg: RunConfig, key: str) -> str | None:
    """The unit of the number at config key path ``key``, as the field that holds it declares it
    (``-``: dimensionless; a design parameter's ``min``, ``max`` and ``value`` share its unit);
    of coupled keys ``a+b``, their unit if they share one; None where no field declares one."""
    units = {_unit(cfg, part) for part in key.split("+")}
    return units.pop() if len(units) == 1 else None


def _unit(cfg: RunConfig, key: str) -> str | None:
    if key.startswith("aero.nominal."):
        return "-"  # a body coefficient
    obj, parts = None, []
    for prefix, section in _sections(cfg):
        if key.startswith(prefix + "."):
            obj, parts = section, key[len(prefix) + 1:].split(".")
            break
    for i, name in enumerate(parts):
        field = next((f for f in attrs.fields(type(obj)) if f.name == name), None) if attrs.has(type(obj)) else None
        if field is None:
            return None
        obj = getattr(obj, name)
        if i == len(parts) - 1 or isinstance(obj, Param) or not attrs.has(type(obj)):
            return field.metadata.get("unit")
    return None


def _walk(obj: Any, given: Mapping, prefix: str, rows: list[dict[str, Any]]) -> None:
    for f in attrs.fields(type(obj)):
        if not f.init:
            continue
        value = getattr(obj, f.name)
        key = f"{prefix}.{f.name}"
        if f.name in given:
            if attrs.has(type(value)) and not isinstance(value, Param) and isinstance(given[f.name], Mapping):
                _walk(value, given[f.name], key, rows)  # a table set in part: its other keys may be defaults
        elif attrs.has(type(value)) and not isinstance(value, Param):
            _walk(value, {}, key, rows)  # a whole table left out: each of its keys
        else:
            rows.append({"key": key, "value": plain(value), "unit": f.metadata.get("unit", "-"),
                         "description": f.metadata.get("doc", "")})


def plain(value: Any) -> Any:
    """A configuration value as TOML-like plain data (a design parameter as its table)."""
    if isinstance(value, Param):
        if not value.optimise:
            return value.value
        return {"value": value.value, "optimise": True,
                **({"min": value.lower} if value.lower is not None else {}),
                **({"max": value.upper} if value.upper is not None else {})}
    if isinstance(value, (tuple, list)):
        return [plain(v) for v in value]
    if isinstance(value, Mapping):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, Path):
        return str(value)
    if attrs.has(type(value)):
        return {f.name: plain(getattr(value, f.name)) for f in attrs.fields(type(value)) if f.init}
    return value
