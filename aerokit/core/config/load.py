"""The run configuration: one TOML file (optionally extending others) validated into one
immutable :class:`RunConfig`.

Validation collects every problem before failing: each names the file the key came from, the
key path and what is allowed. Unknown keys are errors. Plugin sections (``[tyre]``,
``[powertrain]``, ``[[devices]]``) are validated by the named plugin's own ``Config`` class.
Variants of a configuration (a sweep point, a value perturbed for a sensitivity, ``--repair``)
are derived from it in memory with :meth:`RunConfig.with_values`, which validates the changed
data the same way.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import attrs

from ..contract import datafiles
from ..contract.aero import COMPONENTS, PolynomialAeroMap
from ..contract.errors import ConfigError, PluginError
from .document import Document, lookup
from .laws import law_config
from .schema import ComponentConfig, GridConfig, SolverConfig, TrackConfig
from .structure import finite, shown, structure
from .vehicle import VehicleConfig


@attrs.frozen(kw_only=True)
class RunConfig:
    """A validated run configuration. ``data`` and ``text`` are its document's, so the three
    views (objects, data, TOML) cannot drift apart; a variant is a new RunConfig."""

    document: Document = attrs.field(repr=False)
    registry: Any = attrs.field(repr=False, eq=False)  # the plugin registry it was validated against
    source: str
    base_dir: Path
    vehicle: VehicleConfig
    tyre: ComponentConfig
    powertrain: ComponentConfig
    devices: tuple[ComponentConfig, ...]
    aero_map: Path | None
    track: TrackConfig
    grid: GridConfig
    solver: SolverConfig
    aero_nominal: tuple[tuple[str, float], ...] = ()  # [aero] nominal coefficients replacing the map's
    sensitivities: tuple[str, ...] = ()  # config key paths whose d(lap time)/d(value) is reported
    sensitivity_step: float = 1e-3  # relative step of the Lagrangian's central difference

    @property
    def data(self) -> dict:
        """The resolved configuration as plain data (read only: derive a variant to change it)."""
        return self.document.data

    @property
    def text(self) -> str:
        """The resolved configuration as TOML."""
        return self.document.text

    def with_values(self, values: Mapping[str, Any], *, drop: tuple[str, ...] = (),
                    origin: str | None = None) -> "RunConfig":
        """This configuration with each dotted key of ``values`` set (``devices.NAME.…`` by device
        name) and the sections ``drop`` removed, validated again; ConfigError if it is not valid.
        ``origin``: what messages about the keys set name as their source (default: the file
        that set them before)."""
        try:
            doc = self.document.with_values(values, drop=drop, origin=origin)
        except KeyError as exc:
            raise ConfigError(f"{origin or self.source}: {exc.args[0]}", source=self.source) from None
        return validate(doc, self.registry)

    def with_value(self, key: str, value: Any) -> "RunConfig":
        return self.with_values({key: value})

    def with_sensitivities(self, keys) -> "RunConfig":
        """This configuration with more sensitivity keys (``aerokit run --sensitivity``); ConfigError
        if one is unusable."""
        keys = [k for k in keys if k not in self.sensitivities]
        if not keys:
            return self
        problems = sensitivity_key_problems(self.data, keys, self.aero_map)
        if problems:
            raise ConfigError([f"--sensitivity: {p.split(': ', 1)[1]}" for p in problems], source=self.source)
        return self.with_value("sensitivities.values", [*self.sensitivities, *keys])


#: a device name that can stand in a key path (devices.NAME.key)
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
TOP_KEYS = ("extends", "vehicle", "tyre", "powertrain", "devices", "aero", "track", "grid", "solver", "sensitivities")


#: problems listed at most in one message
MAX_LISTED = 100
#: sensitivity keys at most (each is checked by validating the configuration twice, changed both ways)
MAX_SENSITIVITIES = 100


def _keys(cls) -> str:
    return ", ".join(f.name for f in attrs.fields(cls))


#: the sections that are tables, and the keys each holds (for messages)
SECTION_KEYS = {
    "vehicle": _keys(VehicleConfig), "tyre": "plugin and the tyre plugin's own keys",
    "powertrain": "plugin and the powertrain plugin's own keys", "aero": "map, nominal", "track": _keys(TrackConfig),
    "grid": _keys(GridConfig), "solver": _keys(SolverConfig), "sensitivities": "values, step",
}


def _shown(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def load_config(path: str | Path, registry) -> RunConfig:
    """Read, merge, and validate a run configuration; raise one ConfigError listing every problem.

    ``registry``: the plugin registry (:class:`~aerokit.core.host.registry.Registry`) whose
    components the configuration names.
    """
    return validate(Document.read(path), registry)


def validate(doc: Document, registry) -> RunConfig:
    """The run configuration of ``doc``; one ConfigError lists every problem, each naming the file
    that set the key. A configuration that asks for sensitivities is checked to stay valid when
    each of those values changes."""
    data, path = doc.data, doc.path
    src = str(path)
    keyed: list[str] = []  # problems as "key.path: message", attributed to files afterwards

    for key in data:
        if key not in TOP_KEYS:
            keyed.append(f"{key}: unknown section; allowed: {', '.join(TOP_KEYS[1:])}")
    for sect in ("vehicle", "tyre", "powertrain", "track"):
        if sect not in data:
            keyed.append(f"{sect}: missing section [{sect}]")
    # every section but devices is a table: anything else is an error, not a silent default
    tables: dict[str, Mapping | None] = {}
    for sect, keys in SECTION_KEYS.items():
        val = data.get(sect, {})
        tables[sect] = val if isinstance(val, Mapping) else None
        if tables[sect] is None:
            keyed.append(f"{sect}: must be a table [{sect}] (got {_shown(val)}); its keys: {keys}")

    def structured(cls, sect):
        tbl = tables[sect]
        return structure(cls, tbl, path=sect, problems=keyed) if tbl is not None and sect in data else None

    vehicle = structured(VehicleConfig, "vehicle")
    track = structured(TrackConfig, "track")
    grid = structured(GridConfig, "grid") if "grid" in data else GridConfig()
    solver = structured(SolverConfig, "solver") if "solver" in data else SolverConfig()
    aero = tables["aero"] or {}
    for key in aero:
        if key not in ("map", "nominal"):
            keyed.append(f"aero.{key}: unknown key; allowed keys here: map, nominal")
    aero_nominal = []
    nominal = aero.get("nominal", {})
    if not isinstance(nominal, Mapping):
        keyed.append("aero.nominal: a table of body coefficients replacing the map's, e.g. nominal = { CD = 0.36 }")
        nominal = {}
    for key, val in nominal.items():
        if key not in COMPONENTS:
            keyed.append(f"aero.nominal.{key}: unknown coefficient; allowed: {', '.join(COMPONENTS)}")
        elif isinstance(val, bool) or not isinstance(val, (int, float)) or not finite(val):
            keyed.append(f"aero.nominal.{key}: must be a finite number (got {shown(val)})")
        else:
            aero_nominal.append((key, float(val)))
    sens = tables["sensitivities"] or {}
    sens_values: list[str] = []
    sens_step = 1e-3
    for key, val in sens.items():
        if key == "values":
            if not isinstance(val, list) or not all(isinstance(v, str) and v for v in val):
                keyed.append("sensitivities.values: a list of config key paths, e.g. [\"vehicle.rolling_resistance\", "
                             "\"tyre.mu0\", \"aero.nominal.CD\"]; join coupled values with +, e.g. "
                             "\"vehicle.mass+vehicle.sprung_mass\"")
            elif len(set(val)) > MAX_SENSITIVITIES:  # each is checked by two validations of the configuration
                keyed.append(f"sensitivities.values: at most {MAX_SENSITIVITIES} key paths (got {len(set(val))})")
            else:
                sens_values = list(dict.fromkeys(val))
        elif key == "step":
            if isinstance(val, bool) or not isinstance(val, (int, float)) or not 1e-7 <= val <= 0.1:
                keyed.append(f"sensitivities.step: a relative step between 1e-7 and 0.1 (got {val!r})")
            else:
                sens_step = float(val)
        else:
            keyed.append(f"sensitivities.{key}: unknown key; allowed: values, step")
    aero_map = Path(aero["map"]) if isinstance(aero.get("map"), str) else None
    if "map" in aero and not isinstance(aero.get("map"), str):
        keyed.append(f"aero.map: must be a file path (got {aero['map']!r})")
    elif aero_map is not None:
        keyed += _data_file_problems("aero.map", aero_map)
    for dev in data.get("devices", []) if isinstance(data.get("devices"), list) else []:
        if isinstance(dev, Mapping) and isinstance(dev.get("map"), str) and isinstance(dev.get("name"), str):
            keyed += _data_file_problems(f"devices.{dev['name']}.map", Path(dev["map"]), missing=False)
    if isinstance(tables["track"], Mapping) and isinstance(tables["track"].get("path"), str):
        keyed += _data_file_problems("track.path", Path(tables["track"]["path"]), missing=False, track=True)
    keyed += sensitivity_key_problems(data, sens_values, aero_map)

    def component(kind: str, tbl: Mapping, where: str, default_name: str) -> ComponentConfig | None:
        plugin = tbl.get("plugin")
        if not isinstance(plugin, str):
            keyed.append(f"{where}.plugin: missing; name the {kind} plugin (see `aerokit plugins`); "
                         f"available: {', '.join(registry.names(kind)) or '(none installed)'}")
            return None
        try:
            cls = registry.get(kind, plugin)
        except PluginError as exc:
            keyed.append(f"{where}.plugin: {exc}")
            return None
        body = {k: v for k, v in tbl.items() if k not in ("plugin", "name", "law")}
        law = law_config(tbl["law"], f"{where}.law", registry, keyed) if kind == "device" and "law" in tbl else None
        if kind != "device" and "law" in tbl:
            body["law"] = tbl["law"]  # a key of the plugin's own, if it has one
        name = tbl.get("name", default_name)
        if not isinstance(name, str) or not name.isidentifier():
            keyed.append(f"{where}.name: must be an identifier (letters, digits, underscore), got {name!r}")
            return None
        cfg = structure(cls.Config, body, path=where, problems=keyed)
        if cfg is attrs.NOTHING:
            return None
        return ComponentConfig(kind=kind, plugin=plugin, name=name, config=cfg, cls=cls,
                               source=doc.last_origin(where, src), law=law)

    tyre = component("tyre", tables["tyre"], "tyre", "tyre") if tables["tyre"] is not None and "tyre" in data else None
    powertrain = (component("powertrain", tables["powertrain"], "powertrain", "powertrain")
                  if tables["powertrain"] is not None and "powertrain" in data else None)
    devices: list[ComponentConfig] = []
    raw_devices = data.get("devices", [])
    if not isinstance(raw_devices, list):
        got = "a table [devices]: write [[devices]] above each device" if isinstance(raw_devices, Mapping) \
            else f"got {_shown(raw_devices)}"
        keyed.append(f"devices: must be an array of tables, one [[devices]] per device ({got})")
        raw_devices = []
    seen: set[str] = set()
    for i, dev in enumerate(raw_devices):
        # a device is named by its name, as `--set devices.NAME.key` names it: the index of the
        # merged list (extends put the inherited devices first) is not what the user's file shows
        named = isinstance(dev, Mapping) and isinstance(dev.get("name"), str) and _NAME.fullmatch(dev["name"])
        where = f"devices.{dev['name']}" if named else f"devices[{i}]"
        if not isinstance(dev, Mapping):
            keyed.append(f"{where}: must be a table of the device's keys: name, plugin and the plugin's own "
                         f"(got {_shown(dev)})")
            continue
        if "name" not in dev:
            keyed.append(f"{where}.name: missing; give each device a unique name (e.g. \"rear_wing\")")
            continue
        comp = component("device", dev, where, str(dev["name"]))
        if comp is None:
            continue
        if comp.name in seen:
            keyed.append(f"{where}.name: device name {comp.name!r} is used twice")
        seen.add(comp.name)
        devices.append(comp)

    if keyed:
        listed = [doc.attribute(k, src) for k in keyed[:MAX_LISTED]]
        if len(keyed) > MAX_LISTED:  # a message of every one of 20,000 problems would itself take minutes
            listed.append(f"... and {len(keyed) - MAX_LISTED} more problems (the first {MAX_LISTED} are listed)")
        raise ConfigError(listed, source=src)
    cfg = RunConfig(document=doc, registry=registry, source=src, base_dir=path.resolve().parent,
                    vehicle=vehicle, tyre=tyre, powertrain=powertrain, devices=tuple(devices), aero_map=aero_map,
                    track=track, grid=grid, solver=solver, aero_nominal=tuple(aero_nominal),
                    sensitivities=tuple(sens_values), sensitivity_step=sens_step)
    for key in cfg.sensitivities:  # each requested change must itself be a valid configuration
        perturbed_configs(cfg, key)
    return cfg


def _data_file_problems(key: str, path: Path, *, missing: bool = True, track: bool = False) -> list[str]:
    """Why the file ``path`` named by ``key`` is not read (an aero map, or with ``track`` a track
    file, which a track source reads, so only its type is checked); a missing file is reported
    here only if ``missing``, else by what reads it (the same message as before)."""
    why = datafiles.refusal(path, limit=None if track else datafiles.AERO_MAP_MAX_BYTES, directories=track)
    if why is None or (why == "file not found" and not missing):
        return []
    if why == "file not found":
        return [f"{key}: file not found: {path}"]
    what = "a track file (or a track source's folder)" if track else \
        f"an aero map, a TOML text file of at most {datafiles.size_text(datafiles.AERO_MAP_MAX_BYTES)}"
    return [f"{key}: {path} {why}; {key} names {what}"]


def sensitivity_key_problems(data: Mapping, keys, aero_map: Path | None) -> list[str]:
    """Why each sensitivity key cannot be used (it must name a number the configuration sets)."""
    out = []
    for key in keys:
        for part in key.split("+"):
            val = lookup(data, part)
            if val is None and aero_map is not None and part.startswith("aero.nominal.") \
                    and part.rsplit(".", 1)[1] in COMPONENTS:
                continue  # the aero map's body coefficient
            if isinstance(val, bool) or not isinstance(val, (int, float)):
                what = "not set in this configuration" if val is None else f"not a number ({val!r})"
                hint = (" (a design parameter: its sensitivity is reported with the parameters)"
                        if isinstance(val, Mapping) and "optimise" in val else "")
                out.append(f"sensitivities.values: {part}: {what}{hint}; give the key path of a number the "
                           "configuration sets, e.g. vehicle.rolling_resistance or aero.nominal.CD")
    return out


def config_value(cfg: RunConfig, key: str):
    """The number at ``key``; ``aero.nominal.X`` falls back to the aero map's body coefficient."""
    val = cfg.document.lookup(key)
    if val is None and key.startswith("aero.nominal.") and cfg.aero_map is not None:
        val = getattr(PolynomialAeroMap.load(cfg.aero_map).nominal, key.rsplit(".", 1)[1], None)
    return val


def perturbed_configs(cfg: RunConfig, key: str) -> tuple[float, float, RunConfig, RunConfig]:
    """(value, eps, cfg at value + eps, cfg at value - eps) for a sensitivity key ("a+b": both
    change by the same amount); ConfigError if the change does not give a valid configuration."""
    parts = key.split("+")
    values = []
    for part in parts:
        v = config_value(cfg, part)
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ConfigError(f"{cfg.source}: sensitivities.values: {part} is not a number here (got {v!r})",
                              source=cfg.source)
        values.append(float(v))
    eps = cfg.sensitivity_step * max(max(abs(v) for v in values), 1e-3)
    out = []
    for sign in (+1, -1):
        try:
            out.append(cfg.with_values({part: v + sign * eps for part, v in zip(parts, values)},
                                       drop=("sensitivities",)))
        except ConfigError as exc:
            hint = ("; change coupled values together, e.g. vehicle.mass+vehicle.sprung_mass" if len(parts) == 1
                    else "")
            raise ConfigError([f"{cfg.source}: sensitivities.values: changing {key} by {sign * eps:+.3g} makes the "
                               f"configuration invalid{hint}:"] + [p.split(": ", 1)[-1] for p in exc.problems],
                              source=cfg.source) from None
    return values[0], eps, out[0], out[1]
