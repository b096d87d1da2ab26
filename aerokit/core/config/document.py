"""A run configuration as data: one TOML file and the files it extends, merged, with the file
that set each key (for messages), and key paths to read and set values in it.

``extends`` merges tables key by key; the ``devices`` list merges by device name; a ``[tyre]``
or ``[powertrain]`` table naming another plugin replaces the inherited one. Paths inside a file
are made absolute relative to that file.
"""

from __future__ import annotations

import copy
import datetime
import os
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import attrs

from ..contract import datafiles
from ..contract.errors import ConfigError
from . import tomlwrite
from .origins import Origins
from .structure import shown

#: ``extends`` chains at most this many files deep (the shipped ones are 3 deep): a file that
#: extends a file that extends ... is read by recursion, and a chain is followed by a person
MAX_EXTENDS_DEPTH = 32
#: one configuration merges at most this many files, a file counted each time it is extended
#: (30 files each extending the one before twice would merge 2**30 of them)
MAX_MERGED_FILES = 64
#: and at most this much text in all, counted the same way (the merge time grows with it)
MAX_MERGED_BYTES = 2 * datafiles.CONFIG_MAX_BYTES


@attrs.frozen(kw_only=True, eq=False)
class Document:
    """The merged data of a configuration file, which file set each key, and the files merged.

    Immutable by convention: :meth:`with_values` returns a changed copy, the data of a document
    is never edited in place (a variant of a configuration is a new document).
    """

    path: Path  # the file as it was named
    data: dict  # the merged configuration, as plain data
    origins: Origins  # key path parts -> the file that set that key
    files: tuple[str, ...]  # the files merged, parents first

    @classmethod
    def read(cls, path: str | Path) -> "Document":
        """Read ``path`` and the files it extends; ConfigError lists every problem."""
        path = Path(path)
        load = _Load()
        data = _resolve(path, load, (), None)
        if data is None:
            raise ConfigError(load.problems, source=str(path))
        return cls(path=path, data=data, origins=load.origins, files=tuple(load.files))

    @classmethod
    def parse(cls, config: str | Mapping, *, name: str) -> "Document":
        """A configuration that is not a file: TOML text, or its data (a dict, never changed).
        ``extends`` and the paths in it are relative to the current folder; messages name it
        ``name`` where they would name a file (e.g. ``<string>``)."""
        if isinstance(config, str):
            try:
                data = datafiles.parse_toml(config)
            except datafiles.Refused as exc:
                raise ConfigError(f"{name}: {exc}", source=name) from None
        else:
            if datafiles.too_deep(config):  # or holds itself
                raise ConfigError(f"{name}: tables and lists nested more than {datafiles.MAX_NESTING} deep",
                                  source=name)
            data = copy.deepcopy(dict(config))
        load = _Load()
        merged = _resolve_data(data, Path(name), name, load, ())
        if merged is None:
            raise ConfigError(load.problems, source=name)
        return cls(path=Path(name), data=merged, origins=load.origins, files=tuple(load.files))

    @property
    def text(self) -> str:
        """The merged configuration as TOML (what a result file records)."""
        return tomlwrite.dumps(self.data)

    def text_relative_to(self, folder: str | Path) -> str:
        """:attr:`text` with its file paths (aero map, track file, device maps) relative to
        ``folder``: the TOML of a file written there, which reads back as the same data."""
        return tomlwrite.dumps(_paths_mapped(self.data, lambda p: _relative(p, Path(folder))))

    def lookup(self, key: str):
        return lookup(self.data, key)

    def with_values(self, values: Mapping[str, Any], *, drop: tuple[str, ...] = (),
                    origin: str | None = None) -> "Document":
        """A copy with each dotted key of ``values`` set (see :func:`set_key`) and the top-level
        sections ``drop`` removed. KeyError names a device the configuration does not have.
        With ``origin``, messages about the keys set name it instead of the file that set them before."""
        data = _copied(self.data)
        for key in drop:
            data.pop(key, None)
        for key, value in values.items():
            if datafiles.too_deep(value, datafiles.MAX_NESTING - key.count(".")):  # or holds itself
                raise KeyError(f"{key}: tables and lists nested more than {datafiles.MAX_NESTING} deep")
            try:
                set_key(data, key, value)
            except KeyError as exc:  # named by the key set, as a problem of validation is
                why = exc.args[0]
                raise KeyError(why if why.startswith(f"{key}: ") else f"{key}: {why}") from None
        if origin is None:
            return attrs.evolve(self, data=data)
        origins = self.origins.copy()
        for key, value in values.items():
            parts = tuple(key.split("."))
            origins.drop(parts)
            origins.set(parts, origin)
            if isinstance(value, Mapping):
                for sub in _leaf_paths(value, parts):
                    origins.set(sub, origin)
        files = tuple(f for f in self.files if f != origin) + (origin,)  # set last: it wins
        return attrs.evolve(self, data=data, origins=origins, files=files)

    def attribute(self, problem: str, default: str) -> str:
        """``problem`` ("key.path: message") prefixed with the file that set the key."""
        return _attribute(problem, self.data, self.origins, list(self.files), default)

    def last_origin(self, key_path: str, default: str) -> str:
        """The last file to set ``key_path`` or a key inside it."""
        return _last_origin(self.origins, _key_parts(key_path, self.data), list(self.files), default)


class _Load:
    """What one reading of a configuration collects: its problems, origins and files, and
    the files read (each read once however often it is extended), within the caps above."""

    def __init__(self) -> None:
        self.problems: list[str] = []
        self.origins = Origins()
        self.files: list[str] = []
        self.read: dict[Path, tuple[dict, int]] = {}
        self.merged_files = 0
        self.merged_bytes = 0

    def data(self, path: Path, by: str | None) -> dict | None:
        """The TOML data of ``path`` (never to be changed: it is shared by every use), which the
        ``extends`` of file ``by`` names (None: the configuration itself)."""
        if path not in self.read:
            named = f" (named by extends in {by})" if by else ""
            try:
                text = datafiles.read_text(path, limit=datafiles.CONFIG_MAX_BYTES)
            except datafiles.Refused as exc:
                self.problems.append(f"{path}: {exc}{named}" if str(exc) == "file not found" else
                                     f"{path}: {exc}{named}; a configuration is a TOML text file")
                return None
            if not text.strip():
                self.problems.append(f"{path}: the file is empty; a run config needs at least [vehicle], [tyre], "
                                     "[powertrain] and [track] (or extends = \"...\")")
                return None
            try:
                self.read[path] = (datafiles.parse_toml(text), len(text))
            except datafiles.Refused as exc:
                self.problems.append(f"{path}: {exc}{named}")
                return None
        data, size = self.read[path]
        self.merged_bytes += size
        return data


#: the values TOML gives besides tables and lists: immutable, so a copy may share them
_ATOMS = frozenset({str, int, float, bool, type(None), datetime.date, datetime.time, datetime.datetime})


def _copied(value):
    """``copy.deepcopy(value)`` of configuration data, at a fraction of its time: tables and
    lists are copied, TOML's values shared (they are immutable), anything else deep-copied."""
    if type(value) is dict:
        return {k: v if type(v) in _ATOMS else _copied(v) for k, v in value.items()}
    if type(value) is list:
        if set(map(type, value)) <= _ATOMS:  # a list of numbers at C speed
            return value.copy()
        return [v if type(v) in _ATOMS else _copied(v) for v in value]
    return value if type(value) in _ATOMS else copy.deepcopy(value)


def _merge(base: dict, over: Mapping, origins: Origins | None, origin: str, prefix: tuple = ()) -> dict:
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
            merged = [_copied(d) for d in out.get(key, [])]
            first: dict[str, int] = {}  # each name's first device
            for i, d in enumerate(merged):
                first.setdefault(d["name"], i)
            for dev in val:
                i = first.get(dev["name"])
                dev_path = path + (dev["name"],)  # a device's origins are kept by its name
                if i is not None and dev.get("plugin", merged[i].get("plugin")) == merged[i].get("plugin"):
                    merged[i] = _merge(merged[i], dev, origins, origin, dev_path)
                    if origins is not None:
                        origins.set(dev_path, origin)
                    continue
                if i is None:
                    first[dev["name"]] = len(merged)
                    merged.append(_copied(dev))
                else:
                    merged[i] = _copied(dev)
                _replaced(origins, dev_path, dev, origin)
            out[key] = merged
            if origins is not None:
                origins.set(path, origin)
            continue
        swapped = (path in (("tyre",), ("powertrain",)) and isinstance(val, Mapping)
                   and isinstance(out.get(key), Mapping) and "plugin" in val
                   and val["plugin"] != out[key].get("plugin"))
        if swapped:  # another plugin: its options replace the old plugin's, they do not merge with them
            out[key] = _copied(dict(val))
            _replaced(origins, path, val, origin)
            continue
        if isinstance(val, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = _merge(dict(out[key]), val, origins, origin, path)
        else:
            out[key] = _copied(val)
            if origins is not None:
                origins.drop(path)
        if origins is not None:
            origins.setdefault(path, origin) if isinstance(val, Mapping) else origins.set(path, origin)
            if isinstance(val, Mapping):
                for sub in _leaf_paths(val, path):
                    origins.set(sub, origin)
    return out


def _replaced(origins: Origins | None, path: tuple, table: Mapping, origin: str) -> None:
    """Record that ``origin`` replaced the whole table at ``path`` with ``table``."""
    if origins is None:
        return
    origins.drop(path)
    origins.set(path, origin)
    for sub in _leaf_paths(table, path):
        origins.set(sub, origin)


def _named_tables(value) -> bool:
    return isinstance(value, list) and all(isinstance(d, Mapping) and isinstance(d.get("name"), str) for d in value)


def _leaf_paths(table: Mapping, prefix: tuple):
    for k, v in table.items():
        yield prefix + (k,)
        if isinstance(v, Mapping):
            yield from _leaf_paths(v, prefix + (k,))


def _resolve(path: Path, load: _Load, chain: tuple[Path, ...], by: str | None) -> dict | None:
    """The merged data of ``path`` and the files it extends (``by``: the file whose ``extends``
    names it); ``load`` collects the files merged, parents first."""
    path = datafiles.absolute(path)
    if path in chain:
        load.problems.append(f"{path}: extends itself (cycle: {' -> '.join(map(str, chain + (path,)))})")
        return None
    load.merged_files += 1
    if load.merged_files > MAX_MERGED_FILES:
        load.problems.append(f"{by}: extends: more than {MAX_MERGED_FILES} files merged into one configuration, "
                             "a file counted each time it is extended; extend each file once")
        return None
    data = load.data(path, by)
    if data is None:
        return None
    if load.merged_bytes > MAX_MERGED_BYTES:
        load.problems.append(f"{by}: extends: the files merged into one configuration hold more than "
                             f"{datafiles.size_text(MAX_MERGED_BYTES)} in all, a file counted each time it is extended")
        return None
    return _resolve_data(data, path, str(path), load, chain)


def _resolve_data(data: Mapping, path: Path, label: str, load: _Load, chain: tuple[Path, ...]) -> dict | None:
    """:func:`_resolve` of the data read from ``path`` (not changed), recorded as ``label``."""
    data = dict(data)
    ext = data.pop("extends", None)
    merged: dict = {}
    if ext is not None:
        parents = [ext] if isinstance(ext, str) else ext
        if not isinstance(parents, list) or not all(isinstance(p, str) for p in parents):
            load.problems.append(f"{label}: extends: must be a file path or a list of file paths (got {shown(ext)})")
            return None
        if parents and len(chain) + 1 >= MAX_EXTENDS_DEPTH:
            load.problems.append(f"{label}: extends: a chain of more than {MAX_EXTENDS_DEPTH} files, each "
                                 f"extending the next (this file is number {MAX_EXTENDS_DEPTH}); at most "
                                 f"{MAX_EXTENDS_DEPTH}")
            return None
        for parent in parents:
            target = path.parent / parent
            why = datafiles.refusal(target, limit=datafiles.CONFIG_MAX_BYTES)
            if why == "file not found":
                load.problems.append(f"{label}: extends: {parent!r} not found (looked for "
                                     f"{datafiles.absolute(target)}; a path relative to this file)")
                return None
            if why:
                load.problems.append(f"{label}: extends: {parent!r} {why}; extends names configuration files "
                                     f"(TOML text files of at most {datafiles.size_text(datafiles.CONFIG_MAX_BYTES)})")
                return None
            sub = _resolve(target, load, chain + (path,), label)
            if sub is None:
                return None
            merged = _merge(merged, sub, None, "")  # origins were recorded while resolving the parent
    # paths inside a file are relative to that file: make the ones we know absolute now
    data = _paths_mapped(data, lambda p: str(datafiles.absolute(path.parent / p)))
    load.files.append(label)
    return _merge(merged, data, load.origins, label)


def _paths_mapped(data: Mapping, change) -> dict:
    """A copy of configuration data with ``change`` applied to each file path it holds: aero.map,
    track.path and each device's map (the file paths a configuration can hold)."""
    data = dict(data)
    for sect, key in (("aero", "map"), ("track", "path")):
        tbl = data.get(sect)
        if isinstance(tbl, Mapping) and isinstance(tbl.get(key), str):
            data[sect] = {**tbl, key: change(tbl[key])}
    if isinstance(data.get("devices"), list):
        data["devices"] = [{**dev, "map": change(dev["map"])}
                           if isinstance(dev, Mapping) and isinstance(dev.get("map"), str) else dev
                           for dev in data["devices"]]
    return data


def _relative(path: str, folder: Path) -> str:
    """``path`` relative to ``folder`` (both taken from the current folder if relative), with
    forward slashes; unchanged where no relative path leads there (another drive)."""
    try:
        return Path(os.path.relpath(datafiles.absolute(Path(path)), datafiles.absolute(folder))).as_posix()
    except ValueError:
        return path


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


def _origin(origins: Origins, parts: tuple[str, ...], default: str) -> str:
    for n in range(len(parts), 0, -1):
        found = origins.get(parts[:n])
        if found is not None:
            return found
    return default


def _last_origin(origins: Origins, parts: tuple[str, ...], files: list[str], default: str) -> str:
    """The last file (in the order of ``files``) to set ``parts`` or a key inside it."""
    found = origins.under(parts)
    return max(found, key=lambda f: files.index(f) if f in files else -1) if found else _origin(origins, parts, default)


def _attribute(problem: str, data: Mapping, origins: Origins, files: list[str], default: str) -> str:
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
            found = origins.get(parts + (k,))
            if found is not None and re.search(rf"(?<!\w){re.escape(str(k))}(?!\w)", message):
                by_file.setdefault(found, []).append(str(k))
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
        if len(parts) < 3:
            raise KeyError(f"{key}: a device's value is set by its key path devices.NAME.key (e.g. "
                           "devices.rear_wing.angle); the list of devices is the configuration's own")
        devices = data.get("devices") if isinstance(data.get("devices"), list) else []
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
