"""What makes a folder a run folder, and the checks made before anything is written into one.

A fresh run refuses a folder that already holds a run's records (its config, command, revision,
untrained score, metrics, checkpoints or policy would be overwritten and no longer match each
other); a resume refuses a budget below the iterations its checkpoints already hold. Both
checks read file names only, so they run before anything compiles. While a process trains into
a run folder it holds `run.lock` there (pid, host, start time): a second process refuses the
folder naming the holder; a lock left by a dead process on this host is taken over.
"""

import contextlib
import datetime
import json
import os
import socket
import tempfile
from collections.abc import Iterator
from pathlib import Path

from multilift.envs.revision import REVISION_FILE
from multilift.export.numpy_policy import POLICY_DIR
from multilift.train.config import TrainConfig

# The run folder's files, named once here (the lowest layer that writes them; upper layers and
# the report import them: this module imports no JAX). The entry point writes the records up to
# UNTRAINED_EVAL_FILE (multilift.pipeline.training), the trainer the rest.
CONFIG_FILE = "config.yaml"  # the resolved config; a resume reads it back
COMMAND_FILE = "command.txt"  # one command line per launch
GIT_REVISION_FILE = "git_revision.txt"  # one code revision per launch
HARDWARE_FILE = "hardware.txt"  # each machine the run trained on
UNTRAINED_EVAL_FILE = "untrained_eval.json"  # held-out metrics of the initial policy
TRAIN_CONFIG_FILE = "train_config.json"  # the TrainConfig as trained
METRICS_FILE = "metrics.csv"  # one row per logged iteration
TB_DIR = "tb"  # the same scalars as TensorBoard events
SUMMARY_FILE = "summary.json"  # the last row, budget, wall time, held-out metrics
CHECKPOINT_DIR = "checkpoints"  # orbax checkpoints, one folder per iteration
LOCK_FILE = "run.lock"  # held while a process trains into the folder

# Everything the entry point and the trainer write into a run folder (Hydra's own `.hydra/` and
# log are not records of the run: a new folder already holds them when these checks run).
RECORD_FILES = (CONFIG_FILE, COMMAND_FILE, GIT_REVISION_FILE, HARDWARE_FILE, UNTRAINED_EVAL_FILE,
                TRAIN_CONFIG_FILE, METRICS_FILE, SUMMARY_FILE, CHECKPOINT_DIR, POLICY_DIR,
                REVISION_FILE)


class RunFolderError(ValueError):
    """A run folder cannot be used as asked (named in the message); nothing was written."""


def check_fresh(run_dir: Path) -> None:
    """Raise RunFolderError when run_dir already holds the records of a run."""
    run_dir = Path(run_dir)
    found = [name for name in RECORD_FILES if (run_dir / name).exists()]
    if found:
        raise RunFolderError(
            f"{run_dir} already holds a run ({', '.join(found)}); a fresh run would overwrite "
            f"its records. Continue it with resume={run_dir}, or choose a new hydra.run.dir")


def check_writable(folder: Path) -> None:
    """Create folder and write a file in it, or raise RunFolderError naming it (before the work
    whose results would go there starts)."""
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as err:
        raise RunFolderError(f"{folder} cannot be written ({type(err).__name__}: "
                             f"{err.strerror or err}); choose another output folder") from None


def checkpoint_iterations(run_dir: Path) -> list[int]:
    """Iterations of the checkpoint folders in run_dir/checkpoints, newest first."""
    folder = Path(run_dir) / CHECKPOINT_DIR
    return sorted((int(p.name) for p in folder.glob("*") if p.name.isdigit()), reverse=True)


def check_budget(run_dir: Path, cfg: TrainConfig) -> None:
    """Raise RunFolderError when a resume's budget ends before the newest checkpoint."""
    done = checkpoint_iterations(run_dir)
    if done and done[0] > cfg.num_iterations:
        raise RunFolderError(
            f"resume={run_dir}: train.total_env_steps={cfg.total_env_steps:,} "
            f"({cfg.num_iterations} iterations) is below what the run has done (iteration "
            f"{done[0]}, {done[0] * cfg.steps_per_iteration:,} env steps); give at least "
            f"train.total_env_steps={done[0] * cfg.steps_per_iteration}")


def _holder(path: Path) -> dict | None:
    """The lock file's {pid, host, started}, or None when it cannot be read."""
    try:
        holder = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return holder if isinstance(holder, dict) and {"pid", "host"} <= set(holder) else None


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's live process
        return True
    return True


@contextlib.contextmanager
def locked(run_dir: Path) -> Iterator[None]:
    """Hold run_dir/run.lock for the block; RunFolderError naming the holder when another live
    process (or one on another host, which cannot be checked) holds it."""
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    path, host = run_dir / LOCK_FILE, socket.gethostname()
    me = {"pid": os.getpid(), "host": host,
          "started": datetime.datetime.now().isoformat(timespec="seconds")}
    while True:
        try:
            fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
            break
        except FileExistsError:
            holder = _holder(path)
            if holder is not None and (holder["host"] != host or _alive(int(holder["pid"]))):
                raise RunFolderError(
                    f"{run_dir} is in use by pid {holder['pid']} on {holder['host']} since "
                    f"{holder.get('started', '?')} ({path}); wait for it to end, or delete "
                    "the lock file if that process is gone") from None
            print(f"[multilift] {path}: taking over a stale lock ("
                  + (f"pid {holder['pid']} on {host} is gone" if holder else "unreadable")
                  + ")", flush=True)
            path.unlink(missing_ok=True)
    with os.fdopen(fd, "w") as f:
        json.dump(me, f)
    try:
        yield
    finally:
        if _holder(path) == me:
            path.unlink()
