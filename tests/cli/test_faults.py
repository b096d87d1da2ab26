"""A run killed or interrupted mid-solve never damages the result file already in place."""

import os
import signal
import subprocess
import sys
import time

import pytest

from aerokit import read_result
from aerokit.core.hdf5 import write_result
from tests.conftest import wings, write_config


def _start(cfg, out):
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    # -v: IPOPT prints its iteration table, which tells the test that the solve has started
    return subprocess.Popen([sys.executable, "-m", "aerokit", "run", str(cfg), "-o", str(out), "--overwrite", "-v"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env)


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


@pytest.mark.parametrize("sig, code", [(signal.SIGKILL, -signal.SIGKILL), (signal.SIGINT, 130)])
def test_interrupted_run_leaves_the_previous_result_intact(tmp_path, quick_result, sig, code):
    out = tmp_path / "out.h5"
    write_result(quick_result, out)
    before = out.read_bytes()
    cfg = write_config(tmp_path, '[track]\nname = "quickstart"\n[grid]\nstep = 5.0\n' + wings())
    proc = _start(cfg, out)
    _wait_for_solve(proc)
    proc.send_signal(sig)
    os.set_blocking(proc.stdout.fileno(), True)
    proc.communicate(timeout=120)  # drain the output so the child can never block on a full pipe
    assert proc.returncode == code
    assert out.read_bytes() == before  # untouched, and still a valid result
    assert read_result(out).laptime == pytest.approx(quick_result.laptime)
    leftovers = [p.name for p in tmp_path.iterdir() if p.name.endswith(".tmp")]
    assert sig == signal.SIGKILL or not leftovers
