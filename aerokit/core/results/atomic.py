"""Writing files safely: the one way aerokit puts a file in place (results, reports, figures, the
sweep index and point configurations, aero-map TOML, plugin skeletons, the compiled-function cache).

Every file is written to a new temporary file beside its target, created exclusively
(``O_CREAT | O_EXCL | O_NOFOLLOW``) under an unpredictable name, written through the descriptor
that created it, flushed to disk and then moved into place: renamed over the target when
overwriting, hard-linked (which refuses an existing name) when not. A symbolic link planted in
the folder is never followed, and no half-written file ever has the final name.

Temporary names are ``.<name>.aerokit-<host>-<pid>-<random>.tmp``; a writer removes such files
of dead processes of this host in the folder it writes to, so a killed run leaves nothing for
long. :func:`claim_output` checks an output location and locks it before the work that produces
it (a solve), so problems and a second concurrent writer are found at the start.
docs/security.md describes the rules.
"""

from __future__ import annotations

import errno
import fcntl
import os
import re
import secrets
import socket
import stat
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import BinaryIO

from ..contract.errors import OutputError

_TMP = re.compile(r"^\..+\.aerokit-(?P<host>[A-Za-z0-9-]+)-(?P<pid>\d+)-[0-9a-f]{16}\.tmp$")
_NO_LINK = {errno.EPERM, errno.ENOTSUP, errno.EOPNOTSUPP, errno.EXDEV, errno.EMLINK, errno.ENOSYS}


def _host() -> str:
    return re.sub(r"[^A-Za-z0-9]", "-", socket.gethostname())[:32] or "host"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # exists, another user's
        return True
    return True


def remove_stale_temporaries(folder: str | Path) -> list[Path]:
    """Remove the temporary files of dead aerokit writers of this host in ``folder``; returns them.

    Only regular files of this user whose name is exactly an aerokit temporary name, written on
    this host by a process that no longer exists, are removed; anything else is left alone.
    """
    folder = Path(folder)
    host, me, uid = _host(), os.getpid(), os.getuid()
    removed = []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for entry in entries:
        m = _TMP.match(entry.name)
        if m is None or m["host"] != host or int(m["pid"]) == me or _alive(int(m["pid"])):
            continue
        try:
            st = entry.stat(follow_symlinks=False)
            if stat.S_ISREG(st.st_mode) and st.st_uid == uid:
                os.unlink(entry.path)
                removed.append(Path(entry.path))
        except OSError:
            continue
    return removed


def ensure_folder(folder: str | Path, *, writing: Path | None = None) -> Path:
    """Create ``folder`` (and its parents) if needed; OutputError naming it (and the file
    ``writing`` is for) if that is impossible."""
    folder = Path(folder)
    head = f"cannot write {writing}: " if writing is not None else ""
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise OutputError(f"{head}{folder} exists and is not a folder") from None
    except NotADirectoryError:
        raise OutputError(f"{head}cannot create the folder {folder}: a part of its path is a file") from None
    except OSError as exc:
        raise OutputError(f"{head}cannot create the folder {folder}: {exc.strerror}") from None
    if not folder.is_dir():
        raise OutputError(f"{head}{folder} is not a folder")
    return folder


def check_name(path: Path) -> None:
    """Refuse a file name or path longer than the file system takes (OutputError, not an OSError later)."""
    folder = path.parent if str(path.parent) else Path(".")
    try:
        name_max, path_max = os.pathconf(folder, "PC_NAME_MAX"), os.pathconf(folder, "PC_PATH_MAX")
    except (OSError, ValueError):
        name_max, path_max = 255, 4096
    name = len(os.fsencode(path.name))
    if name > name_max:
        raise OutputError(f"cannot write {str(path)[:80]}...: its file name is {name} bytes long, and this file "
                          f"system takes at most {name_max}; choose a shorter name")
    whole = len(os.fsencode(os.path.abspath(path)))
    if whole >= path_max:
        raise OutputError(f"cannot write {str(path)[:80]}...: its path is {whole} bytes long, and this file system "
                          f"takes less than {path_max}; choose a shorter path")


def _create_temporary(path: Path) -> tuple[int, Path]:
    """A new, empty temporary file beside ``path``, created exclusively: (descriptor, its path)."""
    flags = os.O_RDWR | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW | os.O_CLOEXEC
    base = f".{path.name[:120]}.aerokit-{_host()}-{os.getpid()}-"
    for _ in range(8):
        tmp = path.with_name(base + secrets.token_hex(8) + ".tmp")
        try:
            return os.open(tmp, flags, 0o666), tmp
        except FileExistsError:
            continue
        except OSError as exc:
            raise OutputError(f"cannot write {path}: cannot create files in {path.parent}: {exc.strerror}") from None
    raise OutputError(f"cannot write {path}: cannot create a temporary file in {path.parent}")


def _publish(tmp: Path, path: Path, overwrite: bool) -> None:
    if overwrite:
        os.replace(tmp, path)
        return
    try:
        os.link(tmp, path, follow_symlinks=False)  # refuses an existing name, atomically
    except FileExistsError:
        raise OutputError(f"{path} already exists; choose another name or pass --overwrite") from None
    except OSError as exc:
        if exc.errno not in _NO_LINK:
            raise
        if os.path.lexists(path):  # no hard links on this file system: check, then rename
            raise OutputError(f"{path} already exists; choose another name or pass --overwrite") from None
        os.replace(tmp, path)
    else:
        os.unlink(tmp)


@contextmanager
def atomic_file(path: str | Path, *, overwrite: bool = False) -> Iterator[BinaryIO]:
    """Yield a binary file object to write ``path``'s content to; on success it is put in place
    as ``path``, on failure (or interruption) removed. Refuses an existing ``path`` (OutputError)
    unless ``overwrite``; the refusal is checked again, atomically, when the file is put in place."""
    path = Path(path)
    check_name(path)
    if not overwrite and os.path.lexists(path):
        raise OutputError(f"{path} already exists; choose another name or pass --overwrite")
    ensure_folder(path.parent, writing=path)
    remove_stale_temporaries(path.parent)
    fd, tmp = _create_temporary(path)
    try:
        with os.fdopen(fd, "w+b") as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
            written = os.fstat(fh.fileno())
        now = os.lstat(tmp)
        if (now.st_dev, now.st_ino) != (written.st_dev, written.st_ino):
            raise OutputError(f"cannot write {path}: its temporary file {tmp.name} was replaced while it was "
                              "being written; nothing was put in place")
        _publish(tmp, path, overwrite)
    except OutputError:
        raise
    except OSError as exc:  # e.g. the disk is full, the target is a folder
        raise OutputError(f"cannot write {path}: {exc.strerror or exc}") from None
    finally:
        tmp.unlink(missing_ok=True)


def write_bytes(path: str | Path, data: bytes, *, overwrite: bool = False) -> Path:
    with atomic_file(path, overwrite=overwrite) as fh:
        fh.write(data)
    return Path(path)


def write_text(path: str | Path, text: str, *, overwrite: bool = False) -> Path:
    """Write ``text`` as UTF-8 (newlines as given) through :func:`atomic_file`."""
    return write_bytes(path, text.encode("utf-8"), overwrite=overwrite)


def _lock(lock: Path, path: Path) -> int | None:
    """An exclusive ``flock`` on ``lock`` (created if needed); None if the file system has no locks."""
    flags = os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC
    for _ in range(8):
        try:
            fd = os.open(lock, flags, 0o644)
        except OSError as exc:
            if exc.errno == errno.ELOOP:
                raise OutputError(f"cannot lock {path}: {lock} is a symbolic link; remove it") from None
            raise OutputError(f"cannot write {path}: cannot create files in {path.parent}: {exc.strerror}") from None
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            os.close(fd)
            raise OutputError(f"cannot lock {path}: {lock} is not a regular file; remove it")
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise OutputError(f"{path} is being written by another aerokit process (it holds {lock}); "
                              "wait for it to finish or choose another name") from None
        except OSError:  # no locks on this file system: go on without
            os.close(fd)
            return None
        try:  # the previous holder may have removed the file between our open and our lock
            now = os.stat(lock, follow_symlinks=False)
            if (now.st_dev, now.st_ino) == (st.st_dev, st.st_ino):
                return fd
        except FileNotFoundError:
            pass
        os.close(fd)
    raise OutputError(f"cannot lock {path}: {lock} keeps changing")


def _unlock(fd: int | None, lock: Path) -> None:
    if fd is None:
        return
    try:
        st, now = os.fstat(fd), os.stat(lock, follow_symlinks=False)
        if (now.st_dev, now.st_ino) == (st.st_dev, st.st_ino):
            os.unlink(lock)  # while still holding the lock: a waiting opener sees it gone and retries
    except OSError:
        pass
    finally:
        os.close(fd)


@contextmanager
def claim_output(path: str | Path, *, overwrite: bool = False) -> Iterator[Path]:
    """Check that ``path`` can be written and hold it for this process until the block ends.

    Creates the folder, proves that a file can be created in it, refuses an existing ``path``
    unless ``overwrite``, and takes an exclusive lock (``.<name>.aerokit-lock`` beside it, removed
    on release) that a second claim of the same path, in any process, is refused. Taken before a
    solve and held until its result is written. Raises OutputError (exit code 2) naming the path.
    """
    path = Path(path)
    check_name(path)
    folder = ensure_folder(path.parent, writing=path)
    if path.is_dir():
        raise OutputError(f"{path} is a folder; give a file name")
    if not overwrite and os.path.lexists(path):
        raise OutputError(f"{path} already exists; choose another name or pass --overwrite")
    fd, probe = _create_temporary(path)  # the folder takes new files (permissions, read-only mounts)
    os.close(fd)
    probe.unlink()
    lock = folder / f".{path.name[:120]}.aerokit-lock"
    held = _lock(lock, path)
    try:
        yield path
    finally:
        _unlock(held, lock)
