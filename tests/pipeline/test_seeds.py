"""`python -m multilift.run seed=[...]`: one program, an ordinary run folder per seed."""

import csv
import shutil
import subprocess
import sys

import pytest
from omegaconf import OmegaConf

from multilift.pipeline import layout, seeds
from multilift.run import seed_set_main
from multilift.train.logger import TIMING_METRICS
from tests.test_run import COMMAND, TINY, _compose


@pytest.mark.parametrize("seed_list", ["[]", "[0,0]", "[0,1.5]", "[true]"])
def test_bad_seed_lists_are_refused_by_name(seed_list, tmp_path):
    with pytest.raises(ValueError, match=r"seed=.* must be an integer or a non-empty list"):
        seeds.seeds_of(_compose(TINY + [f"seed={seed_list}"]))


def test_cli_rejects_a_bad_seed_list_without_traceback(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "multilift.run", "seed=[0,0]", f"hydra.run.dir={tmp_path}"],
        capture_output=True, text=True, timeout=300,
    )
    assert proc.returncode != 0
    assert "configuration error: seed=[0, 0] must be an integer or a non-empty list" \
        in proc.stderr
    assert "Traceback" not in proc.stderr


def test_a_single_seed_is_a_single_run():
    assert seeds.seeds_of(_compose(TINY + ["seed=3"])) is None
    assert seeds.seeds_of(_compose(TINY + ["seed=[3,1]"])) == [3, 1]


def test_a_seed_folder_another_process_holds_is_refused_before_anything_is_written(tmp_path):
    from multilift.train.run_folder import RunFolderError, locked

    cfg = _compose(TINY + ["seed=[0,1]"])
    folders = {0: tmp_path / "seed=0", 1: tmp_path / "seed=1"}
    with locked(folders[1]):  # as a second process resuming seed 1 would
        with pytest.raises(RunFolderError, match=r"seed=1 is in use by pid \d+"):
            seeds.train_folders(cfg, folders, COMMAND)
    assert sorted(p.name for p in folders[0].iterdir()) == []  # its lock released, no record
    assert sorted(p.name for p in folders[1].iterdir()) == []


@pytest.mark.parametrize(("per_program", "programs"), [(0, [[0, 1, 2]]), (1, [[0], [1], [2]]),
                                                       (2, [[0, 1], [2]])])
def test_seeds_per_program_splits_the_set_into_programs_in_seed_order(per_program, programs,
                                                                      tmp_path, monkeypatch):
    """ablation.seeds_per_program: k seeds per compiled program, one program after the other,
    every seed trained once (the training itself is `_train_group`'s, stubbed here)."""
    cfg = _compose(TINY + ["seed=[0,1,2]"])
    folders = {s: tmp_path / f"seed={s}" for s in (0, 1, 2)}
    ran = []

    def group(setups, command):
        ran.append([setup.train_cfg.seed for setup in setups])
        return [{"seed": setup.train_cfg.seed} for setup in setups]

    monkeypatch.setattr(seeds, "_train_group", group)
    outcomes = seeds.train_folders(cfg, folders, COMMAND, per_program=per_program)
    assert ran == programs
    assert outcomes == {s: {"seed": s} for s in (0, 1, 2)}


def _metrics(folder):
    with (folder / "metrics.csv").open(newline="") as f:
        return [{k: float(v) for k, v in r.items() if k not in TIMING_METRICS and v}
                for r in csv.DictReader(f)]


@pytest.mark.slow
def test_seed_set_fans_out_and_resumes_a_partly_finished_set(tmp_path):
    out = tmp_path / "run"
    results = seed_set_main(_compose(TINY + ["seed=[0,1]"]), out, ["seed=[0,1]"], COMMAND)
    assert sorted(results) == [0, 1]
    for seed in (0, 1):
        folder = out / f"seed={seed}"
        assert OmegaConf.load(folder / "config.yaml").seed == seed
        for name in ("command.txt", "git_revision.txt", "hardware.txt", "untrained_eval.json",
                     "metrics.csv", "summary.json", "policy/network.json", "checkpoints"):
            assert (folder / name).exists(), name
    assert layout.seed_folders(out) == [out / "seed=0", out / "seed=1"]
    # Seed 1 interrupted after its first iteration; seed 0 finished.
    before = _metrics(out / "seed=1")
    (out / "seed=1" / "summary.json").unlink()
    shutil.rmtree(out / "seed=1" / "checkpoints" / "2")
    resume = [f"resume={out}"]
    cfg = _compose(TINY + resume)
    assert seeds.seeds_of(cfg) == [0, 1]
    finished = (out / "seed=0" / "metrics.csv").read_text()
    results = seed_set_main(cfg, tmp_path / "unused", resume, COMMAND)
    assert list(results) == [1]  # seed 0 left as it was
    assert (out / "seed=0" / "metrics.csv").read_text() == finished
    after = _metrics(out / "seed=1")
    assert len(after) == len(before) == 2
    for a, b in zip(after, before, strict=True):
        assert a.keys() == b.keys()
        assert all(abs(a[k] - b[k]) <= 1e-4 * (1 + abs(b[k])) for k in a), (a, b)
    assert len((out / "seed=1" / "command.txt").read_text().splitlines()) == 2

    # A larger budget trains the finished seeds on from their checkpoints.
    summary = layout.read_json(out / "seed=0" / "summary.json")
    per_iteration = summary["env_steps"] // summary["iterations"]
    longer = [f"resume={out}", f"train.total_env_steps={3 * per_iteration}"]
    results = seed_set_main(_compose(TINY + longer), tmp_path / "unused", longer, COMMAND)
    assert sorted(results) == [0, 1]
    for seed in (0, 1):
        folder = out / f"seed={seed}"
        assert layout.read_json(folder / "summary.json")["env_steps"] == 3 * per_iteration
        assert [row["charts/iteration"] for row in _metrics(folder)] == [1, 2, 3]
    assert seed_set_main(_compose(TINY + longer), tmp_path / "unused", longer, COMMAND) == {}
    shutil.rmtree(out / "seed=0" / "checkpoints")  # as a published seed folder keeps it
    further = [f"resume={out}", f"train.total_env_steps={4 * per_iteration}"]
    with pytest.raises(SystemExit, match=r"seed=0 finished at .* env steps and holds no "
                       r"checkpoint to train on to train.total_env_steps="):
        seed_set_main(_compose(TINY + further), tmp_path / "unused", further, COMMAND)


def test_the_resumed_budget_is_the_command_lines_else_the_saved_one(tmp_path):
    from multilift.pipeline.config import resumed_budget

    (tmp_path / "config.yaml").write_text("train:\n  total_env_steps: 1024\n")
    assert resumed_budget(tmp_path, _compose(TINY), []) == 1024
    raised = ["train.total_env_steps=4096"]
    assert resumed_budget(tmp_path, _compose(TINY + raised), raised) == 4096
    bad = ["train.total_env_steps=abc"]
    with pytest.raises(ValueError, match=r"train.total_env_steps='abc' must be an integer"):
        resumed_budget(tmp_path, _compose(TINY + bad), bad)
    with pytest.raises(ValueError, match=r"resume: \['train.lr_actor'\] cannot change"):
        resumed_budget(tmp_path, _compose(TINY + ["train.lr_actor=1"]), ["train.lr_actor=1"])
