"""The one way aerokit writes files: exclusive temporary files that never follow a planted link,
stale temporaries of dead writers cleaned, output claims that refuse a second writer."""

import os
import subprocess
import sys

import h5py
import pytest

import aerokit
from aerokit.core.results import atomic
from aerokit.core.results.atomic import atomic_file, claim_output, remove_stale_temporaries, write_text
from aerokit.core.contract.errors import OutputError
from aerokit.core.results.hdf5 import write_result


def _victim(tmp_path):
    v = tmp_path / "victim.txt"
    v.write_text("precious\n")
    return v


def test_a_link_at_the_old_predictable_name_is_not_followed(tmp_path, quick_result):
    victim = _victim(tmp_path)
    (tmp_path / f".out.h5.{os.getpid()}.tmp").symlink_to(victim)  # what aerokit 0.x would have opened
    write_result(quick_result, tmp_path / "out.h5")
    assert victim.read_text() == "precious\n"
    assert not (tmp_path / "out.h5").is_symlink()
    assert aerokit.read_result(tmp_path / "out.h5").laptime == quick_result.laptime


def test_a_link_at_the_guessed_temporary_name_is_not_followed(tmp_path, monkeypatch):
    """Even a correctly guessed name is only ever created exclusively: the writer takes another."""
    victim = _victim(tmp_path)
    tokens = iter(["0" * 16, "1" * 16])
    monkeypatch.setattr(atomic.secrets, "token_hex", lambda n: next(tokens))
    guessed = tmp_path / f".r.txt.aerokit-{atomic._host()}-{os.getpid()}-{'0' * 16}.tmp"
    guessed.symlink_to(victim)
    write_text(tmp_path / "r.txt", "result\n")
    assert victim.read_text() == "precious\n" and (tmp_path / "r.txt").read_text() == "result\n"
    assert guessed.is_symlink()  # not ours: left alone


def test_hdf5_writes_through_the_descriptor_it_was_given(tmp_path, quick_result, monkeypatch):
    """A link swapped in for the temporary file before h5py starts is never written through, and
    the swap is found before anything is put in place."""
    victim = _victim(tmp_path)
    create = atomic._create_temporary

    def create_then_swap(path):
        fd, tmp = create(path)
        tmp.unlink()
        tmp.symlink_to(victim)  # an attacker with write access to the folder, between create and open
        return fd, tmp

    monkeypatch.setattr(atomic, "_create_temporary", create_then_swap)
    with pytest.raises(OutputError, match="was replaced while it was being written"):
        write_result(quick_result, tmp_path / "out.h5")
    assert victim.read_text() == "precious\n"
    assert not os.path.lexists(tmp_path / "out.h5")
    assert [p.name for p in tmp_path.iterdir()] == ["victim.txt"]


def test_no_clobber_is_checked_when_the_file_is_put_in_place(tmp_path):
    path = tmp_path / "r.txt"
    with pytest.raises(OutputError, match="already exists"):
        with atomic_file(path) as fh:
            fh.write(b"mine")
            path.write_text("someone else's")  # appeared while this one was being written
    assert path.read_text() == "someone else's"
    assert [p.name for p in tmp_path.iterdir()] == ["r.txt"]


def test_a_failed_write_leaves_nothing(tmp_path):
    with pytest.raises(RuntimeError):
        with atomic_file(tmp_path / "r.txt") as fh:
            fh.write(b"half")
            raise RuntimeError("boom")
    assert list(tmp_path.iterdir()) == []


def _dead_pid() -> int:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def test_stale_temporaries_of_dead_writers_are_removed_and_nothing_else(tmp_path):
    host, dead = atomic._host(), _dead_pid()
    stale = tmp_path / f".a.h5.aerokit-{host}-{dead}-{'a' * 16}.tmp"
    stale.write_bytes(b"half a file")
    keep = {
        "alive": tmp_path / f".b.h5.aerokit-{host}-{os.getppid()}-{'b' * 16}.tmp",
        "other host": tmp_path / f".c.h5.aerokit-{host}x-{dead}-{'c' * 16}.tmp",
        "not our name": tmp_path / f".d.h5.{dead}.tmp",
        "user file": tmp_path / "notes.tmp",
    }
    for p in keep.values():
        p.write_bytes(b"x")
    link = tmp_path / f".e.h5.aerokit-{host}-{dead}-{'e' * 16}.tmp"
    link.symlink_to(tmp_path / "notes.tmp")
    write_text(tmp_path / "a.h5", "new")  # any write into the folder cleans it
    assert not stale.exists()
    assert all(p.exists() for p in keep.values()), keep
    assert link.is_symlink()
    assert remove_stale_temporaries(tmp_path) == []


def test_a_killed_writer_leaves_a_temporary_that_the_next_write_removes(tmp_path, quick_result):
    out = tmp_path / "out.h5"
    script = ("import os, signal, sys\n"
              "from aerokit import read_result\n"
              "from aerokit.core.results import hdf5_write as hdf5\n"
              "res = read_result(sys.argv[1])\n"
              "write = hdf5._write\n"
              "def killed(f, r):\n"
              "    write(f, r)\n"
              "    f.flush()\n"
              "    os.kill(os.getpid(), signal.SIGKILL)\n"
              "hdf5._write = killed\n"
              "hdf5.write_result(res, sys.argv[2])\n")
    src = write_result(quick_result, tmp_path / "src.h5")
    proc = subprocess.run([sys.executable, "-c", script, str(src), str(out)])
    assert proc.returncode == -9
    left = [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]
    assert len(left) == 1 and left[0].name.startswith(".out.h5.aerokit-")
    write_result(quick_result, tmp_path / "next.h5")
    assert not left[0].exists() and not out.exists()


def test_a_claimed_output_is_refused_to_a_second_claim(tmp_path):
    path = tmp_path / "sub" / "out.h5"
    with claim_output(path) as claimed:
        assert claimed == path and path.parent.is_dir()
        with pytest.raises(OutputError, match="being written by another aerokit process"):
            with claim_output(path, overwrite=True):
                pass
        write_text(path, "done")  # the holder writes as usual
    assert [p.name for p in path.parent.iterdir()] == ["out.h5"]  # the lock file is gone
    with pytest.raises(OutputError, match="already exists"):
        with claim_output(path):
            pass
    with claim_output(path, overwrite=True):
        pass


def test_a_claim_held_by_another_process_is_refused(tmp_path):
    path = tmp_path / "out.h5"
    holder = subprocess.Popen([sys.executable, "-c",
                               "import sys, time\nfrom aerokit.core.results.atomic import claim_output\n"
                               "with claim_output(sys.argv[1]):\n    print('held', flush=True)\n    time.sleep(60)\n",
                               str(path)], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        with pytest.raises(OutputError, match="being written by another aerokit process"):
            with claim_output(path, overwrite=True):
                pass
    finally:
        holder.kill()
        holder.wait()
    with claim_output(path, overwrite=True):  # a killed holder's lock is released with it
        pass


def test_a_lock_file_planted_as_a_link_is_refused(tmp_path):
    victim = _victim(tmp_path)
    (tmp_path / ".out.h5.aerokit-lock").symlink_to(victim)
    with pytest.raises(OutputError, match="symbolic link"):
        with claim_output(tmp_path / "out.h5"):
            pass
    assert victim.read_text() == "precious\n"


def test_files_keep_the_usual_permissions(tmp_path, quick_result):
    old = os.umask(0o022)
    try:
        path = write_result(quick_result, tmp_path / "r.h5")
    finally:
        os.umask(old)
    assert oct(path.stat().st_mode & 0o777) == oct(0o644)
    with h5py.File(path, "r") as f:
        assert f.attrs["encoding-type"] == "aerokit-result"
