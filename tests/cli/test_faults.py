"""A run killed, interrupted or terminated mid-solve or mid-write never damages the result file
already in place and leaves nothing half-written; Ctrl-C exits 130, SIGTERM 143, with a message."""

import os
import signal
import subprocess
import sys
import time

import pytest

from aerokit import read_result
from aerokit.core.results.hdf5 import write_result
from tests.conftest import wings, write_config


def _default_sigint():
    """Run the child with SIGINT at its default action, as a terminal's foreground process has it: a
    test runner started in the background of a non-interactive shell (`cmd &`) passes SIGINT on
    ignored, and a process that inherits an ignored SIGINT rightly keeps ignoring it."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start(cfg, out):
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    # -v: IPOPT prints its iteration table, which tells the test that the solve has started
    return subprocess.Popen([sys.executable, "-m", "aerokit", "run", str(cfg), "-o", str(out), "--overwrite", "-v"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env, preexec_fn=_default_sigint)


def _wait_for_solve(proc, seconds=180.0):
    """Wait until IPOPT has done a few iterations (its table on stdout), however loaded the machine."""
    os.set_blocking(proc.stdout.fileno(), False)
    buf = b""
    t0 = time.time()
    while time.time() - t0 < seconds:
        buf += proc.stdout.read() or b""
        lines = [ln for ln in buf.decode(errors="replace").splitlines() if ln.strip()[:3].strip().isdigit()]
        if "iter" in buf.decode(errors="replace") and len(lines) >= 3:
            return
        if proc.poll() is not None:
            pytest.fail("the run ended before it was interrupted: " + buf.decode(errors="replace")[-500:])
        time.sleep(0.2)
    pytest.fail("no IPOPT iterations within three minutes")


@pytest.mark.parametrize("sig, code, says", [(signal.SIGKILL, -signal.SIGKILL, None),
                                             (signal.SIGINT, 130, "interrupted: stopped by the user during"),
                                             (signal.SIGTERM, 143, "terminated: stopped by SIGTERM during")])
def test_interrupted_run_leaves_the_previous_result_intact(tmp_path, quick_result, sig, code, says):
    out = tmp_path / "out.h5"
    write_result(quick_result, out)
    before = out.read_bytes()
    cfg = write_config(tmp_path, '[track]\nname = "quickstart"\n[grid]\nstep = 5.0\n' + wings())
    proc = _start(cfg, out)
    _wait_for_solve(proc)
    proc.send_signal(sig)
    os.set_blocking(proc.stdout.fileno(), True)
    rest = proc.communicate(timeout=120)[0].decode(errors="replace")  # drain: the child never blocks on a pipe
    assert proc.returncode == code
    assert says is None or (says in rest and "no result was written" in rest), rest[-500:]
    assert out.read_bytes() == before  # untouched, and still a valid result
    assert read_result(out).laptime == pytest.approx(quick_result.laptime)
    leftovers = [p.name for p in tmp_path.iterdir() if p.name.endswith(".tmp")]
    assert sig == signal.SIGKILL or not leftovers


_KILL_IN_WRITE = """
import os, signal, sys
from aerokit.core.results import hdf5_write as hdf5
write = hdf5._write
def stopped(f, r):  # the signal arrives when the data is in, before the file is closed and renamed
    write(f, r)
    os.kill(os.getpid(), signal.{sig})
hdf5._write = stopped
sys.argv[0] = "aerokit"
from aerokit.cli import main
main()
"""


@pytest.mark.parametrize("sig, code, says", [("SIGTERM", 143, "terminated: SIGTERM received"),
                                             ("SIGINT", 130, "interrupted")])
def test_a_signal_during_the_write_leaves_the_previous_result_and_no_temporary(tmp_path, quick_result, sig,
                                                                                code, says):
    out = tmp_path / "out.h5"
    write_result(quick_result, out)
    before = out.read_bytes()
    cfg = write_config(tmp_path, '[track]\nname = "quickstart"\n[grid]\nstep = 20.0\n' + wings())
    proc = subprocess.run([sys.executable, "-c", _KILL_IN_WRITE.format(sig=sig), "run", str(cfg), "-o", str(out),
                           "--overwrite", "-q"], capture_output=True, text=True, timeout=300,
                          env={**os.environ, "OMP_NUM_THREADS": "1"}, preexec_fn=_default_sigint)
    assert proc.returncode == code, proc.stderr[-500:]
    assert says in proc.stderr and "no result was written" in proc.stderr
    assert out.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.h5", "run.toml"]  # no temporary, no lock file


def test_sigterm_or_ctrl_c_in_other_commands_says_so(tmp_path, monkeypatch, capsys):
    """study, convergence and sweep stop with 143 or 130 and a message, not an internal error."""
    from aerokit import cli as cli_module
    from aerokit.core.studies import study
    from aerokit.core.contract.errors import Interrupted

    def terminated(*a, **k):
        raise Interrupted("stopped by SIGTERM during solve after 3 iterations", signal.SIGTERM)

    monkeypatch.setattr(study, "run", terminated)
    cfg = write_config(tmp_path, '[track]\nname = "quickstart"\n[grid]\nstep = 20.0\n' + wings())
    monkeypatch.setattr(sys, "argv", ["aerokit", "study", str(cfg), "-o", str(tmp_path / "out"), "-q"])
    previous = signal.getsignal(signal.SIGTERM)
    try:
        with pytest.raises(SystemExit) as exit_:
            cli_module.main()
    finally:
        signal.signal(signal.SIGTERM, previous)
    assert exit_.value.code == 143
    err = capsys.readouterr().err
    assert "terminated: stopped by SIGTERM during solve" in err and "internal error" not in err
    assert list((tmp_path / "out").iterdir()) == []


def test_a_serial_sweep_stops_at_an_interrupted_point(tmp_path, monkeypatch):
    """A point records an error and the sweep carries on; an interruption stops the sweep."""
    from aerokit.core.contract.errors import Interrupted
    from aerokit.core.studies.sweep import runner
    from aerokit.core.studies.sweep.runner import solve_point

    def interrupted(*a, **k):
        raise Interrupted("stopped by the user during solve after 3 iterations")

    monkeypatch.setattr(runner, "run", interrupted)
    cfg = write_config(tmp_path, '[track]\nname = "quickstart"\n' + wings())
    with pytest.raises(Interrupted):
        solve_point({"id": "p1", "toml": str(cfg), "result": str(tmp_path / "p1.h5")})
