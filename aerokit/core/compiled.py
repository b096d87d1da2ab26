"""Compile small CasADi Functions to C with the system compiler, cached by a hash of the code.

The stage functions of the NLP (a collocation point's model, its Jacobian and Hessian) are a
few thousand operations each and are evaluated at every grid point on every IPOPT iteration;
compiled, they run 5-10x faster than in CasADi's virtual machine. Compiling takes a second or
two per function the first time and nothing afterwards: the shared object is cached in the
user's cache folder under a name that hashes the generated source and the compiler flags.
If no C compiler is found, the uncompiled Function is returned unchanged.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import casadi as ca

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
        target_dir = cache_dir()
        target = target_dir / f"{name}_{key}.so"
        if not target.exists():
            target_dir.mkdir(parents=True, exist_ok=True)
            out = Path(tmp) / "out.so"
            proc = subprocess.run([cc, *FLAGS, "-o", str(out), str(src_path), "-lm"], capture_output=True, text=True)
            if proc.returncode != 0:
                return fn  # fall back to the virtual machine; correctness does not depend on this
            partial = target.with_suffix(f".{os.getpid()}.tmp")
            shutil.copyfile(out, partial)
            os.replace(partial, target)  # atomic: concurrent builds never see half a file
    return ca.external(name, str(target))
