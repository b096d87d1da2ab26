"""Track files as the track sources read them: found by name or path, read only when they are
regular files within the caps, and quoted in messages only where that cannot show a stranger's file.

A configuration names a track file (``track.path``) and travels between engineers, so a track
source reads only what is plainly a track file (docs/security.md, "Track files"): a regular file
(not a FIFO, a device or a /proc file, which could block or read what is not on disk), of at
most :data:`MAX_BYTES`, holding at most :data:`MAX_POINTS` points and a lap of at most
:data:`MAX_LENGTH`. Messages give line numbers and counts; a cell is quoted only when
:func:`quoted` finds it short, printable ASCII.
"""

from __future__ import annotations

import errno
import os
import stat
from collections.abc import Sequence
from pathlib import Path

from aerokit import TrackError

#: bytes; the largest real track files are under 1 MB (20 TUM centre lines: 42 kB; 3-D ribbons: 545 kB),
#: a 1,000,000-point CSV centre line is 40 MB
MAX_BYTES = 64_000_000
#: centre-line points: 1,000 in a TUM file at 5 m spacing; a million is a 3 km lap at 3 mm or the
#: longest allowed lap at 5 cm
MAX_POINTS = 1_000_000
#: m: the longest circuit raced by cars, the Nordschleife, is 20.8 km (25.4 km in its 24-hour
#: layout); the problem's size grows with the lap
MAX_LENGTH = 50_000.0
#: a cell longer than this (characters) or not printable ASCII is described, never quoted
QUOTE_CHARS = 20

_KINDS = [(stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISCHR, "a character device"),
          (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket")]


def _kind(mode: int) -> str:
    return next((what for test, what in _KINDS if test(mode)), "not a regular file")


def refuse_special(path: Path, *, folders: bool = False) -> None:
    """Raise TrackError if ``path`` exists and is not a regular file (following links; a folder is
    let through with ``folders``), without opening it."""
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return
    if not (stat.S_ISREG(mode) or (folders and stat.S_ISDIR(mode))):
        raise TrackError(f"{path}: is {_kind(mode)}, not a regular file; a track file must be a regular file")


def read_bytes(path: Path) -> bytes:
    """The bytes of track file ``path``: a regular file of at most MAX_BYTES, else TrackError.

    Never blocks and never reads a special file: the kind is checked before opening (a FIFO,
    a device), the open does not wait (O_NONBLOCK) and is checked again, and a file that reads
    more than its size (a /proc or /sys file, whose size says 0) is refused.
    """
    refuse_special(path)
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0) | getattr(os, "O_BINARY", 0)
    try:
        fd = os.open(path, flags)
    except OSError as exc:
        raise TrackError(f"{path}: cannot read the track file: {exc.strerror or exc}") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise TrackError(f"{path}: is {_kind(info.st_mode)}, not a regular file; a track file must be a "
                             "regular file")
        if info.st_size > MAX_BYTES:
            raise TrackError(f"{path}: {info.st_size / 1e6:.1f} MB is too large for a track file (at most "
                             f"{MAX_BYTES / 1e6:.0f} MB)")
        chunks, total = [], 0
        while total <= info.st_size:
            try:
                chunk = os.read(fd, info.st_size + 1 - total)
            except OSError as exc:
                if exc.errno in (errno.EAGAIN, errno.EWOULDBLOCK):
                    chunk = b"?"  # data that is not there yet: not a file on disk
                else:
                    raise TrackError(f"{path}: cannot read the track file: {exc.strerror or exc}") from None
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
        if total > info.st_size:
            raise TrackError(f"{path}: is not a regular file on disk: it reads more than its size of {info.st_size} "
                             "bytes, as the files of /proc and /sys do; a track file must be a regular file")
        return b"".join(chunks)
    finally:
        os.close(fd)


def read_text(path: Path) -> str:
    """The text of track file ``path`` (UTF-8, an optional byte-order mark): :func:`read_bytes`, then
    refused, without quoting it, if it is binary (a NUL byte) or not UTF-8."""
    raw = read_bytes(path)
    nul = raw.find(b"\0")
    if nul >= 0:
        raise TrackError(f"{path}: is a binary file (byte {nul + 1} is NUL), not a text track file")
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise TrackError(f"{path}: is not UTF-8 text (byte {exc.start + 1} is not UTF-8); a track file is a text "
                         "file") from None


def quoted(cell: str) -> str | None:
    """``cell`` quoted (repr) if it is short printable ASCII (at most QUOTE_CHARS), else None."""
    text = cell.strip()
    if len(text) <= QUOTE_CHARS and all(" " <= ch <= "~" for ch in text):
        return repr(text)
    return None


def described(cell: str) -> str:
    """``cell`` for a message: :func:`quoted`, or its length in characters."""
    return quoted(cell) or f"a cell of {len(cell.strip())} characters"


def check_size(path, *, points: int | None = None, length: float | None = None) -> None:
    """Refuse a track of more than MAX_POINTS points or a lap longer than MAX_LENGTH, naming the file."""
    if points is not None and points > MAX_POINTS:
        raise TrackError(f"{path}: {points:,} centre-line points are too many for a track (at most {MAX_POINTS:,})")
    if length is not None and not length <= MAX_LENGTH:
        raise TrackError(f"{path}: the lap is {length / 1000:.1f} km long; at most {MAX_LENGTH / 1000:.0f} km is "
                         "allowed (the longest circuit raced by cars, the Nordschleife, is 20.8 km)")


def track_files(search_path: Sequence[Path], suffix: str) -> list[Path]:
    """Every ``*<suffix>`` file in the folders of ``search_path``, folder by folder, sorted by name."""
    return [f for folder in search_path if folder.is_dir() for f in sorted(folder.iterdir())
            if f.suffix.lower() == suffix]


def track_file(ref: str, search_path: Sequence[Path], suffix: str, *, any_existing: bool = False,
               others: Sequence[str] = ()) -> Path | None:
    """The file a track reference names: ``ref`` itself when it ends in ``suffix`` (or, with
    ``any_existing``, is any existing file not ending in one of ``others``, the suffixes of other
    sources), else the first ``<ref><suffix>`` (case-insensitive) on ``search_path``; None when
    there is none. A ``ref`` that names something other than a regular file or a folder (a FIFO,
    a device) is refused (TrackError) without being opened."""
    path = Path(ref).expanduser()
    mine = path.suffix.lower() == suffix
    any_existing = any_existing and path.suffix.lower() not in others
    if mine or any_existing:
        refuse_special(path, folders=True)  # a folder may share a track's name
    if mine or (any_existing and path.is_file()):
        return path if path.is_file() else None
    return next((f for f in track_files(search_path, suffix) if f.stem.lower() == ref.lower()), None)


def searched_for(ref: str, search_path: Sequence[Path], suffix: str) -> list[str]:
    """Where :func:`track_file` looked for ``ref``, in words, for a missing-track message."""
    path = Path(ref).expanduser()
    if path.suffix.lower() == suffix:
        return [f"{path.resolve()} (no such file)"]
    return [f"{p}{'' if p.is_dir() else ' (folder does not exist)'}: no {ref}{suffix}" for p in search_path]
