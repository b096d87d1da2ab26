"""The compiled-function cache: entries are checked before loading and rebuilt when damaged, and
code is loaded only from a folder that other users cannot write to."""

import os
import stat

import casadi as ca
import pytest

from aerokit.core.ocp import compiled
from aerokit.core.contract.errors import CacheError

pytestmark = pytest.mark.skipif(compiled.compiler() is None, reason="no C compiler")


def _fn():
    x = ca.SX.sym("x", 2)
    return ca.Function("aerokit_cache_test", [x], [ca.sin(x[0]) * x[1] + x[1] ** 3])


@pytest.fixture
def cache(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv("AEROKIT_CACHE_DIR", str(folder))
    return folder


def _entry(cache):
    (so,) = cache.glob("aerokit_cache_test_*.so")
    return so, so.with_name(so.name + ".sha256")


def _value(fn):
    return float(fn([0.3, 2.0]))


def test_an_entry_is_the_library_and_its_checksum(cache):
    expected = _value(_fn())
    assert _value(compiled.compile_function(_fn())) == pytest.approx(expected, rel=1e-14)
    so, digest = _entry(cache)
    assert compiled.verified(so) and len(digest.read_text().strip()) == 64
    assert stat.S_IMODE(cache.stat().st_mode) == 0o700  # created private
    assert not [p for p in cache.iterdir() if p.name.endswith(".tmp")]


@pytest.mark.parametrize("damage", ["truncated", "zeroed", "no checksum", "checksum edited"])
def test_a_damaged_entry_is_rebuilt_not_loaded(cache, damage):
    expected = _value(_fn())
    compiled.compile_function(_fn())
    so, digest = _entry(cache)
    good = so.read_bytes()
    if damage == "truncated":  # what a full disk or a killed copy leaves; loading it was a bus error
        so.write_bytes(good[: len(good) // 2])
    elif damage == "zeroed":
        so.write_bytes(bytes(len(good)))
    elif damage == "no checksum":  # an entry of an aerokit before the checksums
        digest.unlink()
    else:
        digest.write_text("0" * 64 + "\n")
    assert not compiled.verified(so)
    assert _value(compiled.compile_function(_fn())) == pytest.approx(expected, rel=1e-14)
    assert compiled.verified(so) and so.stat().st_size == len(good)


def test_a_cache_folder_that_everyone_can_write_is_refused(cache):
    cache.mkdir(mode=0o700)
    cache.chmod(0o1777)
    with pytest.raises(CacheError, match="writable by every user.*AEROKIT_CACHE_DIR"):
        compiled.compile_function(_fn())
    assert list(cache.iterdir()) == []
    assert compiled.compile_function(_fn(), enabled=False) is not None  # compile = false needs no cache


@pytest.mark.skipif(os.getuid() != 0, reason="giving a folder to another user needs root")
def test_a_cache_folder_of_another_user_is_refused(cache):
    cache.mkdir()
    os.chown(cache, 65534, 65534)
    with pytest.raises(CacheError, match="belongs to another user"):
        compiled.compile_function(_fn())


def test_a_cache_folder_that_is_a_file_is_refused(cache):
    cache.write_text("not a folder")
    with pytest.raises(CacheError, match="cache"):
        compiled.compile_function(_fn())


def test_a_cache_that_cannot_be_written_is_used_read_only(cache, monkeypatch):
    from aerokit.core.contract.errors import OutputError

    def refuse(path, *a, **k):
        raise OutputError(f"cannot write {path}: Read-only file system")

    monkeypatch.setattr(compiled, "write_bytes", refuse)
    expected = _value(_fn())
    assert _value(compiled.compile_function(_fn())) == pytest.approx(expected, rel=1e-14)
    assert list(cache.iterdir()) == []
