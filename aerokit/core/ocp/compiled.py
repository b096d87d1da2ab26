"""Compile small CasADi Functions to C with the system compiler, cached by a hash of the code.

The stage functions of the NLP (a collocation point's model, its Jacobian and Hessian) are a
few thousand operations each and are evaluated at every grid point on every IPOPT iteration;
compiled, they run several times faster than in CasADi's virtual machine. Compiling takes
seconds per function the first time and nothing afterwards: the shared object is cached in the
user's cache folder under a name that hashes the generated source and the compiler flags.
If no C compiler is found, the uncompiled Function is returned unchanged.

A cache entry is the shared object and, beside it, the SHA-256 of its bytes (``.so.sha256``),
both put in place atomically; an entry whose file does not match is rebuilt, so a truncated or
damaged library is never loaded. Code is loaded only from a cache folder that this user (or
root) owns and that other users cannot write to; docs/security.md gives the rules.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import stat
import subprocess
import tempfile
from pathlib import Path

import casadi as ca

from ..results.atomic import write_bytes, write_text
from ..contract.errors import CacheError, OutputError

FLAGS = ("-O2", "-fPIC", "-shared", "-fno-math-errno")


def cache_dir() -> Path:
    base = os.environ.get("AEROKIT_CACHE_DIR")
    if base:
        return Path(base)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "aerokit" / "compiled"


def compiler() -> str | None:
    for name in (os.environ.get("CC"), "gcc", "cc", "clang"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


def checked_cache_dir() -> Path:
    """The cache folder, created private (mode 0700) when missing. CacheError if another user
    could put a library in it: owned by someone else than this user or root, or writable by all."""
    path = cache_dir()
    hint = "set AEROKIT_CACHE_DIR to a folder of your own, or [solver] compile = false"
    try:
        path.mkdir(parents=True, exist_ok=True, mode=0o700)
        st = os.stat(path)
    except OSError as exc:
        raise CacheError(f"compiled-function cache {path}: {exc.strerror}; {hint}") from None
    if not stat.S_ISDIR(st.st_mode):
        raise CacheError(f"compiled-function cache {path} is not a folder; {hint}")
    if st.st_uid not in (os.getuid(), 0):
        raise CacheError(f"compiled-function cache {path} belongs to another user (uid {st.st_uid}), whose "
                         f"code aerokit would run; {hint}")
    if st.st_mode & stat.S_IWOTH:
        raise CacheError(f"compiled-function cache {path} is writable by every user (mode "
                         f"{stat.S_IMODE(st.st_mode):o}), so anyone could plant code that aerokit runs; {hint}")
    return path


def _digest_path(target: Path) -> Path:
    return target.with_name(target.name + ".sha256")


def verified(target: Path) -> bool:
    """True if ``target`` is a regular file whose SHA-256 is the one recorded beside it."""
    try:
        if not stat.S_ISREG(os.lstat(target).st_mode):
            return False
        expected = _digest_path(target).read_text(encoding="ascii").strip()
        return hashlib.sha256(target.read_bytes()).hexdigest() == expected
    except (OSError, UnicodeDecodeError):
        return False


def compile_function(fn: ca.Function, *, enabled: bool = True) -> ca.Function:
    """Return a compiled equivalent of ``fn`` (or ``fn`` itself if compilation is off or impossible)."""
    cc = compiler()
    if not enabled or cc is None:
        return fn
    name = fn.name()
    with tempfile.TemporaryDirectory() as tmp:
        cg = ca.CodeGenerator(f"{name}.c", {"with_header": False, "casadi_real": "double"})
        cg.add(fn)
        src_path = Path(tmp) / f"{name}.c"
        cg.generate(str(Path(tmp)) + os.sep)
        src = src_path.read_text()
        key = hashlib.sha256((src + " ".join(FLAGS) + cc).encode()).hexdigest()[:20]
        target = checked_cache_dir() / f"{name}_{key}.so"
        if verified(target):
            return ca.external(name, str(target))
        out = Path(tmp) / "out.so"  # missing or damaged: build it (again)
        proc = subprocess.run([cc, *FLAGS, "-o", str(out), str(src_path), "-lm"], capture_output=True, text=True)
        if proc.returncode != 0:
            return fn  # fall back to the virtual machine; correctness does not depend on this
        data = out.read_bytes()
        try:  # the library first, then its checksum: a reader never trusts a file before it is whole
            write_bytes(target, data, overwrite=True)
            write_text(_digest_path(target), hashlib.sha256(data).hexdigest() + "\n", overwrite=True)
        except OutputError:  # a read-only cache: use this build once, from the private folder
            return ca.external(name, str(out))
        return ca.external(name, str(target))
