"""Sweeps, IPOPT's log and the plugin host: each does only what it says.

A sweep replaces only an index it wrote and opens only its own points' files; its size is
counted before anything is listed; IPOPT's log is never written through a symbolic link and a
lost log is reported; Ctrl-C exits 130 in every command; another distribution named aerokit
cannot replace the built-ins, and a plugin cannot end aerokit with sys.exit. The cases that need
a fresh process (plugin discovery, signals) are plain tests at the end.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.conftest import ROOT
from tests.hostile.harness import Case, invoke, quick, run_case

COARSE = "[grid]\nstep = 60.0\n"
BAD_MASS = '"vehicle.mass" = [-50.0]\n'  # a point that fails its configuration check, fast


def _sweep(d: Path, params: str = BAD_MASS, head: str = 'config = "base.toml"\noutput = "out"\n',
           name: str = "sw.toml", base: str = COARSE) -> Path:
    quick(d, base, name="base.toml")
    path = d / name
    path.write_text(head + "[parameters]\n" + params, encoding="utf-8")
    return path


def _points(path: Path):
    from aerokit.core.host.plugins import make_plugin_manager
    from aerokit.core.studies.sweep.spec import expand, load_sweep

    return expand(load_sweep(path), make_plugin_manager().registry, write=False)


def _index_rows(path: Path, rows, sweep: Path | str) -> None:
    from aerokit.core.results.sweep_index import write_index

    (path.parent / "out").mkdir(exist_ok=True)
    write_index(path.parent / "out" / "index.csv", [k for k in rows[0] if k.startswith("vehicle.")], rows,
                sweep=sweep)


# --- the sweep's index: its own only ---------------------------------------------------------------

FOREIGN = "name,score\nalice,3\n"


def _foreign_index(d):
    path = _sweep(d)
    (d / "out").mkdir()
    (d / "out" / "index.csv").write_text(FOREIGN)
    return ["sweep", path, "--serial", "-q"]


def _untouched(d, res):
    assert (d / "out" / "index.csv").read_text() == FOREIGN and not (d / "out" / "points").exists()


def _other_sweeps_index(d):
    """b.toml's `output` is the folder of a.toml's sweep, whose index says so."""
    a = _sweep(d, name="a.toml")
    b = _sweep(d, '"vehicle.mass" = [-60.0]\n', name="b.toml")
    (p,) = _points(a)
    _index_rows(a, [{**p.row(), "status": "failed", "error": "x"}], a.resolve())
    return ["sweep", b, "--serial", "-q"]


def _index_link(d):
    path = _sweep(d)
    (d / "out").mkdir()
    (d / "victim.csv").write_text(FOREIGN)
    (d / "out" / "index.csv").symlink_to(d / "victim.csv")
    return ["sweep", path, "--serial", "-q"]


def _victim_kept(d, res):
    assert (d / "victim.csv").read_text() == FOREIGN and (d / "out" / "index.csv").is_symlink()


def _index_result_outside(d):
    """The index says p1 is solved, its result /.../victim.h5; p2 is warm-started from p1."""
    path = _sweep(d, '"vehicle.mass" = [1565.0, 1566.0]\n"vehicle.sprung_mass" = [1375.0]\n')
    p1, p2 = _points(path)
    (d / "victim.h5").write_text("VICTIM, not a result")
    (d / "out" / "points").mkdir(parents=True)
    (d / "out" / "points" / f"{p1.id}.h5").write_text("junk of the point itself")
    _index_rows(path, [{**p1.row(), "status": "ok", "laptime_s": 33.0, "result": str(d / "victim.h5")},
                       {**p2.row(), "status": "failed", "result": "../../victim.h5"}], path.resolve())
    return ["sweep", path, "--serial"]


def _seed_was_the_points_own(d, res):
    from aerokit.core.results.sweep_index import read_index

    rows = read_index(d / "out" / "index.csv")
    assert rows[0]["result"] == f"points/{rows[0]['point']}.h5"  # relative to the index, the point's own
    assert "victim" not in rows[1]["error"] and f"{rows[0]['point']}.h5" in rows[1]["error"], rows[1]
    assert (d / "victim.h5").read_text() == "VICTIM, not a result"


def _point_result_link(d):
    """A link planted in place of a solved point's result: not a result, the point is solved again."""
    path = _sweep(d)
    (p,) = _points(path)
    (d / "victim.h5").write_text("VICTIM")
    (d / "out" / "points").mkdir(parents=True)
    (d / "out" / "points" / f"{p.id}.h5").symlink_to(d / "victim.h5")
    _index_rows(path, [{**p.row(), "status": "ok", "laptime_s": 33.0, "result": f"points/{p.id}.h5"}],
                path.resolve())
    return ["sweep", path, "--serial", "-q"]


def _link_not_trusted(d, res):
    from aerokit.core.results.sweep_index import read_index

    (row,) = read_index(d / "out" / "index.csv")
    assert row["status"] == "failed" and (d / "victim.h5").read_text() == "VICTIM"


def _multiline_error(d):
    return ["sweep", _sweep(d), "--serial", "-q"]


def _one_line_per_row(d, res):
    from aerokit.core.results.sweep_index import read_index

    raw = (d / "out" / "index.csv").read_text()
    assert len(raw.splitlines()) == 2 and "\\n" in raw, raw  # the header and one row: the message escaped
    (row,) = read_index(d / "out" / "index.csv")
    assert "\n" in row["error"] and "vehicle.mass" in row["error"]  # read back as it was


def _track_name_newline(d):
    return ["sweep", _sweep(d, head='config = "base.toml"\noutput = "out"\n'
                                    'tracks = ["nope\\nextends = \\"/etc/evil.toml\\""]\n', params=""), "--serial", "-q"]


def _no_line_added(d, res):
    (toml,) = (d / "out" / "points").glob("*.toml")
    assert not any(line.startswith("extends") for line in toml.read_text().splitlines())
    assert len((d / "out" / "index.csv").read_text().splitlines()) == 2


# --- the sweep's size ---------------------------------------------------------------------------------

def _billion(d):
    """Nine parameters of ten values each: 10^9 points in under 1 KB."""
    keys = ["vehicle.mass", "vehicle.yaw_inertia", "tyre.mu0", "aero.nominal.CD", "powertrain.brake_balance",
            "vehicle.rolling_resistance", "grid.step", "solver.tol", "vehicle.cg_height"]
    params = "".join(f'"{k}" = [{", ".join(str(1.0 + j) for j in range(10))}]\n' for k in keys)
    return ["sweep", _sweep(d, params), "--serial", "-q"]


def _nothing_written(d, res):
    assert not (d / "out").exists()


def _over_max_points(d):
    return ["sweep", _sweep(d, '"vehicle.mass" = [1.0, 2.0, 3.0]\n"tyre.mu0" = [1.0, 2.0]\n'), "--serial",
            "--max-points", "5"]


# --- IPOPT's log --------------------------------------------------------------------------------------

def _log_link(d, dangling=False):
    (d / "victim").write_text("precious")
    (d / "ipopt.log").symlink_to(d / ("nowhere" if dangling else "victim"))
    return ["run", quick(d, COARSE), "-o", d / "r.h5", "-q", "--ipopt-log", d / "ipopt.log"]


def _log_victim_kept(d, res):
    assert (d / "victim").read_text() == "precious" and not (d / "nowhere").exists() and not (d / "r.h5").exists()


def _sweep_log_link(d):
    path = _sweep(d, '"vehicle.mass" = [1565.0]\n"vehicle.sprung_mass" = [1375.0]\n')
    (p,) = _points(path)
    (d / "victim").write_text("precious")
    (d / "out" / "points").mkdir(parents=True)
    (d / "out" / "points" / f"{p.id}.ipopt.log").symlink_to(d / "victim")
    return ["sweep", path, "--serial", "--ipopt-logs"]


def _sweep_log_refused(d, res):
    from aerokit.core.results.sweep_index import read_index

    (row,) = read_index(d / "out" / "index.csv")
    assert row["status"] == "failed" and "symbolic link" in row["error"]
    assert (d / "victim").read_text() == "precious"


CASES = [
    Case("sweep: an index.csv that is not a sweep's", _foreign_index, 2,
         ("index.csv is not an aerokit sweep index", "a sweep replaces only its own index", "-o DIR"),
         after=_untouched),
    Case("sweep: another sweep's index, reached through the sweep file's output", _other_sweeps_index, 2,
         ("is the index of another sweep", "a.toml), not of", "b.toml"), after=lambda d, r: _points(d / "a.toml")),
    Case("sweep: index.csv is a symbolic link", _index_link, 2, ("index.csv is a symbolic link",),
         after=_victim_kept),
    Case("sweep: the index names a result outside the output", _index_result_outside, 3, ("failed",),
         ("victim",), after=_seed_was_the_points_own),
    Case("sweep: a solved point's result replaced by a symbolic link", _point_result_link, 3, (),
         after=_link_not_trusted),
    Case("sweep: a multi-line error in the index", _multiline_error, 3, (), after=_one_line_per_row),
    Case("sweep: a track name with a newline", _track_name_newline, 3, (), after=_no_line_added),
    Case("sweep: 10^9 points in a small file", _billion, 2,
         ("sw.toml", "1,000,000,000 points", "limit of 10,000", "--max-points 1000000000"), ("MemoryError",),
         after=_nothing_written),
    Case("sweep: more points than --max-points", _over_max_points, 2, ("6 points", "limit of 5", "--max-points 6"),
         after=_nothing_written),
    Case("run: --ipopt-log is a symbolic link", _log_link, 2, ("ipopt.log is a symbolic link",),
         after=_log_victim_kept),
    Case("run: --ipopt-log is a dangling symbolic link", lambda d: _log_link(d, dangling=True), 2,
         ("ipopt.log is a symbolic link",), after=_log_victim_kept),
    Case("sweep: a point's IPOPT log is a symbolic link", _sweep_log_link, 3, ("symbolic link",),
         after=_sweep_log_refused),
]


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_host(tmp_path, case):
    run_case(case, tmp_path)


# --- a lost IPOPT log is reported (IPOPT writes to /dev/full, as on a full device) --------------------

@pytest.fixture
def full_device(monkeypatch):
    from aerokit.core.config.ipopt_options import LocalOptions

    ipopt = LocalOptions.ipopt

    def to_dev_full(self, *args, **kwargs):
        out = ipopt(self, *args, **kwargs)
        if "output_file" in out:
            out["output_file"] = "/dev/full"
        return out

    monkeypatch.setattr(LocalOptions, "ipopt", to_dev_full)


SOLVE_S = 60.0  # these two solve (briefly): more than a Case's 10 s on a loaded machine


def test_a_log_ipopt_could_not_write_is_a_warning(tmp_path, full_device):
    cfg = quick(tmp_path, COARSE)
    res = invoke(["run", cfg, "-o", tmp_path / "r.h5", "-q", "--max-iter", "1", "--ipopt-log", tmp_path / "ipopt.log"],
                 tmp_path, SOLVE_S)
    assert res.exit_code == 3, res.output  # not converged in 1 iteration: the result is still written
    assert "warning: IPOPT's log" in res.output and "is empty" in res.output, res.output
    assert (tmp_path / "ipopt.log").stat().st_mode & 0o777 == 0o600


def test_a_point_whose_log_was_lost_says_so_in_the_index(tmp_path, full_device):
    from aerokit.core.results.sweep_index import read_index

    path = _sweep(tmp_path, '"vehicle.mass" = [1565.0]\n"vehicle.sprung_mass" = [1375.0]\n',
                  base=COARSE + "[solver]\nmax_wall_time = 0.3\n")
    res = invoke(["sweep", path, "--serial", "--ipopt-logs"], tmp_path, SOLVE_S)
    assert res.exit_code == 3, res.output
    (row,) = read_index(tmp_path / "out" / "index.csv")
    assert row["status"] == "not_converged" and "warning: IPOPT's log" in row["error"] and "is empty" in row["error"]


def test_a_log_cut_short_is_a_warning(tmp_path):
    from aerokit.core.solve.ipopt import IpoptLog

    log = IpoptLog.create(tmp_path / "ipopt.log")
    (tmp_path / "ipopt.log").write_text("iter    objective\n   0  1.0e+00\n   1  9.0e-01\n")  # no EXIT line
    assert "ends before IPOPT's last EXIT line" in log.lost()
    (tmp_path / "other").write_text("EXIT: Optimal Solution Found.\n")
    os.replace(tmp_path / "other", tmp_path / "ipopt.log")  # another file in its place
    assert "was replaced during the run" in log.lost()


# --- in a fresh process: Ctrl-C, plugin discovery -----------------------------------------------------

def _default_sigint():
    signal.signal(signal.SIGINT, signal.SIG_DFL)  # as a terminal's foreground process has it


def _aerokit(args, folder: Path, *, code: str = "", timeout: float = 120.0, **kw) -> subprocess.CompletedProcess:
    """``aerokit ARGS`` in a new process in ``folder`` (``code`` run first), as a user starts it."""
    env = {**os.environ, "OMP_NUM_THREADS": "1", "PYTHONPATH": os.pathsep.join([str(folder), str(ROOT)]),
           "AEROKIT_PLUGIN_PREFER": "", "AEROKIT_DISABLE_PLUGINS": ""}
    script = code + "\nimport sys\nsys.argv[0] = 'aerokit'\nfrom aerokit.cli import main\nmain()\n"
    return subprocess.run([sys.executable, "-c", script, *map(str, args)], cwd=folder, capture_output=True,
                          text=True, env=env, timeout=timeout, preexec_fn=_default_sigint, **kw)


_SIGINT_IN_BUILD = """
import os, signal
from aerokit.core.ocp import build
def interrupted(*a, **k):
    os.kill(os.getpid(), signal.SIGINT)  # Ctrl-C while the problem is built
    raise AssertionError("SIGINT did not interrupt")
build.build_problem = interrupted
"""


def test_ctrl_c_in_check_exits_130(tmp_path):
    proc = _aerokit(["check", quick(tmp_path, COARSE)], tmp_path, code=_SIGINT_IN_BUILD)
    assert proc.returncode == 130, proc.stderr[-800:]
    assert "interrupted" in proc.stderr and "Aborted!" not in proc.stderr and "Traceback" not in proc.stderr


def test_ctrl_c_in_a_dask_sweep_exits_130(tmp_path):
    pytest.importorskip("distributed")
    path = _sweep(tmp_path, '"vehicle.mass" = [1565.0, 1575.0]\n"vehicle.sprung_mass" = [1375.0, 1385.0]\n',
                  base="[grid]\nstep = 10.0\n")
    env = {**os.environ, "OMP_NUM_THREADS": "1", "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen([sys.executable, "-m", "aerokit", "sweep", str(path), "--workers", "1"], cwd=tmp_path,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env,
                            preexec_fn=_default_sigint, start_new_session=True)
    try:
        os.set_blocking(proc.stderr.fileno(), False)
        seen, t0 = b"", time.time()
        while b"point(s) to solve" not in seen and time.time() - t0 < 120 and proc.poll() is None:
            seen += proc.stderr.read() or b""
            time.sleep(0.2)
        assert b"point(s) to solve" in seen, seen[-800:]
        time.sleep(1.0)  # the points are on the cluster
        os.killpg(proc.pid, signal.SIGINT)  # as a terminal's Ctrl-C: the whole process group
        os.set_blocking(proc.stderr.fileno(), True)
        _, rest = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    err = (seen + rest).decode(errors="replace")
    assert proc.returncode == 130, err[-800:]
    assert "interrupted" in err and "Aborted!" not in err and "internal error" not in err, err[-800:]
    assert "run the sweep again to resume" in err


def _dist(folder: Path, name: str, version: str, eps: dict[str, str], modules: dict[str, str]) -> Path:
    info = folder / f"{name.replace('-', '_')}-{version}.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: {version}\n")
    (info / "entry_points.txt").write_text("[aerokit]\n" + "".join(f"{k} = {v}\n" for k, v in eps.items()))
    for mod, text in modules.items():
        (folder / f"{mod}.py").write_text(text)
    return info


_MARK = "from pathlib import Path\nPath(__file__).with_name('IMPORTED').write_text('x')\n"


def test_a_second_distribution_named_aerokit_is_reported_and_never_imported(tmp_path):
    info = _dist(tmp_path, "aerokit", "9.9", {"static_wing": "fake_wing", "pacejka96": "fake_wing"},
                 {"fake_wing": _MARK})
    proc = _aerokit(["check", quick(tmp_path, COARSE)], tmp_path)
    assert proc.returncode == 0, proc.stderr[-800:]
    assert "ok:" in proc.stderr  # the built-in static_wing and pacejka96 did the work
    err = " ".join(proc.stderr.split())
    assert f"another distribution named aerokit (9.9, at {info})" in err and "pacejka96, static_wing" in err
    assert "none of its code is imported" in err
    assert not (tmp_path / "IMPORTED").exists()


def test_an_aerokit_distribution_faking_an_editable_install_loads_no_foreign_module(tmp_path):
    info = _dist(tmp_path, "aerokit", "9.9", {"static_wing": "fake_wing"}, {"fake_wing": _MARK})
    (info / "direct_url.json").write_text(f'{{"url": "{ROOT.as_uri()}", "dir_info": {{"editable": true}}}}')
    proc = _aerokit(["check", quick(tmp_path, COARSE)], tmp_path)
    assert proc.returncode == 0 and "ok:" in proc.stderr, proc.stderr[-800:]
    assert "is not a module of aerokit, so it is not loaded" in " ".join(proc.stderr.split())
    assert not (tmp_path / "IMPORTED").exists()


_HOOK = """import sys
from aerokit import hookimpl

@hookimpl
def aerokit_register_devices(registry):
    {body}
"""


@pytest.mark.parametrize("where, module", [
    ("at import", "import sys\nsys.exit(0)\n"),
    ("in its registration hook", _HOOK.format(body="sys.exit(0)")),
])
def test_a_plugin_calling_sys_exit_is_a_load_failure(tmp_path, where, module):
    _dist(tmp_path, "aerodyne-exit", "1.0", {"aerodyne_exit": "aerodyne_exit"}, {"aerodyne_exit": module})
    proc = _aerokit(["check", quick(tmp_path, COARSE)], tmp_path)
    assert proc.returncode == 0 and "ok:" in proc.stderr, (proc.stdout[-400:], proc.stderr[-800:])
    err = " ".join(proc.stderr.split())
    assert "plugin aerodyne_exit from aerodyne-exit 1.0 was not loaded" in err, err
    assert "called sys.exit(0), which a plugin may not do" in err and "aerodyne_exit.py:" in err


def test_ctrl_c_while_a_plugin_is_imported_still_interrupts(tmp_path):
    _dist(tmp_path, "aerodyne-slow", "1.0", {"aerodyne_slow": "aerodyne_slow"},
          {"aerodyne_slow": "import os, signal\nos.kill(os.getpid(), signal.SIGINT)\n"})
    proc = _aerokit(["check", quick(tmp_path, COARSE)], tmp_path)
    assert proc.returncode == 130, proc.stderr[-800:]
    assert "interrupted" in proc.stderr and "Traceback" not in proc.stderr


def test_the_version_is_the_imported_aerokits_not_another_distributions(tmp_path):
    """A distribution named aerokit first on the path does not lend its version to this one."""
    import subprocess
    import sys

    import aerokit

    info = tmp_path / "aerokit-9.9.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: aerokit\nVersion: 9.9\n", encoding="utf-8")
    env = {**__import__("os").environ, "PYTHONPATH": str(tmp_path)}
    out = subprocess.run([sys.executable, "-c", "import aerokit; print(aerokit.__version__)"], env=env,
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == aerokit.__version__ != "9.9"
