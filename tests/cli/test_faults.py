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
    return subprocess.Popen([sys.executable, "-m", "aerokit", "run", str(cfg), "-o", str(out), "--overwrite"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)


def _wait_for_solve(proc, seconds=6.0):
    """Let the run get into its solve (build ~2 s; the 5 m quick start then solves for much longer)."""
    time.sleep(seconds)
    if proc.poll() is not None:
        pytest.fail("the run ended before it was interrupted: " + proc.stderr.read().decode(errors="replace")[-500:])


@pytest.mark.parametrize("sig, code", [(signal.SIGKILL, -signal.SIGKILL), (signal.SIGINT, 130)])
def test_interrupted_run_leaves_the_previous_result_intact(tmp_path, quick_result, sig, code):
    out = tmp_path / "out.h5"
    write_result(quick_result, out)
    before = out.read_bytes()
    cfg = write_config(tmp_path, '[track]\nname = "quickstart"\n[grid]\nstep = 5.0\n' + wings())
    proc = _start(cfg, out)
    _wait_for_solve(proc)
    proc.send_signal(sig)
    assert proc.wait(timeout=60) == code
    assert out.read_bytes() == before  # untouched, and still a valid result
    assert read_result(out).laptime == pytest.approx(quick_result.laptime)
    leftovers = [p.name for p in tmp_path.iterdir() if p.name.endswith(".tmp")]
    assert sig == signal.SIGKILL or not leftovers
