"""End-to-end: the Hydra entry point composes the real configs, trains, evaluates, records."""

import csv
import json
import logging
import subprocess
import sys
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from multilift.envs.revision import REVISION_FILE, TASK_REVISION
from multilift.envs.wrappers import TrainingEnv
from multilift.eval import episodes
from multilift.pipeline.config import configure, env_config_from
from multilift.pipeline.layout import CONF_DIR
from multilift.pipeline.training import train_run
from multilift.train.mappo import MAPPO
from multilift.train.run_folder import RunFolderError
from multilift.tune import register_sweeper_plugin
from tests.conftest import fast_compile

TINY = ["train=tiny", "evaluation.episodes=2", "episode_s=0.2"]
COMMAND = "python -m multilift.run train=tiny"  # what command.txt records


def _compose(overrides):
    register_sweeper_plugin()  # as `python -m multilift.run` does before composing (+tune=...)
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        return compose(config_name="config", overrides=overrides)


@pytest.mark.parametrize(
    "overrides,message",
    [
        (["critic.name=oracle"], "critic='oracle' is not one of"),
        (["train.minibatches=5"], "train.minibatches=5"),
        (["train.activation=swish"], "train.activation='swish'"),
        (["train.critic_samples=per_env"], "train.critic_samples='per_env' is unknown"),
        (["critic=local", "train.critic_samples=per_state"],
         "train.critic_samples=per_state needs a critic whose input is the same for every agent"),
        (["team.num_mavs=9"], "team.num_mavs=9"),
        (["team.load_mass_kg=-1"], "team.load_mass_kg"),
        (["reward.pos_scale=-1"], "reward.pos_scale"),
        (["sampling.goal_z_m=[2,1]"], "sampling.goal_z_m"),
        (["evaluation.episodes=0"], "evaluation.episodes=0"),
        (["evaluation.every=-1"], "evaluation.every=-1"),
        (["history=0"], "history=0"),
        (["reward.pos_scale=nan"], "reward.pos_scale=nan must be a finite number"),
        (["seed=1e20"], r"seed=1e\+20 must be an integer in \[0, 4294967295\]"),
        (["seed=4294967296"], "seed=4294967296 must be an integer"),
        (["seed=-1"], "seed=-1 must be an integer"),
        (["evaluation.seed=4294967296"], "evaluation.seed=4294967296 must be an integer"),
        (["episode_s=0.004"], "episode_s=0.004 must be .* at least one policy step"),
        (["termination.bounds_m=-1"], "termination.bounds_m=-1"),
        # A value of the wrong type names its key (not "could not convert string to float").
        (["train.num_envs=abc"], "train.num_envs='abc' must be an integer"),
        (["train.lr_actor=abc"], "train.lr_actor='abc' must be a number"),
        (["train.normalize_observations=abc"], "train.normalize_observations='abc' must be true"),
        (["reward.pos_scale=abc"], "reward.pos_scale='abc' must be a number"),
        (["sampling.spawn_z_m=abc"], "sampling.spawn_z_m='abc' must be a list of 2 numbers"),
        (["team.load_inertia_kg_m2=abc"], "team.load_inertia_kg_m2='abc' must be a list of 3"),
        (["episode_s=abc"], "episode_s='abc' must be a number"),
        (["seed=abc"], "seed='abc' must be an integer"),
        (["evaluation.episodes=abc"], "evaluation.episodes='abc' must be an integer"),
    ],
)
def test_config_errors_name_the_key(overrides, message, tmp_path):
    with pytest.raises(ValueError, match=message):
        configure(_compose(TINY + overrides), tmp_path)


def test_misspelt_key_is_refused_by_name():
    from hydra.errors import ConfigCompositionException

    with pytest.raises(ConfigCompositionException, match="pos_scael"):
        _compose(TINY + ["reward.pos_scael=1.0"])


def test_every_config_group_option_composes(tmp_path):
    groups = {p.name: sorted(q.stem for q in p.glob("*.yaml"))
              for p in Path(CONF_DIR).iterdir() if p.is_dir()}
    evaluation_groups = ("eval", "scenario")  # composed by conf/evaluate.yaml
    for sweep_group in ("ablation", "hydra"):  # sweeps: tests/ablation/test_config.py
        groups.pop(sweep_group)
    for group in evaluation_groups:
        for option in groups.pop(group):
            with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
                cfg = compose(config_name="evaluate", overrides=[f"{group}={option}", "run=x"])
            assert cfg[group] is not None
    defaults = OmegaConf.to_container(OmegaConf.load(Path(CONF_DIR) / "config.yaml").defaults)
    primary = {next(iter(d)) for d in defaults if isinstance(d, dict)}
    for group, options in groups.items():
        add = "" if group in primary else "+"  # e.g. +tune=<study>, +experiment=<name>
        for option in options:
            cfg, _, env_cfg, _ = configure(_compose(TINY + [f"{add}{group}={option}"]), tmp_path)
            assert cfg is not None and env_cfg.team.num_mavs >= 2


def test_default_entry_point_end_to_end(tmp_path, caplog, monkeypatch):
    """The real configs end to end (compiled with most XLA optimisations off: CI time)."""
    setup = configure(_compose(TINY + ["evaluation.every=1"]), tmp_path / "run")
    run_dir, train_cfg = setup.run_dir, setup.train_cfg
    compiles = episodes._compiled_rollout.cache_info().misses
    built = []  # the MAPPO and TrainingEnv of the run: each built once
    for cls in (MAPPO, TrainingEnv):
        init = cls.__init__
        monkeypatch.setattr(cls, "__init__", lambda self, *a, init=init, **k: (
            built.append(type(self).__name__), init(self, *a, **k))[1])
    with caplog.at_level(logging.INFO, logger="multilift"), fast_compile():
        summary = train_run(setup, COMMAND)
    assert sorted(built) == ["MAPPO", "TrainingEnv"]
    said = [r.getMessage() for r in caplog.records if r.name.startswith("multilift")]
    assert said[0].startswith("[multilift] compiling the training step"), said
    assert any(s.startswith("compiling the training step") for s in said), said
    assert any("held-out return" in s for s in said), said
    assert said[-1].startswith(f"[multilift] run folder: {run_dir}")  # and what to do next
    for command in ("python -m multilift.eval run=", "python -m multilift.report",
                    "tensorboard --logdir"):
        assert command in said[-1]
    # Untrained, periodic (iteration 1 of 2) and final evaluations share one compiled rollout.
    assert episodes._compiled_rollout.cache_info().misses == compiles + 1
    with (run_dir / "metrics.csv").open(newline="") as f:
        rows = list(csv.DictReader(f))
    assert [bool(r["eval/return"]) for r in rows] == [True, False]
    assert 0.0 <= float(rows[0]["eval/survival"]) <= 1.0
    for name in ("config.yaml", "command.txt", "git_revision.txt", "hardware.txt", "metrics.csv",
                 "summary.json", "untrained_eval.json", "policy/network.json"):
        assert (run_dir / name).exists(), name
    assert summary["charts/env_steps"] == train_cfg.total_env_steps
    assert 0.0 <= summary["eval/survival"] <= 1.0
    header = (run_dir / "metrics.csv").read_text().splitlines()[0].split(",")
    for name in ("charts/env_steps", "charts/sps", "episode/return", "reward/pos",
                 "termination/ground", "losses/policy"):
        assert name in header
    saved = json.loads((run_dir / "summary.json").read_text())
    assert saved["eval/return"] == summary["eval/return"]
    # One throughput, measured after the compile (which is reported on its own).
    assert "charts/sps" not in saved and "charts/wall_time_s" not in saved
    assert saved["sps"] > 0 and saved["compile_s"] > 0
    assert saved["wall_time_s"] > saved["compile_s"]

    _resume_with_a_larger_budget(run_dir, train_cfg.steps_per_iteration)
    _fresh_run_into_it_is_refused(run_dir)
    _resume_below_the_budget_done_is_refused(run_dir, train_cfg.steps_per_iteration)


def _records(run_dir):
    return {p.relative_to(run_dir): p.read_bytes() for p in sorted(run_dir.rglob("*"))
            if p.is_file()}


def _fresh_run_into_it_is_refused(run_dir):
    """A fresh run into a run folder is refused by name before it writes anything."""
    before = _records(run_dir)
    with pytest.raises(RunFolderError, match=f"{run_dir} already holds a run.*config.yaml"):
        configure(_compose(TINY + ["team=n4"]), run_dir)
    assert _records(run_dir) == before


def _resume_below_the_budget_done_is_refused(run_dir, steps_per_iteration):
    """A resume whose budget ends before its newest checkpoint (iteration 3) is refused."""
    before = _records(run_dir)
    shrink = [f"resume={run_dir}", f"train.total_env_steps={steps_per_iteration}"]
    with pytest.raises(RunFolderError, match="total_env_steps=32 .*iteration 3, 96 env steps"):
        configure(_compose(shrink), Path("unused"), shrink)
    assert _records(run_dir) == before


def _resume_with_a_larger_budget(run_dir, steps_per_iteration):
    """A finished run continues for one more iteration when its budget grows on resume."""
    extend = [f"resume={run_dir}", f"train.total_env_steps={3 * steps_per_iteration}"]
    setup = configure(_compose(extend), Path("unused"), extend)
    assert setup.run_dir == run_dir and setup.train_cfg.total_env_steps == 3 * steps_per_iteration
    untrained = run_dir / "untrained_eval.json"
    kept = {**json.loads(untrained.read_text()), "marker": 1.0}
    untrained.write_text(json.dumps(kept))  # a resume reads the score back, not scores again
    with fast_compile():  # the same programs as the first session (persistent cache)
        train_run(setup, COMMAND)
    assert json.loads(untrained.read_text()) == kept
    with (run_dir / "metrics.csv").open(newline="") as f:
        assert [int(r["charts/iteration"]) for r in csv.DictReader(f)] == [1, 2, 3]
    assert len((run_dir / "command.txt").read_text().splitlines()) == 2
    refused = [f"resume={run_dir}", "team.num_mavs=4"]
    with pytest.raises(ValueError, match="team.num_mavs"):
        configure(_compose(refused), Path("unused"), refused)
    revisions = run_dir / REVISION_FILE
    assert revisions.read_text().split() == [str(TASK_REVISION)] * 2  # one line per launch
    recorded = revisions.read_text()
    revisions.unlink()  # as a run trained before the revisions were recorded
    with pytest.raises(ValueError, match="trained under task revision 1"):
        configure(_compose(extend), Path("unused"), extend)
    revisions.write_text(recorded)  # the checks that follow see the run as it was


def test_cli_rejects_bad_key_without_traceback(tmp_path):
    """A refused value names its key, prints no traceback or third-party noise, and leaves no
    run folder behind (Hydra made one before the entry point saw the config)."""
    proc = subprocess.run(
        [sys.executable, "-m", "multilift.run", "train.num_envs=abc",
         "hydra.run.dir=runs/day/time"],
        capture_output=True, text=True, timeout=300, cwd=tmp_path,
    )
    assert proc.returncode != 0
    assert "configuration error: train.num_envs='abc' must be an integer" in proc.stderr
    assert "Traceback" not in proc.stderr
    assert "Failed to import" not in proc.stdout + proc.stderr
    assert not (tmp_path / "runs").exists()


@pytest.mark.parametrize("err, expected", [
    (KeyboardInterrupt("stopped after iteration 321, checkpointed"),
     "[multilift] stopped after iteration 321, checkpointed. To go on:"),
    (KeyboardInterrupt("stopped after evaluating history=1,seed=0 (done)"),
     "[multilift] stopped after evaluating history=1,seed=0 (done). To go on:"),
    (KeyboardInterrupt(), "[multilift] interrupted at once; a resume goes on from the last "
                          "checkpoint. To go on:")])
def test_a_stopped_run_ends_with_one_line_and_status_130(err, expected, monkeypatch, capsys):
    """A SIGINT's KeyboardInterrupt (multilift.train.stop's after a checkpointed iteration, or
    the bare one of a second Ctrl-C) leaves the entry point as a line, not a traceback."""
    import multilift.run as run

    def stopped():
        raise err

    monkeypatch.setattr(run, "main", stopped)
    with pytest.raises(SystemExit) as exit_:
        run.cli()
    assert exit_.value.code == 130
    err_text = capsys.readouterr().err
    assert err_text.startswith(expected) and "resume=<run folder>" in err_text
    assert "Traceback" not in err_text


def test_cli_refuses_an_existing_run_folder_before_hydra_writes(tmp_path):
    """Neither the run's records nor Hydra's (.hydra/, run.log) are touched."""
    (tmp_path / "config.yaml").write_text("seed: 0\n")
    (tmp_path / "run.log").write_text("the original run's log\n")
    before = _records(tmp_path)
    proc = subprocess.run(
        [sys.executable, "-m", "multilift.run", "train=tiny", f"hydra.run.dir={tmp_path}"],
        capture_output=True, text=True, timeout=300,
    )
    assert proc.returncode != 0
    assert f"configuration error: {tmp_path} already holds a run (config.yaml)" in proc.stderr
    assert "Traceback" not in proc.stderr
    assert _records(tmp_path) == before and not (tmp_path / ".hydra").exists()


def test_three_mav_runs_train_on_the_papers_basket_and_old_configs_keep_their_ring():
    """conf/team/n3.yaml: the authors' code trains 3 MAVs on the asymmetric basket; a run saved
    before the layout key existed (no team.layout) reloads with the polygon it trained on."""
    assert env_config_from(_compose([])).team.layout == "hardware"
    assert env_config_from(_compose(["team=n4"])).team.layout == "default"
    old = OmegaConf.to_container(_compose([]), resolve=True)
    del old["team"]["layout"]
    assert env_config_from(OmegaConf.create(old)).team.layout == "default"


def test_cli_help_lists_the_user_groups():
    proc = subprocess.run([sys.executable, "-m", "multilift.run", "--help"], capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    listed = proc.stdout.split("== Configuration groups ==")[1].split("== Config ==")[0]
    groups = dict(line.split(": ", 1) for line in listed.splitlines() if ": " in line)
    assert groups["train"] == "default, paper, tiny"
    assert groups["team"] == "n2, n3, n4, n5, n6, n7, n8"
    assert not any("base" in options for options in groups.values()), groups
    assert "Failed to import" not in proc.stdout + proc.stderr


def test_train_seed_is_refused_in_favour_of_the_run_seed(tmp_path):
    """The schema mirrors TrainConfig's seed under train.; setting it would be ignored."""
    with pytest.raises(ValueError, match=r"train.seed is set by the run's top-level key"):
        configure(_compose(TINY + ["train.seed=3"]), tmp_path)
