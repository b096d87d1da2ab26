"""The run configuration: one TOML file (optionally extending others) loaded into frozen attrs objects.

Loading collects every problem before failing: each names the file the key came from, the key
path and what is allowed. Unknown keys are errors. Plugin sections (``[tyre]``,
``[powertrain]``, ``[[devices]]``) are validated by the named plugin's own ``Config`` class.
"""

from __future__ import annotations

import copy
import math
import re
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import attrs

from . import ipopt_options, tomlwrite
from ..contract.fields import KeyProblems, between, field, ge, gt, one_of, optional, structure
from ..contract.errors import ConfigError, PluginError
from ..host.registry import Registry
from .vehicle import VehicleConfig


@attrs.frozen(kw_only=True)
class TrackConfig:
    name: str | None = field(default=None, doc="track name, found on the track search path or among generated tracks")
    path: str | None = field(default=None, doc="track file (relative to this config); instead of name")
    source: str | None = field(default=None, doc="track source plugin (default: the first that can open it)")
    smoothing: float = field(unit="m", default=5.0, validator=between(0.0, 50.0),
                             doc="Gaussian width applied to the centre line's heading and widths")
    sectors: tuple[float, ...] | None = field(unit="m", default=None,
                                              doc="sector boundaries along the centre line (default: the track's own)")
    repair: bool = field(default=False, doc="fix a few bad rows of the track file (dropped or replaced; each "
                                            "change is reported); `aerokit run --repair` sets it")

    def __attrs_post_init__(self):
        if (self.name is None) == (self.path is None):
            raise ValueError("give exactly one of track.name or track.path")

    @property
    def ref(self) -> str:
        return self.name if self.name is not None else self.path  # type: ignore[return-value]


@attrs.frozen(kw_only=True)
class GridConfig:
    step: float = field(unit="m", default=10.0, validator=between(0.5, 100.0), doc="mesh interval length")
    degree: int = field(unit="-", default=3, validator=between(1, 9), doc="collocation polynomial degree")
    scheme: str = field(unit="-", default="legendre", validator=one_of("legendre", "radau"),
                        doc="collocation points")
    controls: str = field(unit="-", default="linear", validator=one_of("constant", "linear"),
                          doc="controls inside an interval: constant at U_k, or linear from U_k to U_k+1 "
                              "(docs/modelling-choices.md)")
    reg_reference_step: float = field(unit="m", default=10.0, validator=ge(0.0),
                                      doc="step at which the Eq. (43) weights hold as printed; on another step "
                                          "each term is scaled by step / this, so the regulariser is the same "
                                          "per-metre integral on every grid (0: a plain sum over intervals)")


def _check_ipopt_options(_inst, _attr, options) -> None:
    """[solver.options]: only the IPOPT options of ipopt_options.CONFIG_OPTIONS, each checked."""
    if not isinstance(options, Mapping):
        raise ValueError(f"must be a table of IPOPT options, e.g. options = {{ acceptable_tol = 1e-4 }} (got {options!r})")
    bad = ipopt_options.problems(options)
    if bad:
        raise KeyProblems(bad)


@attrs.frozen(kw_only=True)
class SolverConfig:
    tol: float = field(unit="-", default=1e-6, validator=gt(0.0), doc="IPOPT optimality tolerance")
    constr_viol_tol: float = field(unit="-", default=1e-4, validator=gt(0.0), doc="IPOPT constraint violation tolerance")
    max_iter: int = field(unit="-", default=3000, validator=ge(0), doc="iteration limit per IPOPT solve")
    max_wall_time: float | None = field(unit="s", default=None, validator=optional(gt(0.0)),
                                        doc="wall-time limit for the whole run (none: unlimited)")
    linear_solver: str = field(unit="-", default="mumps", validator=one_of("mumps", "spral", "ma27", "ma57", "ma86"),
                               doc="IPOPT linear solver")
    mu_strategy: str = field(unit="-", default="monotone", validator=one_of("monotone", "adaptive"),
                             doc="IPOPT barrier strategy for a cold start")
    mu_init: float = field(unit="-", default=1e-3, validator=gt(0.0),
                           doc="initial barrier parameter of a cold solve (IPOPT's own default is 0.1)")
    warm_mu_init: float = field(unit="-", default=1e-5, validator=gt(0.0),
                                doc="initial barrier parameter of a warm-started solve (primal and dual values "
                                    "from a result of the same problem)")
    compile: bool = field(unit="-", default=True, doc="compile the model's stage functions with the C compiler")
    allocator: str = field(unit="-", default="retain", validator=one_of("retain", "system"),
                           doc="'retain': freed memory stays in the heap, so the linear solver's workspace "
                               "is not faulted in again at every iteration (glibc); 'system': leave the C "
                               "library's settings as they are (BENCHMARKS.md, allocator)")
    blas_threads: int = field(unit="-", default=1, validator=ge(0),
                              doc="threads of the BLAS under the linear solver (0: its own choice, one per core "
                                  "unless OMP_NUM_THREADS says otherwise); more only spin on this problem's small "
                                  "dense blocks")
    options: dict = field(unit="-", factory=dict, validator=_check_ipopt_options,
                          doc="extra IPOPT options: numeric and algorithmic ones only (docs/security.md); "
                              "nothing that loads a library or writes a file")


@attrs.frozen(kw_only=True)
class ComponentConfig:
    """A plugin instance in the run: its kind, registered name, instance name and validated config."""

    kind: str
    plugin: str
    name: str
    config: Any
    cls: type
    source: str = ""  # the file its table comes from (of the last file to set a key in it)


@attrs.frozen(kw_only=True)
class RunConfig:
    source: str
    base_dir: Path
    text: str  # the resolved configuration, as TOML
    data: dict  # the resolved configuration, as plain data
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


TOP_KEYS = ("extends", "vehicle", "tyre", "powertrain", "devices", "aero", "track", "grid", "solver", "sensitivities")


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


def _read_toml(path: Path, problems: list[str]) -> dict | None:
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        problems.append(f"{path}: file not found")
        return None
    except (OSError, UnicodeDecodeError) as exc:
        problems.append(f"{path}: cannot read: {exc}")
        return None
    if not text.strip():
        problems.append(f"{path}: the file is empty; a run config needs at least [vehicle], [tyre], [powertrain] "
                        "and [track] (or extends = \"...\")")
        return None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        problems.append(f"{path}: not valid TOML: {exc}")
        return None


def _merge(base: dict, over: Mapping, origins: dict | None, origin: str, prefix: tuple = ()) -> dict:
    """Deep-merge ``over`` into ``base`` (tables merge, everything else replaces).

    A ``[tyre]`` or ``[powertrain]`` table naming another plugin replaces the inherited one. The
    top-level ``devices`` list merges by device name: a device of the same name (and the
    same plugin, or none given) is merged table-wise, one with another plugin replaces it, and
    new names are appended. So a file that extends a configuration can add a device to it.
    When ``origins`` is given, record ``origin`` as the file of every key ``over`` sets.
    """
    out = dict(base)
    for key, val in over.items():
        path = prefix + (key,)
        if path == ("devices",) and _named_tables(val) and _named_tables(out.get(key, [])):
            merged = [copy.deepcopy(d) for d in out.get(key, [])]
            for dev in val:
                i = next((i for i, d in enumerate(merged) if d["name"] == dev["name"]), None)
                dev_path = path + (dev["name"],)  # a device's origins are kept by its name
                if i is not None and dev.get("plugin", merged[i].get("plugin")) == merged[i].get("plugin"):
                    merged[i] = _merge(merged[i], dev, origins, origin, dev_path)
                    if origins is not None:
                        origins[dev_path] = origin
                    continue
                if i is None:
                    merged.append(copy.deepcopy(dev))
                else:
                    merged[i] = copy.deepcopy(dev)
                _replaced(origins, dev_path, dev, origin)
            out[key] = merged
            if origins is not None:
                origins[path] = origin
            continue
        swapped = (path in (("tyre",), ("powertrain",)) and isinstance(val, Mapping)
                   and isinstance(out.get(key), Mapping) and "plugin" in val
                   and val["plugin"] != out[key].get("plugin"))
        if swapped:  # another plugin: its options replace the old plugin's, they do not merge with them
            out[key] = copy.deepcopy(dict(val))
            _replaced(origins, path, val, origin)
            continue
        if isinstance(val, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = _merge(dict(out[key]), val, origins, origin, path)
        else:
            out[key] = copy.deepcopy(val)
            if origins is not None:
                for k in [k for k in origins if k[: len(path)] == path]:
                    del origins[k]
        if origins is not None:
            origins.setdefault(path, origin) if isinstance(val, Mapping) else origins.__setitem__(path, origin)
            if isinstance(val, Mapping):
                for sub in _leaf_paths(val, path):
                    origins[sub] = origin
    return out


def _replaced(origins: dict | None, path: tuple, table: Mapping, origin: str) -> None:
    """Record that ``origin`` replaced the whole table at ``path`` with ``table``."""
    if origins is None:
        return
    for k in [k for k in origins if k[: len(path)] == path]:
        del origins[k]
    origins[path] = origin
    for sub in _leaf_paths(table, path):
        origins[sub] = origin


def _named_tables(value) -> bool:
    return isinstance(value, list) and all(isinstance(d, Mapping) and isinstance(d.get("name"), str) for d in value)


def _leaf_paths(table: Mapping, prefix: tuple):
    for k, v in table.items():
        yield prefix + (k,)
        if isinstance(v, Mapping):
            yield from _leaf_paths(v, prefix + (k,))


def _resolve(path: Path, problems: list[str], origins: dict, chain: tuple[Path, ...] = (),
             files: list[str] | None = None) -> dict | None:
    """The merged data of ``path`` and the files it extends; ``files`` collects them, parents first."""
    path = path.resolve()
    if path in chain:
        problems.append(f"{path}: extends itself (cycle: {' -> '.join(map(str, chain + (path,)))})")
        return None
    data = _read_toml(path, problems)
    if data is None:
        return None
    ext = data.pop("extends", None)
    merged: dict = {}
    if ext is not None:
        parents = [ext] if isinstance(ext, str) else ext
        if not isinstance(parents, list) or not all(isinstance(p, str) for p in parents):
            problems.append(f"{path}: extends: must be a file path or a list of file paths (got {ext!r})")
            return None
        for parent in parents:
            sub = _resolve(path.parent / parent, problems, origins, chain + (path,), files)
            if sub is None:
                return None
            merged = _merge(merged, sub, None, "")  # origins were recorded while resolving the parent
    # paths inside a file are relative to that file: make the ones we know absolute now
    for sect, key in (("aero", "map"), ("track", "path")):
        tbl = data.get(sect)
        if isinstance(tbl, Mapping) and isinstance(tbl.get(key), str):
            tbl[key] = str((path.parent / tbl[key]).resolve())
    for dev in data.get("devices", []) if isinstance(data.get("devices"), list) else []:
        if isinstance(dev, Mapping) and isinstance(dev.get("map"), str):
            dev["map"] = str((path.parent / dev["map"]).resolve())
    if files is not None:
        files.append(str(path))
    return _merge(merged, data, origins, str(path))


def _key_parts(key_path: str, data: Mapping) -> tuple[str, ...]:
    """The origins key of a problem's key path: ``devices[2].angle`` -> ("devices", <its name>, "angle")."""
    parts = [p for p in key_path.replace("[", ".[").split(".") if p]
    out: list[str] = []
    for p in parts:
        if p.startswith("["):
            devices = data.get("devices")
            i = p.strip("[]")
            if out == ["devices"] and i.isdigit() and isinstance(devices, list) and int(i) < len(devices) \
                    and isinstance(devices[int(i)], Mapping) and isinstance(devices[int(i)].get("name"), str):
                out.append(devices[int(i)]["name"])
            continue
        out.append(p)
    return tuple(out)


def _origin(origins: dict, parts: tuple[str, ...], default: str) -> str:
    for n in range(len(parts), 0, -1):
        if parts[:n] in origins:
            return origins[parts[:n]]
    return default


def _last_origin(origins: dict, parts: tuple[str, ...], files: list[str], default: str) -> str:
    """The last file (in the order of ``files``) to set ``parts`` or a key inside it."""
    found = [f for k, f in origins.items() if k[: len(parts)] == parts]
    return max(found, key=lambda f: files.index(f) if f in files else -1) if found else _origin(origins, parts, default)


def _attribute(problem: str, data: Mapping, origins: dict, files: list[str], default: str) -> str:
    """``problem`` ("key.path: message") prefixed with the file that set the key.

    A problem of a whole table (it relates several of its keys, e.g. mass against the sprung and
    unsprung masses) belongs to the last file that set a key it names; when the keys it names
    come from several files, each file's keys are listed.
    """
    key, _, message = problem.partition(": ")
    parts = _key_parts(key, data)
    table = lookup_parts(data, parts)
    if isinstance(table, Mapping) and message:
        by_file: dict[str, list[str]] = {}
        for k in table:
            if parts + (k,) in origins and re.search(rf"(?<!\w){re.escape(str(k))}(?!\w)", message):
                by_file.setdefault(origins[parts + (k,)], []).append(str(k))
        if by_file:
            last = max(by_file, key=lambda f: files.index(f) if f in files else -1)
            if len(by_file) > 1:
                problem += " (" + "; ".join(f"{', '.join(ks)} set in {f}" for f, ks in by_file.items()) + ")"
            return f"{last}: {problem}"
    return f"{_origin(origins, parts, default)}: {problem}"


def load_config(path: str | Path, registry: Registry) -> RunConfig:
    """Read, merge, and validate a run configuration; raise one ConfigError listing every problem."""
    path = Path(path)
    problems: list[str] = []
    origins: dict = {}
    files: list[str] = []
    data = _resolve(path, problems, origins, files=files)
    if data is None:
        raise ConfigError(problems, source=str(path))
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
    from ..contract.aero import COMPONENTS

    aero_nominal = []
    nominal = aero.get("nominal", {})
    if not isinstance(nominal, Mapping):
        keyed.append("aero.nominal: a table of body coefficients replacing the map's, e.g. nominal = { CD = 0.36 }")
        nominal = {}
    for key, val in nominal.items():
        if key not in COMPONENTS:
            keyed.append(f"aero.nominal.{key}: unknown coefficient; allowed: {', '.join(COMPONENTS)}")
        elif isinstance(val, bool) or not isinstance(val, (int, float)) or not math.isfinite(val):
            keyed.append(f"aero.nominal.{key}: must be a finite number (got {val!r})")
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
    elif aero_map is not None and not aero_map.exists():
        keyed.append(f"aero.map: file not found: {aero_map}")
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
        body = {k: v for k, v in tbl.items() if k not in ("plugin", "name")}
        name = tbl.get("name", default_name)
        if not isinstance(name, str) or not name.isidentifier():
            keyed.append(f"{where}.name: must be an identifier (letters, digits, underscore), got {name!r}")
            return None
        cfg = structure(cls.Config, body, path=where, problems=keyed)
        if cfg is attrs.NOTHING:
            return None
        return ComponentConfig(kind=kind, plugin=plugin, name=name, config=cfg, cls=cls,
                               source=_last_origin(origins, _key_parts(where, data), files, src))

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
        where = f"devices[{i}]"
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
        problems += [_attribute(k, data, origins, files, src) for k in keyed]
        raise ConfigError(problems, source=src)
    cfg = RunConfig(source=src, base_dir=path.resolve().parent, text=tomlwrite.dumps(data), data=data,
                    vehicle=vehicle, tyre=tyre, powertrain=powertrain, devices=tuple(devices), aero_map=aero_map,
                    track=track, grid=grid, solver=solver, aero_nominal=tuple(aero_nominal),
                    sensitivities=tuple(sens_values), sensitivity_step=sens_step)
    if cfg.sensitivities:  # each requested change must itself be a valid configuration
        from ..studies.sensitivity import check_sensitivity_keys

        check_sensitivity_keys(cfg, registry)
    return cfg


def sensitivity_key_problems(data: Mapping, keys, aero_map: Path | None) -> list[str]:
    """Why each sensitivity key cannot be used (it must name a number the configuration sets)."""
    from ..contract.aero import COMPONENTS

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


def with_sensitivities(cfg: RunConfig, keys, registry) -> RunConfig:
    """``cfg`` with more sensitivity keys (``aerokit run --sensitivity``); ConfigError if one is unusable."""
    keys = [k for k in keys if k not in cfg.sensitivities]
    if not keys:
        return cfg
    problems = sensitivity_key_problems(cfg.data, keys, cfg.aero_map)
    if problems:
        raise ConfigError([f"--sensitivity: {p.split(': ', 1)[1]}" for p in problems], source=cfg.source)
    out = attrs.evolve(cfg, sensitivities=cfg.sensitivities + tuple(keys))
    from ..studies.sensitivity import check_sensitivity_keys

    check_sensitivity_keys(out, registry)
    return out


def lookup(data: Mapping, key: str):
    """The value at a dotted key path of resolved config data (``devices.NAME.…`` by device name), or None."""
    return lookup_parts(data, tuple(key.split(".")))


def lookup_parts(data: Mapping, parts: tuple[str, ...]):
    """:func:`lookup` of a key path already split into its parts."""
    node = data
    if parts and parts[0] == "devices" and len(parts) > 1:
        devices = data.get("devices")
        node = next((d for d in devices if isinstance(d, Mapping) and d.get("name") == parts[1]), None) \
            if isinstance(devices, list) else None
        parts = parts[2:]
    for p in parts:
        if not isinstance(node, Mapping) or p not in node:
            return None
        node = node[p]
    return node


def set_key(data: dict, key: str, value) -> None:
    """Set ``key`` (dotted; ``devices.NAME.…`` addresses a device by name) in resolved config data."""
    parts = key.split(".")
    if parts[0] == "devices":
        devices = data.get("devices", [])
        dev = next((d for d in devices if isinstance(d, Mapping) and d.get("name") == parts[1]), None)
        if dev is None:
            names = ", ".join(str(d.get("name")) for d in devices if isinstance(d, Mapping)) or "(none)"
            raise KeyError(f"no device named {parts[1]!r} in this configuration; its devices: {names}")
        node, parts = dev, parts[2:]
    else:
        node = data
    for p in parts[:-1]:
        nxt = node.get(p)
        if not isinstance(nxt, dict):
            nxt = node[p] = {} if nxt is None else nxt
        if not isinstance(nxt, dict):
            raise KeyError(f"{p} is a value ({nxt!r}), not a table")
        node = nxt
    node[parts[-1]] = value
