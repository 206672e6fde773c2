"""The status line of each cell (synthetic folders), and the sweep's progress line."""

import logging
import shutil

import pytest
from omegaconf import OmegaConf

from multilift.ablation.status import SweepStatus, status_lines, sweep_size
from multilift.pipeline import layout
from tests.report.synthetic import make_cell, run


def test_status_has_one_line_per_cell_and_a_count(tmp_path):
    make_cell(tmp_path, "critic", "local", 0, {"setpoint": [run(0.25, 12.0, crashed=1.0)]})
    interrupted = make_cell(tmp_path, "critic", "local", 1, {"setpoint": [run(0.1, 1.0)]})
    (interrupted / layout.SUMMARY_FILE).unlink()
    (interrupted / layout.CHECKPOINT_DIR / "40").mkdir(parents=True)
    make_cell(tmp_path, "critic", "centralized", 0, {"setpoint": []}, error="history=0 bad")
    lines = status_lines(tmp_path)
    assert len(lines) == 4
    by_name = {line.split()[0]: line for line in lines[:-1]}
    assert "done" in by_name["critic=local,seed=0"]
    assert "setpoint 0.25 m / 12.0 deg, crash 100 %" in by_name["critic=local,seed=0"]
    assert "resumes from iteration 40" in by_name["critic=local,seed=1"]
    assert "failed" in by_name["critic=centralized,seed=0"]
    assert "ValueError: history=0 bad" in by_name["critic=centralized,seed=0"]
    assert lines[-1].startswith("3 cells in") and "1 done" in lines[-1]


def test_a_sweep_with_failed_cells_ends_non_zero_naming_them(tmp_path):
    make_cell(tmp_path, "critic", "local", 0, {"setpoint": [run(0.1, 1.0)]})
    make_cell(tmp_path, "critic", "centralized", 0, {"setpoint": []}, error="history=0 bad")
    end = OmegaConf.create({"hydra": {"sweep": {"dir": str(tmp_path)}}})
    with pytest.raises(SystemExit, match=r"1 of 2 cells .* failed .*: critic=centralized,seed=0"):
        SweepStatus().on_multirun_end(end)
    assert (tmp_path / "status.txt").exists()
    shutil.rmtree(tmp_path / "critic=centralized,seed=0")
    SweepStatus().on_multirun_end(end)  # all cells fine: returns


def test_sweep_size_counts_the_jobs_of_params_and_command_line():
    params = {"seed": "range(3)", "critic": "centralized,local"}
    assert sweep_size(params, ["+ablation=critic", "train=tiny"]) == 6
    assert sweep_size(params, ["critic=local"]) == 3  # the command line replaces a param
    assert sweep_size({"seed": "range(1)"}, ["history=1,0"]) == 2


def test_each_cell_says_where_the_sweep_is(caplog, tmp_path):
    """An ablation job is one cell value with its seeds trained together: `k of n` counts the
    values (the seeds are no sweep axis), and the line names the seeds the job trains."""
    status = SweepStatus()
    status.on_multirun_start(OmegaConf.create({"hydra": {
        "sweeper": {"params": {"critic": "centralized,local"}}, "sweep": {"dir": str(tmp_path)},
        "overrides": {"task": ["+ablation=critic", "history=1,3", "ablation.seeds=3"]}}}))
    job = OmegaConf.create({"seed": 0, "ablation": {"seeds": 3}, "hydra": {"job": {
        "num": 2, "override_dirname": "critic=local,history=3"}}})
    plain = OmegaConf.create({"seed": 1, "hydra": {"job": {"num": 0, "override_dirname": ""}}})
    with caplog.at_level(logging.INFO, logger="multilift"):
        status.on_job_start(job)
        status.on_job_start(plain)  # a sweep that is no ablation: the job's own seed
    assert caplog.messages == [
        "[multilift.ablation] cell 3 of 4: critic=local,history=3, seeds 0-2",
        "[multilift.ablation] cell 1 of 4: defaults, seed=1"]


def test_cells_named_with_a_train_preset_get_todays_name_when_the_sweep_starts(tmp_path,
                                                                               caplog):
    """Before presets stopped naming cells, `train=tiny` was part of the folder name: a rerun
    renames such folders (their files unchanged), so it continues them."""
    old = make_cell(tmp_path, "action_space", "acc", 0)
    old = old.rename(tmp_path / "action_space=acc,train.actor_hidden=[16,16],train=tiny,seed=0")
    kept = make_cell(tmp_path, "action_space", "vel", 0)
    new = tmp_path / "action_space=acc,train.actor_hidden=[16,16],seed=0"
    assert layout.renamed_cells(tmp_path, ("train",)) == {old: new}
    start = OmegaConf.create({"hydra": {"sweep": {"dir": str(tmp_path)}, "sweeper": {"params": {
        "action_space": "acc,vel"}}, "overrides": {"task": ["+ablation=action_space"]}}})
    with caplog.at_level(logging.INFO, logger="multilift"):
        SweepStatus().on_multirun_start(start)
    assert layout.find_cells(tmp_path) == sorted([new, kept])
    assert layout.read_json(new / layout.CELL_FILE)["cell"] == "acc"
    assert f"renamed {old.name} -> {new.name}" in caplog.text
    SweepStatus().on_multirun_start(start)  # nothing left to rename
    shutil.copytree(new, old)  # both names: the same cell twice, refused naming both
    with pytest.raises(SystemExit, match=r"holds 'action_space=acc,train.actor_hidden=\[16,16\],"
                                         r"train=tiny,seed=0' and 'action_space=acc,"):
        SweepStatus().on_multirun_start(start)
