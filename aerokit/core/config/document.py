"""A run configuration as data: one TOML file and the files it extends, merged, with the file
that set each key (for messages), and key paths to read and set values in it.

``extends`` merges tables key by key; the ``devices`` list merges by device name; a ``[tyre]``
or ``[powertrain]`` table naming another plugin replaces the inherited one. Paths inside a file
are made absolute relative to that file.
"""

from __future__ import annotations

import copy
import re
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import attrs

from ..contract.errors import ConfigError
from . import tomlwrite


@attrs.frozen(kw_only=True, eq=False)
class Document:
    """The merged data of a configuration file, which file set each key, and the files merged.

    Immutable by convention: :meth:`with_values` returns a changed copy, the data of a document
    is never edited in place (a variant of a configuration is a new document).
    """

    path: Path  # the file as it was named
    data: dict  # the merged configuration, as plain data
    origins: dict  # key path parts -> the file that set that key
    files: tuple[str, ...]  # the files merged, parents first

    @classmethod
    def read(cls, path: str | Path) -> "Document":
        """Read ``path`` and the files it extends; ConfigError lists every problem."""
        path = Path(path)
        problems: list[str] = []
        origins: dict = {}
        files: list[str] = []
        data = _resolve(path, problems, origins, files=files)
        if data is None:
            raise ConfigError(problems, source=str(path))
        return cls(path=path, data=data, origins=origins, files=tuple(files))

    @classmethod
    def parse(cls, config: str | Mapping, *, name: str) -> "Document":
        """A configuration that is not a file: TOML text, or its data (a dict, never changed).
        ``extends`` and the paths in it are relative to the current folder; messages name it
        ``name`` where they would name a file (e.g. ``<string>``)."""
        problems: list[str] = []
        if isinstance(config, str):
            try:
                data = tomllib.loads(config)
            except tomllib.TOMLDecodeError as exc:
                raise ConfigError(f"{name}: not valid TOML: {exc}", source=name) from None
        else:
            data = copy.deepcopy(dict(config))
        origins: dict = {}
        files: list[str] = []
        merged = _resolve_data(data, Path(name), name, problems, origins, (), files)
        if merged is None:
            raise ConfigError(problems, source=name)
        return cls(path=Path(name), data=merged, origins=origins, files=tuple(files))

    @property
    def text(self) -> str:
        """The merged configuration as TOML (what a result file records)."""
        return tomlwrite.dumps(self.data)

    def lookup(self, key: str):
        return lookup(self.data, key)

    def with_values(self, values: Mapping[str, Any], *, drop: tuple[str, ...] = (),
                    origin: str | None = None) -> "Document":
        """A copy with each dotted key of ``values`` set (see :func:`set_key`) and the top-level
        sections ``drop`` removed. KeyError names a device the configuration does not have.
        With ``origin``, messages about the keys set name it instead of the file that set them before."""
        data = copy.deepcopy(self.data)
        for key in drop:
            data.pop(key, None)
        for key, value in values.items():
            set_key(data, key, value)
        if origin is None:
            return attrs.evolve(self, data=data)
        origins = dict(self.origins)
        for key, value in values.items():
            parts = tuple(key.split("."))
            for k in [k for k in origins if k[: len(parts)] == parts]:
                del origins[k]
            origins[parts] = origin
            if isinstance(value, Mapping):
                for sub in _leaf_paths(value, parts):
                    origins[sub] = origin
        files = tuple(f for f in self.files if f != origin) + (origin,)  # set last: it wins
        return attrs.evolve(self, data=data, origins=origins, files=files)

    def attribute(self, problem: str, default: str) -> str:
        """``problem`` ("key.path: message") prefixed with the file that set the key."""
        return _attribute(problem, self.data, self.origins, list(self.files), default)

    def last_origin(self, key_path: str, default: str) -> str:
        """The last file to set ``key_path`` or a key inside it."""
        return _last_origin(self.origins, _key_parts(key_path, self.data), list(self.files), default)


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
    return _resolve_data(data, path, str(path), problems, origins, chain, files)


def _resolve_data(data: dict, path: Path, label: str, problems: list[str], origins: dict,
                  chain: tuple[Path, ...], files: list[str] | None) -> dict | None:
    """:func:`_resolve` of the data read from ``path`` (edited in place), recorded as ``label``."""
    ext = data.pop("extends", None)
    merged: dict = {}
    if ext is not None:
        parents = [ext] if isinstance(ext, str) else ext
        if not isinstance(parents, list) or not all(isinstance(p, str) for p in parents):
            problems.append(f"{label}: extends: must be a file path or a list of file paths (got {ext!r})")
            return None
        for parent in parents:
            if not (path.parent / parent).is_file() and not (path.parent / parent).is_dir():
                problems.append(f"{label}: extends: {parent!r} not found (looked for {(path.parent / parent).resolve()}; "
                                "a path relative to this file)")
                return None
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
        files.append(label)
    return _merge(merged, data, origins, label)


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
