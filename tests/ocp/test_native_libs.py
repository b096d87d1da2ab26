"""[solver] allocator and blas_threads: process-wide settings of the C libraries under IPOPT."""

import ctypes
import platform

import pytest

from aerokit.core.solve import native_libs


def test_system_mode_leaves_the_allocator_alone():
    assert native_libs.apply_allocator("system") is False


class _MallInfo2(ctypes.Structure):
    _fields_ = [(name, ctypes.c_size_t) for name in ("arena", "ordblks", "smblks", "hblks", "hblkhd", "usmblks",
                                                       "fsmblks", "uordblks", "fordblks", "keepcost")]


@pytest.mark.skipif(platform.system() != "Linux" or platform.libc_ver()[0] != "glibc", reason="glibc only")
def test_retain_mode_serves_a_large_block_from_the_heap_and_keeps_it_after_free():
    libc = ctypes.CDLL("libc.so.6")
    libc.malloc.restype, libc.malloc.argtypes = ctypes.c_void_p, [ctypes.c_size_t]
    libc.free.argtypes = [ctypes.c_void_p]
    libc.mallinfo2.restype = _MallInfo2
    size = 64 << 20  # above glibc's default mmap threshold (at most 32 MB)
    assert native_libs.apply_allocator("retain") is True
    block = libc.malloc(size)
    mapped = libc.mallinfo2().hblkhd  # bytes in mmap'd blocks: the new block is not one of them
    libc.free(block)
    kept = libc.mallinfo2().fordblks  # free bytes kept in the heap: the block is
    assert mapped < size
    assert kept >= size


def test_bad_allocator_value_is_refused_with_the_allowed_ones(tmp_path, plugins):
    from aerokit.core.contract.errors import ConfigError
    from tests.conftest import quickstart_config

    with pytest.raises(ConfigError, match=r"solver.allocator: must be one of 'retain', 'system'"):
        quickstart_config(tmp_path, plugins, "bad", body='[solver]\nallocator = "huge"\n')


def test_blas_threads_sets_the_openblas_that_mumps_calls():
    lib = native_libs._casadi_openblas()
    if lib is None:
        pytest.skip("this CasADi ships no OpenBLAS of its own")
    before = int(lib.openblas_get_num_threads())
    try:
        assert native_libs.set_blas_threads(1) == 1
        assert int(lib.openblas_get_num_threads()) == 1
        assert native_libs.set_blas_threads(0) == 1  # 0 leaves the current choice alone
    finally:
        lib.openblas_set_num_threads(before)


def test_negative_blas_threads_is_refused(tmp_path, plugins):
    from aerokit.core.contract.errors import ConfigError
    from tests.conftest import quickstart_config

    with pytest.raises(ConfigError, match=r"solver.blas_threads"):
        quickstart_config(tmp_path, plugins, "bad", body="[solver]\nblas_threads = -1\n")
