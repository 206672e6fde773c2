"""MetricsLogger: the latest defined value of each column survives undefined iterations; a run
trained on past its end keeps its final evaluation; the optional Weights & Biases writer."""

import csv
import json
import time

import pytest

from multilift.train.config import TrainConfig
from multilift.train.logger import WANDB_ID_FILE, MetricsLogger, WandbWriter


def _row(iteration, episode_return):
    return {"charts/iteration": iteration, "charts/env_steps": 8 * iteration,
            "episode/return": episode_return, "losses/value": 0.1 * iteration}


def test_last_defined_keeps_the_latest_ended_episode(tmp_path):
    log = MetricsLogger(tmp_path, 24, progress=False)
    log.log(_row(1, 2.0))
    log.log(_row(2, None))  # no episode ended in iteration 2
    assert log.last["episode/return"] is None
    assert log.last_defined["episode/return"] == 2.0
    assert log.last_defined["losses/value"] == 0.2
    log.close()
    resumed = MetricsLogger(tmp_path, 24, resume_from=2, progress=False)
    assert resumed.last_defined["episode/return"] == 2.0  # read back from metrics.csv
    resumed.close()


def test_a_resume_past_the_end_keeps_the_final_evaluation_in_its_row(tmp_path):
    """summary.json's held-out metrics at the resume iteration fill that row; a summary of
    another iteration (the run stopped before its end) fills nothing."""
    log = MetricsLogger(tmp_path, 24, progress=False)
    for iteration in (1, 2, 3):
        log.log(_row(iteration, 1.0))
    log.close()
    summary = {"charts/iteration": 3, "episode/return": 1.0, "eval/return": 7.5,
               "eval/survival": 0.98}
    (tmp_path / "summary.json").write_text(json.dumps(summary))
    MetricsLogger(tmp_path, 24, resume_from=2, progress=False).close()  # summary of 3: not 2's
    rows = list(csv.DictReader((tmp_path / "metrics.csv").open()))
    assert len(rows) == 2 and "eval/return" not in rows[-1]
    log = MetricsLogger(tmp_path, 24, resume_from=2, progress=False)
    log.log(_row(3, 1.0))  # trained again to its end, as before
    log.close()
    resumed = MetricsLogger(tmp_path, 24, resume_from=3, progress=False)
    resumed.log(_row(4, 2.0))
    resumed.close()
    rows = list(csv.DictReader((tmp_path / "metrics.csv").open()))
    assert [r["eval/return"] for r in rows] == ["", "", "7.5", ""]
    assert [r["eval/survival"] for r in rows] == ["", "", "0.98", ""]
    assert rows[-1]["episode/return"] == "2.0"


def test_wandb_offline_run_receives_the_rows(tmp_path, monkeypatch):
    """train.wandb=offline: the rows go to an offline W&B run under run_dir/wandb as well."""
    pytest.importorskip("wandb", reason="wandb is an optional extra: pip install -e '.[wandb]'")
    monkeypatch.setenv("WANDB_SILENT", "true")
    writer = WandbWriter(tmp_path, "offline", "multilift-test", {"num_envs": 4})
    log = MetricsLogger(tmp_path, 24, progress=False, wandb=writer)
    log.log(_row(1, 2.0))
    log.log(_row(2, None))
    log.close()
    run_id = (tmp_path / WANDB_ID_FILE).read_text().strip()
    (record,) = (tmp_path / "wandb").glob(f"offline-run-*-{run_id}/run-{run_id}.wandb")
    # wandb-core (a separate service process) may still be flushing the record after finish().
    deadline = time.monotonic() + 60
    while b"losses/value" not in record.read_bytes() and time.monotonic() < deadline:
        time.sleep(0.2)
    data = record.read_bytes()  # protobuf records: the metric and config names appear as text
    for name in (b"losses/value", b"episode/return", b"charts/env_steps", b"num_envs"):
        assert name in data, name
    assert (tmp_path / "metrics.csv").exists() and (tmp_path / "tb").is_dir()  # beside them


def test_unknown_wandb_mode_is_refused_by_name():
    with pytest.raises(ValueError, match=r"train.wandb='yes' is unknown; allowed: \('off'"):
        TrainConfig(wandb="yes")
