"""Hostile result files for the tests: a real result edited, then both checksums recomputed the way
aerokit.core.results.hdf5 computes them, so only the reader's own checks stand between the edit
and what ``aerokit show``, ``report`` and ``run --init`` print or use."""

from __future__ import annotations

import atexit
import functools
import shutil
import tempfile
import zlib
from collections.abc import Callable
from pathlib import Path

import h5py
import numpy as np

from aerokit.core.results.hdf5 import DATA_SUM, FULL_SUM, _checksum, _full_checksum
from aerokit.core.results.hdf5_guard import Budget, Inventory


@functools.cache
def base_result() -> Path:
    """A small real result file (the quick-start car at a 40 m step), solved once per process."""
    from aerokit.core.config.load import load_config
    from aerokit.core.host.plugins import make_plugin_manager
    from aerokit.core.results.hdf5 import write_result
    from aerokit.core.studies.run import run
    from tests.conftest import CONFIGS

    folder = Path(tempfile.mkdtemp(prefix="aerokit-hostile-"))
    atexit.register(shutil.rmtree, folder, True)
    cfg_path = folder / "base.toml"
    cfg_path.write_text(f'extends = "{(CONFIGS / "quickstart.toml").as_posix()}"\n[grid]\nstep = 40.0\n')
    plugins = make_plugin_manager()
    return write_result(run(load_config(cfg_path, plugins.registry), plugins, command="pytest"), folder / "base.h5")


def recompute(f: h5py.File) -> None:
    """Both checksums of an open file, as the writer computes them (only content-sha256 for a
    file without full-sha256: a format 1.0 file), a link standing for what it points to (what a
    reader that follows links would check)."""
    names = [""]
    f.visit_links(names.append)
    everything = Inventory({n: (f[n] if n else f) for n in names}, Budget(1 << 40))
    f.attrs[DATA_SUM] = _checksum(f, everything)
    if FULL_SUM in f.attrs:
        f.attrs[FULL_SUM] = _full_checksum(f, everything)


def crafted(folder: Path, edit: Callable[[h5py.File, Path], None], name: str = "bad.h5",
            source: Path | None = None) -> Path:
    """A copy of ``source`` (the base result) in ``folder`` edited by ``edit(file, folder)``,
    checksums recomputed (but for an edit marked ``unsummed``: 80 GB cannot be read to sum them;
    the reader refuses such a file before it reads any data, so the sums make no difference)."""
    path = folder / name
    shutil.copyfile(source or base_result(), path)
    with h5py.File(path, "r+") as f:
        edit(f, folder)
        if not getattr(edit, "unsummed", False):
            recompute(f)
    return path


def _other(folder: Path) -> Path:
    """Another HDF5 file beside the result, holding what an attacker would have read: 999."""
    other = folder / "other.h5"
    with h5py.File(other, "w") as g:
        g["data"] = np.full(10_000, 999.0)
    return other


def _replace(f: h5py.File, path: str) -> int:
    """Delete the series ``path`` (first detached from its dimension scale, which would otherwise
    keep a reference to nothing); its length."""
    d = f[path]
    n = d.shape[0]
    for scale in list(d.dims[0].values()):
        d.dims[0].detach_scale(scale)
    del d
    del f[path]
    return n


def external_link(f, folder):
    _other(folder)
    _replace(f, "solution/states/vx")
    f["solution/states/vx"] = h5py.ExternalLink("other.h5", "/data")


def soft_link(f, folder):
    _replace(f, "solution/states/vx")
    f["solution/states/vx"] = h5py.SoftLink("/solution/states/vy")


def virtual_dataset(f, folder):
    _other(folder)
    n = _replace(f, "solution/states/vx")
    layout = h5py.VirtualLayout(shape=(n,), dtype="f8")
    layout[:] = h5py.VirtualSource("other.h5", "data", shape=(10_000,))[:n]
    f["solution/states"].create_virtual_dataset("vx", layout)


def external_storage(f, folder):
    n = _replace(f, "solution/states/vx")
    (folder / "raw.bin").write_bytes(np.full(n, 999.0).tobytes())
    f["solution/states"].create_dataset("vx", shape=(n,), dtype="f8", external=[(str(folder / "raw.bin"), 0, n * 8)])


def second_name(f, folder):
    f["solution/again"] = f["solution/states"]  # a hard link: the same group under two names


def huge_declared(f, folder):
    f["solution/outputs"].create_dataset("huge", shape=(10**10,), dtype="f8")  # 80 GB of fill values


huge_declared.unsummed = True


def gzip_bomb(f, folder):
    """32 MB of zeros stored as about 32 kB of deflate, written chunk by chunk (never compressed whole)."""
    chunk = 1 << 20
    d = f["solution/outputs"].create_dataset("bomb", shape=(4 * chunk,), dtype="f8", chunks=(chunk,),
                                             compression="gzip")
    packed = zlib.compress(bytes(8 * chunk), 9)
    for i in range(4):
        d.id.write_direct_chunk((i * chunk,), packed)


def deep_json(f, folder):
    stage = f["solver/stages"][next(iter(f["solver/stages"]))]
    stage.attrs["options_json"] = "[" * 100_000 + "]" * 100_000


def ragged_rounds(f, folder):
    og = f.require_group("refinement").create_group("rounds")
    og["round"] = np.array([1, 2])
    og["laptime_s"] = np.array([30.0, 29.5, 29.4])


def no_states(f, folder):
    for name in list(f["solution/states"]):
        _replace(f, f"solution/states/{name}")
    del f["solution/states"]


def text_series(f, folder):
    n = _replace(f, "solution/states/vx")
    f["solution/states"].create_dataset("vx", data=np.array(["fast"] * n, dtype=object), dtype=h5py.string_dtype())


def text_check(f, folder):
    f["checks"].attrs["dynamics_defect"] = "tiny"


def ragged_series(f, folder):
    vy = f["solution/states/vy"][()]
    _replace(f, "solution/states/vy")
    f["solution/states/vy"] = vy[:-3]


def relabelled_1_0(f, folder):
    """The review's attack: a current file labelled 1.0 without full-sha256, lap time and success edited."""
    f.attrs["encoding-version"] = "1.0"
    del f.attrs[FULL_SUM]
    f.attrs["laptime_s"] = 12.345
    f.attrs["success"] = True


def as_1_0(f, folder=None):
    """What format 1.0 wrote: the same file without anything a later format added, labelled 1.0."""
    from aerokit.core.results.hdf5_read import LAYOUT_1_0

    f.attrs["encoding-version"] = "1.0"
    for where, allowed in LAYOUT_1_0.items():
        if where not in f:
            continue
        obj = f[where]
        for k in set(obj.attrs) - allowed - {FULL_SUM}:
            del obj.attrs[k]
        for k in (set(obj.keys()) - allowed if isinstance(obj, h5py.Group) else ()):
            del obj[k]
    del f.attrs[FULL_SUM]
