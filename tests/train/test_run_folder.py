"""The run folder's lock: a second process is refused naming the holder; a stale lock is
taken over; multilift.pipeline.training.train_run holds it."""

import json
import socket
import subprocess
import sys

import pytest

from multilift.pipeline.config import configure
from multilift.pipeline.training import train_run
from multilift.train.run_folder import LOCK_FILE, RunFolderError, locked
from tests.test_run import COMMAND, TINY, _compose


def _dead_pid() -> int:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def test_a_held_folder_is_refused_naming_the_holder(tmp_path):
    with locked(tmp_path):
        holder = json.loads((tmp_path / LOCK_FILE).read_text())
        with pytest.raises(RunFolderError, match=(
                rf"{tmp_path} is in use by pid {holder['pid']} on {socket.gethostname()} "
                rf"since {holder['started']}")):
            with locked(tmp_path):
                pass
    assert not (tmp_path / LOCK_FILE).exists()  # released
    with locked(tmp_path):  # and free again
        pass


def test_a_stale_lock_is_taken_over_and_another_hosts_is_not(tmp_path, capsys):
    lock = tmp_path / LOCK_FILE
    dead = _dead_pid()
    lock.write_text(json.dumps({"pid": dead, "host": socket.gethostname(), "started": "x"}))
    with locked(tmp_path):
        assert json.loads(lock.read_text())["pid"] != dead
    assert f"stale lock (pid {dead} on {socket.gethostname()} is gone)" in capsys.readouterr().out
    lock.write_text(json.dumps({"pid": dead, "host": "elsewhere", "started": "y"}))
    with pytest.raises(RunFolderError, match=f"in use by pid {dead} on elsewhere since y"):
        with locked(tmp_path):
            pass


def test_run_takes_the_lock_before_writing(tmp_path):
    configured = configure(_compose(TINY), tmp_path)
    with locked(tmp_path):
        with pytest.raises(RunFolderError, match="is in use by pid"):
            train_run(configured, COMMAND)
    assert sorted(p.name for p in tmp_path.iterdir()) == []  # nothing written
