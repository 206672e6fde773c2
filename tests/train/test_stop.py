"""The graceful stop: the first SIGINT finishes the iteration and checkpoints it, the run
resumes from there; a second SIGINT interrupts at once; an ignored SIGINT stays ignored."""

import gc
import os
import signal
import threading

import pytest

from multilift.train.checkpoint import Checkpointer
from multilift.train.runner import train
from multilift.train.seeds import train_seeds
from multilift.train.stop import StopRequest
from tests.train.conftest import tiny
from tests.train.test_seeds import _assert_rows_close, _rows


@pytest.fixture(autouse=True)
def _default_sigint():
    """Python's own SIGINT handler, as in a foreground command: a test run started in the
    background of a non-interactive shell inherits an ignored SIGINT, which StopRequest
    rightly leaves ignored."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def _interrupt():
    os.kill(os.getpid(), signal.SIGINT)


def test_first_sigint_is_a_request_and_the_second_interrupts():
    gc.disable()  # else the second one's KeyboardInterrupt may land in (and die with) a GC hook
    try:
        with StopRequest() as stop:
            _interrupt()
            assert stop.requested
            with pytest.raises(KeyboardInterrupt):
                _interrupt()
    finally:
        gc.enable()
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    with pytest.raises(KeyboardInterrupt, match="after iteration 7"):
        StopRequest.stopped_after(7)


def test_an_ignored_sigint_and_other_threads_are_left_alone():
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        with StopRequest() as stop:
            _interrupt()  # ignored, as before
        assert not stop.requested and signal.getsignal(signal.SIGINT) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGINT, previous)
    seen = []
    def in_thread():
        with StopRequest() as stop:
            seen.append(signal.getsignal(signal.SIGINT) is signal.default_int_handler)
        seen.append(stop.requested)
    worker = threading.Thread(target=in_thread)
    worker.start()
    worker.join()
    assert seen == [True, False]


def test_a_stopped_run_checkpoints_its_iteration_and_resumes_from_it(tmp_path, toy_env):
    """SIGINT during iteration 1 of 3, no periodic checkpoint due: the run raises
    KeyboardInterrupt with a checkpoint at 1 and resumes to the uninterrupted run's rows."""
    cfg = tiny(total_env_steps=3 * tiny().steps_per_iteration, checkpoint_every=100)
    run = tmp_path / "run"
    def stop_at_first(row):
        if row["charts/iteration"] == 1:
            _interrupt()
    with pytest.raises(KeyboardInterrupt, match="after iteration 1"):
        train(toy_env, cfg, run, progress=False, on_log=stop_at_first)
    assert Checkpointer(run / "checkpoints").latest() == 1
    assert len(_rows(run / "metrics.csv")) == 1
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    train(toy_env, cfg, run, resume=True, progress=False)
    train(toy_env, cfg, tmp_path / "alone", progress=False)
    _assert_rows_close(_rows(run / "metrics.csv"), _rows(tmp_path / "alone" / "metrics.csv"))


def test_stopped_seeds_all_checkpoint_the_same_iteration(tmp_path, toy_env):
    """A stop requested during the seeds' periodic evaluation checkpoints every seed at that
    iteration (a mix would refuse to resume) and the set resumes from it."""
    cfg = [tiny(seed=s, total_env_steps=3 * tiny().steps_per_iteration, checkpoint_every=100)
           for s in (0, 1)]
    dirs = [tmp_path / f"seed={s}" for s in (0, 1)]
    def scores(policies):
        _interrupt()
        return [{"eval/return": 0.0} for _ in policies]
    with pytest.raises(KeyboardInterrupt, match="after iteration 1"):
        train_seeds(toy_env, cfg, dirs, progress=False, eval_fn=scores, eval_every=1)
    assert [Checkpointer(d / "checkpoints").latest() for d in dirs] == [1, 1]
    outcomes = train_seeds(toy_env, cfg, dirs, resume=True, progress=False)
    assert [o["iterations"] for o in outcomes] == [3, 3]
