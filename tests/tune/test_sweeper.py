"""The Optuna sweeper through the real entry point (`python -m multilift.run -m +tune=...`)."""

import json
import subprocess
import sys

import optuna
import pandas as pd
import pytest

from multilift.tune.study import read_study_file

TINY = ["train=tiny", "team=n2", "evaluation.episodes=1", "episode_s=0.1"]
# Held-out goals as the objective (a scenario evaluation compiles one more program).
HELD_OUT = ["hydra.sweeper.objective.scenario=null", "hydra.sweeper.objective.weights=null",
            "~hydra.sweeper.objective.metrics",
            "+hydra.sweeper.objective.metrics={eval/final_pos_err_m:minimize,eval/survival:maximize}"]


def sweep(study_dir, *overrides, timeout=900):
    proc = subprocess.run(
        [sys.executable, "-m", "multilift.run", "-m", *overrides, f"hydra.sweep.dir={study_dir}"],
        capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return proc


def load(study_dir) -> optuna.Study:
    info = read_study_file(study_dir)
    return optuna.load_study(study_name=info["study_name"], storage=info["storage"])


def test_raising_trials_fail_and_the_study_goes_on_then_resumes(tmp_path):
    """Every sampled config is refused by the trainer (5 mini-batches do not divide 64)."""
    args = ["+tune=ppo", *TINY, "train.minibatches=5"]
    sweep(tmp_path, *args, "hydra.sweeper.n_trials=3")
    study = load(tmp_path)
    assert [t.state for t in study.trials] == [optuna.trial.TrialState.FAIL] * 3
    assert study.trials[0].params == {"train.lr_actor": 5e-4, "train.lr_critic": 1e-4,
                                      "train.clip_ratio": 0.1, "train.entropy_coef": 1e-3}
    assert all("train.minibatches=5" in t.user_attrs["error"] for t in study.trials)
    assert [t.user_attrs["run_dir"] for t in study.trials] == [
        str(tmp_path / f"trial_{i}") for i in range(3)]
    sweep(tmp_path, *args, "hydra.sweeper.n_trials=4")  # n_trials counts the whole study
    assert [t.number for t in load(tmp_path).trials] == [0, 1, 2, 3]


def test_bad_search_space_fails_before_any_trial(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "multilift.run", "-m", "+tune=ppo", *TINY,
         "~hydra.sweeper.params", "+hydra.sweeper.params={train.clip_ratio:{low:2.0,high:0.3}}",
         f"hydra.sweep.dir={tmp_path}"],
        capture_output=True, text=True, timeout=300)
    assert proc.returncode != 0
    assert "train.clip_ratio: low=2.0 must be <= high=0.3" in proc.stderr
    assert not (tmp_path / "trial_0").exists()


@pytest.mark.slow
def test_reward_weight_study_trains_reaches_the_reward_resumes_and_reports(tmp_path):
    """3 tiny trials, then a 4th on rerun; each trial's env reward used its sampled weights,
    and every trial after the first took all its XLA programs (the training iteration among
    them) from the study's persistent compilation cache, the 4th in a new process."""
    from multilift.report.study import figure_name, study_report

    args = ["+tune=reward_weights", *TINY, *HELD_OUT]
    sweep(tmp_path, *args, "hydra.sweeper.n_trials=3", timeout=3000)
    sweep(tmp_path, *args, "hydra.sweeper.n_trials=4", timeout=1500)
    study = load(tmp_path)
    assert [t.state for t in study.trials] == [optuna.trial.TrialState.COMPLETE] * 4
    assert len({t.params["reward.act_scale"] for t in study.trials}) == 4
    dt = 0.01  # policy step (s): every weighted term is weight * [0, 1] * dt
    for t in study.trials:
        run_dir = tmp_path / f"trial_{t.number}"
        rows = pd.read_csv(run_dir / "metrics.csv")
        # exp(-max(T / T_max)) lies in [exp(-1), 1]; exp(-|.|) of the rates in (0, 1].
        thrust = rows["reward/thrust"] / (t.params["reward.thrust_scale"] * dt)
        assert ((thrust > 0.36) & (thrust <= 1.0 + 1e-5)).all(), (t.number, thrust.tolist())
        rates = rows["reward/br"] / (t.params["reward.br_scale"] * dt)
        assert ((rates > 0.0) & (rates <= 1.0 + 1e-5)).all()
        summary = json.loads((run_dir / "summary.json").read_text())
        assert t.values == [summary["eval/final_pos_err_m"], summary["eval/survival"]]
        compiles = json.loads((run_dir / "compilation.json").read_text())
        programs = {c["program"] for c in compiles["compiles"]}
        assert {"jit(_init)", "jit(_training_step)"} <= programs, programs
        if t.number == 0:
            assert "jit(_training_step)" in compiles["compiled"]
        else:
            assert compiles["compiled"] == [] and compiles["cache_hits"] == len(
                compiles["compiles"]), (t.number, compiles["compiled"])
    study_report(tmp_path, tmp_path / "experiment")
    assert (tmp_path / "experiment" / "tuned_reward_weights.yaml").exists()
    objective = ["eval/final_pos_err_m", "eval/survival"]  # two: a figure of each
    for stem in ("history", "importance"):
        for name in objective:
            path = tmp_path / "report" / figure_name(stem, objective, name)
            assert path.stat().st_size > 1000, path
    assert (tmp_path / "report" / "history_eval_survival.png").exists()
