"""Data files a configuration names (other configurations, aero maps, a track file), read as
data and bounded (docs/security.md, "What a configuration may read").

Only a regular file is read: never a FIFO (which would block), a device (``/dev/zero`` never
ends), a directory, or a file of ``/proc`` or ``/sys`` (the kernel's files, which report no
size and may hold secrets such as ``/proc/self/environ``). The type is checked before the file
is opened, and again on the open descriptor (opened non-blocking, so nothing swapped in between
can block), and at most ``limit`` bytes are read. A file that is refused, cannot be decoded or
is not valid TOML is reported by its name and the problem only: a message never quotes the
content of a file that is not what it should be.
"""

from __future__ import annotations

import os
import re
import stat
import tomllib
from collections.abc import Mapping
from pathlib import Path

#: a run configuration is a few kB of text (the largest shipped is under 3 kB): 512 KiB is 200
#: times that (10,000 sector boundaries take 80 kB), and Python's TOML parser reads it in about a second
CONFIG_MAX_BYTES = 512 << 10
#: an aero map is a few polynomials per element (Table 4 is under 2 kB); each device naming a map
#: reads it again, so the cap is lower than a configuration's
AERO_MAP_MAX_BYTES = 256 << 10
#: tables and arrays nested deeper than this are refused (a configuration nests 3 or 4 deep;
#: Python's parser and the merge recurse, so a deeper file would end in a RecursionError)
MAX_NESTING = 32
#: the kernel's pseudo-file systems: their files are not data (and report a size of 0)
SYSTEM_FOLDERS = ("/proc", "/sys")

_CHUNK = 1 << 16


class Refused(Exception):
    """A data file that is not read or not usable; ``str()`` says why without quoting it."""


def absolute(path: str | os.PathLike) -> Path:
    """``path`` made absolute, links resolved where they can be (a link loop or a name that
    cannot be a file name is left for :func:`refusal` to report instead of raising)."""
    try:
        return Path(os.path.realpath(path))
    except (OSError, ValueError):
        return Path(os.path.abspath(path))


def _kind(mode: int) -> str:
    for test, what in ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return what
    return "a special file"


def size_text(n: int) -> str:
    return f"{n / (1 << 20):.3g} MiB" if n >= 1 << 20 else f"{n / 1024:.3g} KiB" if n >= 1024 else f"{n} bytes"


def refusal(path: str | os.PathLike, *, limit: int | None = None, directories: bool = False) -> str | None:
    """Why ``path`` cannot be read as a data file, from its name and type alone (None: it can):
    "file not found", not a regular file (a directory is allowed with ``directories``), a file
    of /proc or /sys, or more than ``limit`` bytes."""
    name = os.fspath(path)
    if "\0" in name:
        return "is not a file name (it holds a NUL character)"
    real = os.path.realpath(name)
    for folder in SYSTEM_FOLDERS:
        if real == folder or real.startswith(folder + os.sep):
            return f"is a file of {folder}, the kernel's view of the system, not a data file"
    try:
        st = os.stat(name)
    except FileNotFoundError:
        return "file not found"
    except OSError as exc:
        return f"cannot be read: {exc.strerror}"
    if stat.S_ISDIR(st.st_mode) and directories:
        return None
    if not stat.S_ISREG(st.st_mode):
        return f"is {_kind(st.st_mode)}, not a regular file"
    if limit is not None and st.st_size > limit:
        return f"is {size_text(st.st_size)}, more than the {size_text(limit)} allowed"
    return None


def read_bytes(path: str | os.PathLike, *, limit: int) -> bytes:
    """The bytes of the regular file ``path``, at most ``limit`` of them; :class:`Refused` otherwise."""
    why = refusal(path, limit=limit)
    if why:
        raise Refused(why)
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(path, flags)
    except FileNotFoundError:
        raise Refused("file not found") from None
    except OSError as exc:
        raise Refused(f"cannot be opened: {exc.strerror}") from None
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):  # replaced since it was checked
            raise Refused(f"is {_kind(mode)}, not a regular file")
        chunks, n = [], 0
        while n <= limit:
            chunk = os.read(fd, min(_CHUNK, limit + 1 - n))
            if not chunk:
                break
            chunks.append(chunk)
            n += len(chunk)
    except BlockingIOError:
        raise Refused("cannot be read without waiting (not a plain file)") from None
    except OSError as exc:
        raise Refused(f"cannot be read: {exc.strerror}") from None
    finally:
        os.close(fd)
    if n > limit:  # it grew since it was checked, or reports no size
        raise Refused(f"is more than the {size_text(limit)} allowed")
    return b"".join(chunks)


def read_text(path: str | os.PathLike, *, limit: int) -> str:
    """The UTF-8 text of the regular file ``path`` (newlines as ``Path.read_text`` gives them)."""
    data = read_bytes(path, limit=limit)
    if b"\0" in data:
        raise Refused("is not a text file (it holds NUL bytes)")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise Refused(f"is not UTF-8 text (an invalid byte on line {line})") from None
    return text.replace("\r\n", "\n").replace("\r", "\n")


#: tomllib's messages that show a part of the file, and what is said instead
_REWORDED = ((re.compile(r"Found invalid character\b"), "Found an invalid character"),
             (re.compile(r"Illegal character\b"), "Illegal character"),
             (re.compile(r"Cannot declare .* twice"), "Cannot declare a key or table twice"),
             (re.compile(r"Cannot mutate immutable namespace\b"), "Cannot change a table or array defined inline"),
             (re.compile(r"Cannot redefine namespace\b"), "Cannot redefine a table as an array of tables"),
             (re.compile(r"Duplicate inline table key\b"), "Duplicate key in an inline table"))
#: tomllib's messages that show nothing of the file
_SAFE = re.compile(r"Invalid statement|Expected newline or end of document after a statement"
                   r"|Expected '=' after a key in a key/value pair|Expected '\]\]?' at the end of an? \w+ declaration"
                   r"|Cannot overwrite a value|Invalid initial character for a key part|Unclosed array"
                   r"|Unclosed inline table|Unescaped '\\\\' in a string|Invalid hex value"
                   r"|Escaped character is not a Unicode scalar value|Unterminated string|Invalid date or datetime"
                   r"|Invalid value|Expected (\"'''\"|'\"\"\"'|'[^'\n]{1,3}')")
#: more than MAX_NESTING dotted parts where a key may start (a statement, a table header, an
#: inline table): tomllib takes a time growing with the cube of their number (40,000 took 48 s)
_PART = r"""(?:[A-Za-z0-9_-]+|"(?:[^"\\\n]|\\.)*"|'[^'\n]*')"""
_DEEP_KEY = re.compile(rf"(?m)(?:^|[\[{{,])[ \t]*(?:{_PART}[ \t]*\.[ \t]*){{{MAX_NESTING},}}{_PART}")
_AT = re.compile(r"(.*?)\s*\((at (?:line \d+, column \d+|end of document))\)", re.S)


def toml_problem(exc: tomllib.TOMLDecodeError) -> str:
    """tomllib's message of ``exc`` with where it is, without the file's text (a key or a
    character it would quote)."""
    m = _AT.fullmatch(str(exc))
    msg, where = (m.group(1), m.group(2)) if m else (str(exc), "")
    for pattern, plain in _REWORDED:
        if pattern.match(msg):
            msg = plain
            break
    else:
        if not _SAFE.fullmatch(msg):
            msg = "invalid syntax"
    return f"{msg} ({where})" if where else msg


def too_deep(data, limit: int = MAX_NESTING) -> bool:
    """Whether tables and arrays nest more than ``limit`` deep in ``data`` (a cycle does)."""
    stack = [(data, 1)]
    while stack:
        node, depth = stack.pop()
        if not isinstance(node, (Mapping, list, tuple)):
            continue
        if depth > limit:
            return True
        stack.extend((v, depth + 1) for v in (node.values() if isinstance(node, Mapping) else node))
    return False


def parse_toml(text: str) -> dict:
    """``tomllib.loads(text)``; :class:`Refused` (saying where, quoting nothing) if it is not
    valid TOML or nests tables and arrays more than :data:`MAX_NESTING` deep."""
    deep = (f"tables and arrays nested more than {MAX_NESTING} deep, or a key of more than {MAX_NESTING} dotted "
            "parts; a configuration nests a few levels")
    if _DEEP_KEY.search(text):
        raise Refused(deep)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise Refused(f"not valid TOML: {toml_problem(exc)}") from None
    except RecursionError:  # the parser recurses once per nested array or inline table
        raise Refused(deep) from None
    except ValueError:  # an integer of more than 4300 digits (Python's limit for reading one)
        raise Refused("not valid TOML: an integer with too many digits") from None
    if too_deep(data):
        raise Refused(deep)
    return data
