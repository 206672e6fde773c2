"""End-to-end: the Hydra entry point composes the real configs, trains, evaluates, records."""

import json
import subprocess
import sys
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir

from multilift.run import CONF_DIR, configure, run

TINY = ["train=tiny", "evaluation.episodes=2", "episode_s=0.2"]


def _compose(overrides):
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        return compose(config_name="config", overrides=overrides)


@pytest.mark.parametrize(
    "overrides,message",
    [
        (["critic.name=oracle"], "critic='oracle' is not one of"),
        (["train.minibatches=5"], "train.minibatches=5"),
        (["train.activation=swish"], "train.activation='swish'"),
        (["team.num_mavs=9"], "team.num_mavs=9"),
        (["team.load_mass_kg=-1"], "team.load_mass_kg"),
        (["reward.pos_scale=-1"], "reward.pos_scale"),
        (["sampling.goal_z_m=[2,1]"], "sampling.goal_z_m"),
        (["evaluation.episodes=0"], "evaluation.episodes=0"),
        (["history=0"], "history=0"),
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
    for group, options in groups.items():
        for option in options:
            cfg, _, env_cfg, _ = configure(_compose(TINY + [f"{group}={option}"]), tmp_path)
            assert cfg is not None and env_cfg.team.num_mavs >= 2


def test_default_entry_point_end_to_end(tmp_path):
    cfg, run_dir, env_cfg, train_cfg = configure(_compose(TINY), tmp_path / "run")
    summary = run(cfg, run_dir, env_cfg, train_cfg)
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


def test_cli_rejects_bad_key_without_traceback(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "multilift.run", "critic.name=oracle", f"hydra.run.dir={tmp_path}"],
        capture_output=True, text=True, timeout=300,
    )
    assert proc.returncode != 0
    assert "configuration error: critic='oracle'" in proc.stderr
    assert "Traceback" not in proc.stderr
