"""Configuration files that are not what they say: they read only what they name, bounded.

A configuration and the files it names (``extends``, ``aero.map``, a device's ``map``,
``track.path``) are untrusted: a special file (a FIFO, ``/dev/zero``, ``/proc``) is refused
before it is read, a config or aero map over its size cap is refused, ``extends`` chains and
repetitions and nesting are capped, and no message quotes a file that is not a config.
"""

from __future__ import annotations

import math
import os
import time
from pathlib import Path

import pytest

from tests.conftest import CAR, ROOT
from tests.hostile.harness import Case, config, quick, run_case

QUICK = (ROOT / "configs" / "quickstart.toml").as_posix()
#: what /etc/passwd and /proc/self/environ hold, which no message may show
PASSWD = ("root:", "/bin/", "nologin")
ENVIRON = ("PATH=", "HOME=", "\\x00", "AEROKIT_TRACK_PATH")
CAP = "TOML text files of at most 512 KiB"


def _write(folder: Path, name: str, text: str | bytes) -> Path:
    path = folder / name
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    return path


def _extends(target: str, body: str = ""):
    def make(d: Path):
        _write(d, "run.toml", f'extends = "{target}"\n{body}')
        return ["check", "run.toml"]
    return make


def _fifo(name: str, body: str):
    """A FIFO ``name`` in the folder (nobody writes to it: reading it would block) and run.toml."""
    def make(d: Path):
        os.mkfifo(d / name)
        _write(d, "run.toml", body)
        return ["check", "run.toml"]
    return make


def _the_fifo(d: Path):
    os.mkfifo(d / "run.toml")
    return ["check", "run.toml"]


def _diamond(d: Path):  # each file extends its parent twice: 2**30 files merged before
    _write(d, "p0.toml", f'extends = "{QUICK}"\n')
    for i in range(1, 30):
        _write(d, f"p{i}.toml", f'extends = ["p{i - 1}.toml", "p{i - 1}.toml"]\n')
    return ["check", "p29.toml"]


def _chain(n: int):
    def make(d: Path):
        _write(d, "c0.toml", f'extends = "{QUICK}"\n')
        for i in range(1, n):
            _write(d, f"c{i}.toml", f'extends = "c{i - 1}.toml"\n')
        return ["check", f"c{n - 1}.toml"]
    return make


def _cycle(d: Path):
    _write(d, "a.toml", 'extends = "b.toml"\n')
    _write(d, "b.toml", 'extends = "a.toml"\n')
    return ["check", "a.toml"]


def _raw(text: str | bytes):
    def make(d: Path):
        _write(d, "run.toml", text)
        return ["check", "run.toml"]
    return make


def _big(n_bytes: int, name: str = "run.toml", head: str = f'extends = "{QUICK}"\n'):
    """A config of about ``n_bytes``: ``head`` and then unknown keys of [vehicle]."""
    lines, size, i = [head, "[vehicle]\n"], len(head) + 10, 0
    while size < n_bytes:
        line = f"key_{i:07d} = {i}\n"
        lines.append(line)
        size += len(line)
        i += 1
    return "".join(lines)


def _over_cap(d: Path):
    _write(d, "run.toml", _big(600 << 10))
    return ["check", "run.toml"]


def _repeated_big(d: Path):  # three files under the cap each, 1.2 MB merged
    for name in ("a", "b", "c"):
        _write(d, f"{name}.toml", _big(400 << 10, head=""))
    _write(d, "run.toml", f'extends = ["{QUICK}", "a.toml", "b.toml", "c.toml"]\n')
    return ["check", "run.toml"]


def _devices(n: int):  # 280 kB of devices: 51 s to check before (each merge scanned every origin)
    def make(d: Path):
        body = "".join(f'[[devices]]\nname = "w{i}"\nplugin = "static_wing"\nelements = ["RW"]\nangle = 5.0\n'
                       for i in range(n))
        quick(d, body)
        return ["check", "run.toml"]
    return make


def _loop(d: Path):
    os.symlink("loop2.toml", d / "loop1.toml")
    os.symlink("loop1.toml", d / "loop2.toml")
    _write(d, "run.toml", 'extends = "loop1.toml"\n')
    return ["check", "run.toml"]


def _folder(d: Path):
    (d / "sub").mkdir()
    _write(d, "run.toml", 'extends = "sub"\n')
    return ["check", "run.toml"]


def _aero(value: str):
    return lambda d: ["check", quick(d, f'[aero]\nmap = "{value}"\n')]


def _device_map(value: str):
    return lambda d: ["check", quick(d, f'[[devices]]\nname = "rear_wing"\nmap = "{value}"\n')]


def _track(value: str):
    return lambda d: ["check", config(d, f'[track]\npath = "{value}"\n')]


def _fifo_aero(d: Path):
    os.mkfifo(d / "map.toml")
    return ["check", quick(d, '[aero]\nmap = "map.toml"\n')]


def _fifo_track(d: Path):
    os.mkfifo(d / "track.csv")
    return ["check", config(d, '[track]\npath = "track.csv"\n')]


def _big_aero(d: Path):
    _write(d, "map.toml", "description = \"" + "x" * (300 << 10) + "\"\n")
    return ["check", quick(d, '[aero]\nmap = "map.toml"\n')]


CASES = [
    Case("each file extends its parent twice, 30 deep", _diamond, 2,
         ("extends: more than 64 files merged into one configuration", "extend each file once")),
    Case("extends a chain 1200 files deep", _chain(1200), 2,
         ("c1168.toml: extends: a chain of more than 32 files",)),
    Case("a chain of 32 files is read", _chain(30), 0, ("ok: ", "on quickstart")),
    Case("two files extend each other", _cycle, 2, ("extends itself (cycle",)),
    Case("extends /dev/zero", _extends("/dev/zero"), 2,
         ("extends: '/dev/zero' is a character device, not a regular file", CAP)),
    Case("extends a FIFO", _fifo("p.toml", 'extends = "p.toml"\n'), 2,
         ("extends: 'p.toml' is a FIFO (named pipe), not a regular file", CAP)),
    Case("the configuration is a FIFO", _the_fifo, 2, ("run.toml: is a FIFO (named pipe), not a regular file",)),
    Case("the configuration is /dev/zero", lambda d: ["check", "/dev/zero"], 2,
         ("/dev/zero: is a character device, not a regular file",)),
    Case("extends a folder", _folder, 2, ("extends: 'sub' is a directory, not a regular file",)),
    Case("extends a link that points to itself", _loop, 2,
         ("extends: 'loop1.toml' cannot be read: Too many levels of symbolic links",)),
    Case("extends /etc/passwd", _extends("/etc/passwd"), 2,
         ("/etc/passwd: not valid TOML", "(at line 1, column", "named by extends in"), PASSWD),
    Case("extends /proc/self/environ", _extends("/proc/self/environ"), 2,
         ("extends: '/proc/self/environ' is a file of /proc", CAP), ENVIRON),
    Case("a binary file", _raw(b"\x7fELF\x02\x01\x01\x00secret\x00\xff\xfe"), 2,
         ("run.toml: is not a text file (it holds NUL bytes)",), ("ELF", "secret")),
    Case("not UTF-8", _raw(b'extends = "x"\nkey = "\xff\xfe secret"\n'), 2,
         ("run.toml: is not UTF-8 text (an invalid byte on line 2)",), ("secret",)),
    Case("a TOML error does not quote the key", _raw('[api_token]\ns3cr3t = 1\n[api_token]\n'), 2,
         ("not valid TOML: Cannot declare a key or table twice (at line 3, column",), ("api_token", "s3cr3t")),
    Case("a TOML error does not quote the character", _raw('password = "hunter2\x01"\n'), 2,
         ("not valid TOML: Illegal character (at line 1, column",), ("hunter2", "\\x01")),
    Case("arrays nested 100,000 deep", _raw("a = " + "[" * 100_000 + "]" * 100_000 + "\n"), 2,
         ("tables and arrays nested more than 32 deep",)),
    Case("inline tables nested 20,000 deep", _raw("a = " + "{b = " * 20_000 + "1" + "}" * 20_000 + "\n"), 2,
         ("tables and arrays nested more than 32 deep",)),
    Case("a key of 200,000 dotted parts", _raw("a" + ".b" * 200_000 + " = 1\n"), 2,
         ("or a key of more than 32 dotted parts",)),
    Case("a table header of 200,000 dotted parts", _raw("[a" + ".b" * 200_000 + "]\n"), 2,
         ("or a key of more than 32 dotted parts",)),
    Case("a configuration over 512 KiB", _over_cap, 2, ("run.toml: is 600 KiB, more than the 512 KiB allowed",)),
    Case("files merged over 1 MiB", _repeated_big, 2,
         ("run.toml: extends: the files merged into one configuration hold more than 1 MiB in all",)),
    Case("20,000 unknown keys (500 kB)", lambda d: ["check", _write(d, "run.toml", _big(500 << 10))], 2,
         ("vehicle.key_0000000: unknown key", "more problems (the first 100 are listed)")),
    Case("3,500 devices (280 kB)", _devices(3500), 2, ("3500 problems", "devices.w3499: drives aero-map element")),
    Case("aero map /etc/passwd", _aero("/etc/passwd"), 2, ("/etc/passwd: not valid TOML", "(at line 1"), PASSWD),
    Case("aero map /proc/self/environ", _aero("/proc/self/environ"), 2,
         ("aero.map: /proc/", "is a file of /proc", "aero.map names an aero map"), ENVIRON),
    Case("aero map /dev/zero", _aero("/dev/zero"), 2, ("aero.map: /dev/zero is a character device",)),
    Case("aero map a FIFO", _fifo_aero, 2, ("aero.map:", "is a FIFO (named pipe)",)),
    Case("aero map over 256 KiB", _big_aero, 2, ("aero.map:", "more than the 256 KiB allowed")),
    Case("aero map name with a NUL", _aero("map\\u0000.toml"), 2, ("aero.map:", "is not a file name")),
    Case("device map /etc/passwd", _device_map("/etc/passwd"), 2, ("/etc/passwd: not valid TOML",), PASSWD),
    Case("device map /proc/self/environ", _device_map("/proc/self/environ"), 2,
         ("devices.rear_wing.map:", "is a file of /proc"), ENVIRON),
    Case("device map /dev/zero", _device_map("/dev/zero"), 2,
         ("devices.rear_wing.map: /dev/zero is a character device",)),
    Case("track path /proc/self/environ", _track("/proc/self/environ"), 2,
         ("track.path:", "is a file of /proc"), ENVIRON),
    Case("track path /etc/passwd", _track("/etc/passwd"), 2, ("/etc/passwd",), PASSWD),
    Case("track path /dev/zero", _track("/dev/zero"), 2, ("track.path: /dev/zero is a character device",)),
    Case("track path a FIFO", _fifo_track, 2, ("track.path:", "is a FIFO (named pipe)")),
    Case("solver.max_iter 2^31", lambda d: ["check", quick(d, "[solver]\nmax_iter = 2147483648\n")], 2,
         ("solver.max_iter: must be at most 2147483647",)),
    Case("solver.max_iter negative", lambda d: ["check", quick(d, "[solver]\nmax_iter = -1\n")], 2,
         ("solver.max_iter: must be between 0 and 2147483647 (got -1)",)),
    Case("solver.blas_threads 2^40", lambda d: ["check", quick(d, "[solver]\nblas_threads = 1099511627776\n")], 2,
         ("solver.blas_threads: must be at most 2147483647",)),
]


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_config_file(tmp_path, case):
    run_case(case, tmp_path)


# --- the Python API: argument errors are ConfigErrors naming the argument or key ---------------

def _raises(call, *fragments):
    import aerokit

    with pytest.raises(aerokit.ConfigError) as exc:
        call()
    for frag in fragments:
        assert frag in str(exc.value), (frag, str(exc.value))
    return exc.value


@pytest.mark.parametrize("overrides, fragment", [
    ({"devices": []}, "devices: a device's value is set by its key path devices.NAME.key"),
    ({"devices.rear_wing": {"angle": 3.0}}, "devices.rear_wing: a device's value is set by its key path"),
    ({"vehicle.mass.value": 3.0}, "mass is a value"),
])
def test_load_config_override_of_no_single_value(overrides, fragment):
    import aerokit

    _raises(lambda: aerokit.load_config(QUICK, overrides), fragment)


def test_load_config_overrides_not_a_dict():
    import aerokit

    _raises(lambda: aerokit.load_config(QUICK, [("grid.step", 20.0)]), "overrides: must be a dict of key paths")


def test_load_config_of_a_dict_that_holds_itself_or_nests_deeply():
    import aerokit

    data: dict = {"extends": QUICK, "vehicle": {}}
    data["vehicle"]["again"] = data
    _raises(lambda: aerokit.load_config(data), "<dict>: tables and lists nested more than 32 deep")
    deep: dict = {"extends": QUICK}
    node = deep
    for _ in range(5000):
        node["x"] = node = {}
    _raises(lambda: aerokit.load_config(deep), "<dict>: tables and lists nested more than 32 deep")
    cyclic: list = []
    cyclic.append(cyclic)
    _raises(lambda: aerokit.load_config(QUICK, {"grid.step": cyclic}), "grid.step: tables and lists nested")


def test_load_config_of_deeply_nested_toml_text():
    import aerokit

    _raises(lambda: aerokit.load_config("a = " + "[" * 50_000 + "]" * 50_000), "<string>: tables and arrays nested")


@pytest.mark.parametrize("options, fragment", [
    ({"max_iter": -1}, "solve(): max_iter: must be between 0 and 2147483647 (got -1)"),
    ({"max_iter": 2**31}, "solve(): max_iter: must be at most 2147483647"),
    ({"max_iter": 2.5}, "solve(): max_iter: must be an integer (got 2.5)"),
    ({"max_iter": True}, "solve(): max_iter: must be an integer (got True)"),
    ({"max_wall_time": 0.0}, "solve(): max_wall_time: must be > 0"),
    ({"max_wall_time": math.nan}, "solve(): max_wall_time: must be finite"),
    ({"init": "x.h5"}, "solve(): init: x.h5 file not found"),
    ({"init": "/dev/zero"}, "solve(): init: /dev/zero is a character device"),
    ({"init": 5}, "solve(): init: must be a Result or the path of a result file (got 5)"),
])
def test_solve_argument_errors(options, fragment):
    import aerokit

    t0 = time.perf_counter()
    _raises(lambda: aerokit.solve(QUICK, **options), fragment)
    assert time.perf_counter() - t0 < 10  # refused before anything is built


def test_the_caps_leave_the_shipped_configurations_alone(session_plugins):
    from aerokit.core.config.load import load_config

    runs = [ROOT / "configs" / "quickstart.toml", *sorted((ROOT / "configs").glob("paper/c[0-9]*.toml")),
            *sorted((ROOT / "configs").glob("tracks3d/*.toml"))]
    for path in runs:
        assert load_config(path, session_plugins.registry).source == str(path)
    assert CAR.stat().st_size < 10_000


def test_solve_arguments_take_a_numpy_integer_and_a_result_path(tmp_path):
    import numpy as np

    from aerokit.session import _solve_arguments

    assert _solve_arguments(np.int64(5), None, None) == (5, None)
    assert _solve_arguments(None, 10.0, None) == (None, None)
    (tmp_path / "bad.h5").write_text("not a result")
    with pytest.raises(Exception) as exc:  # a file that is there is read as a result (and this one is not one)
        _solve_arguments(None, None, tmp_path / "bad.h5")
    assert type(exc.value).__name__ == "ResultFileError"
