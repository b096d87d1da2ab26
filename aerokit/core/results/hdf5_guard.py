"""What a result file may hold before anything of it is read: the walk over its links, without
following one, that refuses links to other places, data kept outside the file and datasets that
declare more than the file can hold; and bounded parsing of the JSON and TOML text inside it.

Every refusal is a :class:`Damaged` naming the object (docs/results-format.md, "Reading rules");
:func:`aerokit.core.results.hdf5.read_result` turns it into ``FILE: damaged result file: WHAT``.
"""

from __future__ import annotations

import json
import math
import tomllib

import attrs
import h5py
import numpy as np


class Damaged(Exception):
    """What is wrong with a result file and where (a dataset's or group's path)."""


@attrs.frozen(kw_only=True)
class Limits:
    """How much a result file may make a reader do. Data may read as at most ``data_slack`` plus
    ``data_factor`` times the file's size in all; a dataset without filters as at most what it
    stores (plus ``fill_slack``: no data made of fill values); a filtered (compressed) one as at
    most ``ratio`` times what it stores plus ``ratio_slack`` (a gzip bomb is refused unread)."""

    max_objects: int = 100_000
    max_depth: int = 32
    max_attributes: int = 1024  # per object
    max_name: int = 1024  # bytes of a link or attribute name
    max_rank: int = 2
    data_factor: int = 8
    data_slack: int = 16 << 20
    fill_slack: int = 4096
    ratio: int = 64
    ratio_slack: int = 4 << 20
    max_chunk: int = 64 << 20  # bytes of one chunk, decompressed
    max_vlen: int = 100_000  # elements of a string dataset (each read on its own)
    max_attr_elements: int = 4096
    max_attr_vlen: int = 16  # elements of a variable-length attribute (strings, reference lists)
    max_refs: int = 4096  # object references inside one variable-length attribute
    max_text: int = 4 << 20  # bytes of the embedded config or of one JSON string
    max_json_depth: int = 32

    def data_budget(self, file_size: int) -> int:
        return self.data_slack + self.data_factor * file_size


LIMITS = Limits()
#: HDF5's own filters (deflate, shuffle, fletcher32, szip, nbit, scale-offset): no filter plugin is loaded
FILTERS = {h5py.h5z.FILTER_DEFLATE: "deflate", h5py.h5z.FILTER_SHUFFLE: "shuffle",
           h5py.h5z.FILTER_FLETCHER32: "fletcher32", h5py.h5z.FILTER_SZIP: "szip",
           h5py.h5z.FILTER_NBIT: "nbit", h5py.h5z.FILTER_SCALEOFFSET: "scale-offset"}
_LINKS = {h5py.h5l.TYPE_SOFT: "a soft link", h5py.h5l.TYPE_EXTERNAL: "an external link"}


def _join(parent: str, name: str) -> str:
    return ("" if parent == "/" else parent) + "/" + name


def _nbytes(n: int) -> str:
    return f"{n:,} bytes"


@attrs.define
class Inventory:
    """What :func:`survey` found: every object by its path (h5py's names: no leading ``/``, the
    root ``""``), and what the file's data may still read as."""

    objects: dict
    budget: "Budget"


def survey(f: h5py.File, file_size: int, limits: Limits = LIMITS) -> Inventory:
    """Walk every link of ``f`` from the root without following any; refuse what a result file
    never holds and what would read more than the file says (variable-length strings are read
    here, one at a time, to count them)."""
    seen = {h5py.h5o.get_info(f.id).addr: "/"}
    objects: dict = {"": f}
    budget = Budget(limits.data_budget(file_size))
    stack = [(f, "/", 0)]
    while stack:
        group, gpath, depth = stack.pop()
        _attributes(group, gpath, limits, budget)
        for raw in _link_names(group, gpath, limits):
            path = _join(gpath, raw.decode("utf-8", "replace"))
            kind = group.id.links.get_info(raw).type
            if kind != h5py.h5l.TYPE_HARD:
                raise Damaged(_link_text(group, raw, kind, path))
            obj = group[raw]
            addr = h5py.h5o.get_info(obj.id).addr
            if addr in seen:
                raise Damaged(f"{path} is a second name of {seen[addr]} (result files name each object once)")
            seen[addr] = path
            objects[path[1:]] = obj
            if len(seen) > limits.max_objects:
                raise Damaged(f"more than {limits.max_objects} objects")
            if isinstance(obj, h5py.Dataset):
                _attributes(obj, path, limits, budget)
                _dataset(obj, path, limits, budget)
            elif isinstance(obj, h5py.Group):
                if depth + 1 > limits.max_depth:
                    raise Damaged(f"{path} is nested more than {limits.max_depth} groups deep")
                stack.append((obj, path, depth + 1))
            else:
                raise Damaged(f"{path} is a named datatype (result files hold groups and datasets only)")
    return Inventory(objects, budget)


def check_attributes(obj, path: str, limits: Limits = LIMITS) -> None:
    """The attributes of one object, as :func:`survey` checks them (before any is read)."""
    _attributes(obj, path, limits, Budget(limits.data_slack))


def read_attribute(obj, key: str, budget: "Budget", limits: Limits = LIMITS):
    """The value of the attribute ``key`` of ``obj`` (checked by :func:`survey`), counted against
    ``budget``: a variable-length value is only known once read, and many may name one string."""
    value = obj.attrs[key]
    if isinstance(value, (bytes, str)) or (isinstance(value, np.ndarray) and value.dtype == object):
        where = f"attribute {key} of /{obj.name.lstrip('/')}"
        if isinstance(value, np.ndarray):
            items = value.reshape(-1)
            refs = sum(len(x) for x in items if isinstance(x, np.ndarray))
            if refs > limits.max_refs:
                raise Damaged(f"{where} holds {refs:,} references")
        budget.take(_size(value), where)
    return value


def _link_names(group: h5py.Group, gpath: str, limits: Limits) -> list[bytes]:
    names: list[bytes] = []

    def take(name: bytes):
        if len(name) > limits.max_name:
            raise Damaged(f"a link name of {len(name)} bytes in {gpath}")
        names.append(name)
        if len(names) > limits.max_objects:
            raise Damaged(f"{gpath} holds more than {limits.max_objects} links")

    group.id.links.iterate(take)
    return names


def _link_text(group: h5py.Group, raw: bytes, kind: int, path: str) -> str:
    what = _LINKS.get(kind, "a user-defined link")
    try:
        val = group.id.links.get_val(raw)
    except Exception:  # a user-defined link: its value is not ours to decode
        val = None
    if kind == h5py.h5l.TYPE_EXTERNAL and val:
        target = f" to {val[0].decode('utf-8', 'replace')}"
    elif kind == h5py.h5l.TYPE_SOFT and val:
        target = f" to {val.decode('utf-8', 'replace')}"
    else:
        target = ""
    return f"{what} {path}{target}; result files hold no links"


def _dataset(d: h5py.Dataset, path: str, limits: Limits, budget: "Budget") -> None:
    plist = d.id.get_create_plist()
    if plist.get_layout() == h5py.h5d.VIRTUAL:
        raise Damaged(f"{path} is a virtual dataset (its data would come from other files)")
    if plist.get_external_count():
        name = plist.get_external(0)[0].decode("utf-8", "replace")
        raise Damaged(f"{path} keeps its data in the external file {name}; result files hold their data")
    filters = [plist.get_filter(i)[0] for i in range(plist.get_nfilters())]
    for code in filters:
        if code not in FILTERS:
            raise Damaged(f"{path} needs the HDF5 filter {code}, which is not one of HDF5's own")
    shape = d.shape
    if shape is None:
        raise Damaged(f"{path} has no dataspace")
    if len(shape) > limits.max_rank:
        raise Damaged(f"{path} has {len(shape)} dimensions")
    vlen = _dataset_type(d.dtype, path)
    if vlen and len(shape) > 1:
        raise Damaged(f"{path} is a {len(shape)}-dimensional array of strings")
    n = math.prod(shape)
    item = 16 if vlen else d.dtype.itemsize  # a variable-length element is a 16-byte heap reference
    declared, stored = n * item, d.id.get_storage_size()
    if filters and declared > limits.ratio * stored + limits.ratio_slack:
        raise Damaged(f"{path} declares {_nbytes(declared)} from {_nbytes(stored)} compressed "
                      f"(more than {limits.ratio} times)")
    if not filters and declared > stored + limits.fill_slack:
        raise Damaged(f"{path} declares {_nbytes(declared)} but holds {_nbytes(stored)}")
    if d.chunks is not None and math.prod(d.chunks) * item > limits.max_chunk:
        raise Damaged(f"{path} has chunks of {_nbytes(math.prod(d.chunks) * item)}")
    budget.take(declared, path)
    if vlen:
        if n > limits.max_vlen:
            raise Damaged(f"{path} holds {n:,} strings")
        for i in range(n):  # one at a time: many elements may name the same stored string
            budget.take(_size(d[()] if not shape else d[i]), path)


def _dataset_type(dt: np.dtype, path: str) -> bool:
    """True for variable-length strings; numbers and fixed strings pass; anything else is refused."""
    if h5py.check_string_dtype(dt) is not None:
        return dt.kind == "O"
    if dt.kind in "biuf" and dt.names is None and dt.subdtype is None:
        return False
    raise Damaged(f"{path} has the type {dt} (result datasets hold numbers and strings)")


_ATTR_CLASSES = {h5py.h5t.INTEGER, h5py.h5t.FLOAT, h5py.h5t.ENUM, h5py.h5t.STRING, h5py.h5t.VLEN,
                 h5py.h5t.REFERENCE}


def _attributes(obj, path: str, limits: Limits, budget: "Budget") -> None:
    """Attributes before any is read: how many, their shapes and kinds of type (reading counts the rest)."""
    count = h5py.h5o.get_info(obj.id).num_attrs
    if count > limits.max_attributes:
        raise Damaged(f"{path} has {count} attributes")
    names: list[bytes] = []
    h5py.h5a.iterate(obj.id, lambda name: names.append(name))
    for raw in names:
        where = f"attribute {raw.decode('utf-8', 'replace')} of {path}"
        if len(raw) > limits.max_name:
            raise Damaged(f"an attribute name of {len(raw)} bytes on {path}")
        aid = h5py.h5a.open(obj.id, raw)
        shape = aid.shape
        if shape is None or len(shape) > 1:
            raise Damaged(f"{where} is not a value or a list")
        n, cls = math.prod(shape), aid.get_type().get_class()
        if cls == h5py.h5t.COMPOUND:  # a dimension scale's REFERENCE_LIST: (object reference, index) pairs
            dt = aid.dtype
            if not all(h5py.check_ref_dtype(dt.fields[k][0]) is h5py.Reference or dt.fields[k][0].kind in "iu"
                       for k in dt.names):
                raise Damaged(f"{where} has the type {dt}")
            if n > limits.max_attr_elements:
                raise Damaged(f"{where} has {n:,} elements")
            budget.take(n * dt.itemsize, where)
        elif cls in _ATTR_CLASSES:
            if n > limits.max_attr_vlen:  # a variable-length element may name any stored string
                raise Damaged(f"{where} has {n:,} elements")
        else:
            raise Damaged(f"{where} is of an HDF5 type class ({cls}) result files do not use")


def _size(value) -> int:
    if isinstance(value, (bytes, str)):
        return len(value)
    arr = np.asarray(value, dtype=object).reshape(-1)
    return sum(len(x) if isinstance(x, (bytes, str, np.ndarray)) else 8 for x in arr)


@attrs.define
class Budget:
    """What the data of a file may read as, in all."""

    limit: int
    used: int = 0

    def take(self, n: int, where: str) -> None:
        self.used += n
        if self.used > self.limit:
            raise Damaged(f"its data would read as more than {_nbytes(self.limit)} (at {where})")


def parse_json(text: str, where: str, limits: Limits = LIMITS):
    """``text`` as JSON, refused when longer than ``max_text`` or nested deeper than
    ``max_json_depth`` (deep JSON is damage, not a RecursionError)."""
    if len(text) > limits.max_text:
        raise Damaged(f"{where} holds {len(text):,} characters of JSON")
    try:
        value = json.loads(text)
    except RecursionError:
        raise Damaged(f"{where} is JSON nested too deep to read") from None
    except ValueError as exc:
        raise Damaged(f"{where} is not JSON ({exc})") from None
    stack, deepest = [(value, 0)], 0
    while stack:
        v, depth = stack.pop()
        if isinstance(v, (dict, list)):
            deepest = max(deepest, depth + 1)
            if deepest > limits.max_json_depth:
                raise Damaged(f"{where} is JSON nested more than {limits.max_json_depth} deep")
            stack.extend((x, depth + 1) for x in (v.values() if isinstance(v, dict) else v))
    return value


def parse_toml(text: str, where: str, limits: Limits = LIMITS) -> dict:
    """``text`` as TOML, refused when longer than ``max_text`` or not TOML (nesting too deep included)."""
    if len(text) > limits.max_text:
        raise Damaged(f"{where} holds {len(text):,} characters")
    try:
        return tomllib.loads(text)
    except (tomllib.TOMLDecodeError, RecursionError) as exc:
        raise Damaged(f"{where} is not TOML ({type(exc).__name__}: {exc})") from None
