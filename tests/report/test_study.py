"""`python -m multilift.report <study folder>`: tables, plots, importances, the best config."""

import subprocess
import sys
from pathlib import Path

import optuna
import pandas as pd
import pytest
from hydra import compose, initialize_config_dir

from multilift.pipeline.layout import CONF_DIR
from multilift.report.study import experiment_config, study_report
from multilift.tune.study import storage_url, write_study_file

OVERRIDES = ["+tune=reward_weights", "train=tiny", "team=n2", "episode_s=0.1"]


@pytest.fixture
def study_dir(tmp_path):
    """A study with the sweeper's layout: 12 trials, one failed, score = f(pos_scale) mostly."""
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(study_name="rw", storage=storage_url(None, tmp_path),
                                sampler=optuna.samplers.RandomSampler(seed=0))
    for i in range(12):
        trial = study.ask()
        pos = trial.suggest_float("reward.pos_scale", 0.5, 4.5, log=True)
        act = trial.suggest_float("reward.act_scale", 0.05, 2.0, log=True)
        trial.set_user_attr("overrides", [*OVERRIDES, f"reward.pos_scale={pos!r}",
                                          f"reward.act_scale={act!r}"])
        # Where it ran (another machine); its folder came here with the study.
        trial.set_user_attr("run_dir", f"/device/multirun/rw/trial_{i}")
        (tmp_path / f"trial_{i}").mkdir()
        (tmp_path / f"trial_{i}" / "hardware.txt").write_text(f"GPU: {'AB'[i % 2]}\n")
        if i == 5:
            study.tell(trial, state=optuna.trial.TrialState.FAIL)
        else:
            study.tell(trial, (pos - 2.0) ** 2 + 0.01 * act)
    write_study_file(tmp_path, "rw", None, ["score"], ["minimize"], OVERRIDES)
    return tmp_path


def test_report_builds_from_a_study_and_its_best_config_composes(study_dir, tmp_path_factory):
    experiments = tmp_path_factory.mktemp("conf") / "experiment"
    study_report(study_dir, experiments)
    out = study_dir / "report"
    best = pd.read_csv(out / "best_trials.csv")
    study = optuna.load_study(study_name="rw", storage=storage_url(None, study_dir))
    assert best["trial"].iloc[0] == study.best_trial.number
    assert best["score"].is_monotonic_increasing and len(best) == 10
    assert "12 trials (11 complete, 1 fail) on GPU: A, GPU: B\n" in (
        out / "best_trials.md").read_text()
    assert len(pd.read_csv(out / "trials.csv")) == 12
    importance = pd.read_csv(out / "importance.csv", index_col="param")["score"]
    scores = [line.split(",")[1] for line in (out / "importance.csv").read_text().splitlines()[1:]]
    assert all(len(s.split(".")[-1]) <= 6 for s in scores), scores  # rounded: reproducible bytes
    assert importance["reward.pos_scale"] > importance["reward.act_scale"]
    for png in ("history.png", "importance.png"):
        assert (out / png).stat().st_size > 1000
    import multilift.pipeline.config  # noqa: F401  (registers the typed config schemas)

    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose(config_name="config", overrides=[
            "+experiment=tuned_rw", f"hydra.searchpath=[file://{experiments.parent}]"])
    assert cfg.reward.pos_scale == study.best_trial.params["reward.pos_scale"]
    assert cfg.reward.act_scale == study.best_trial.params["reward.act_scale"]
    assert cfg.train.total_env_steps == 64 and cfg.team.num_mavs == 2  # train=tiny, team=n2
    assert cfg.episode_s == 0.1


def test_report_of_a_study_imports_no_jax(study_dir, tmp_path_factory):
    experiments = tmp_path_factory.mktemp("experiment")
    code = ("import sys; from multilift.report.__main__ import study_report; "
            f"study_report({str(study_dir)!r}, __import__('pathlib').Path({str(experiments)!r}));"
            " print('jax' in sys.modules)")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.strip() == "False"
    assert (experiments / "tuned_rw.yaml").read_text().startswith("# @package _global_")


def test_overrides_become_group_selections_and_nested_values():
    body = experiment_config(["+tune=ppo", "train=paper", "seed=3", "train.lr_actor=0.0001",
                              "hydra.sweeper.n_trials=4"], {"train", "team"})
    assert body == {"defaults": [{"override /train": "paper"}, "_self_"], "seed": 3,
                    "train": {"lr_actor": 0.0001}}


def test_the_report_writes_the_tracked_experiment_config_only_when_asked(study_dir, tmp_path):
    """Without --write-experiment the package's conf/experiment/ is left alone."""
    from multilift.report.__main__ import main

    tracked = Path(CONF_DIR) / "experiment" / "tuned_rw.yaml"
    assert not tracked.exists()
    main([str(study_dir)])
    assert (study_dir / "report" / "best_trials.md").exists() and not tracked.exists()
    main(["--write-experiment", str(study_dir), "--experiment-dir", str(tmp_path / "experiment")])
    assert (tmp_path / "experiment" / "tuned_rw.yaml").exists() and not tracked.exists()


def test_a_two_objective_study_gets_optuna_figures_per_objective_byte_for_byte(tmp_path):
    """One history and one importance figure per objective (Optuna's plots), the maximised one
    negated for PED-ANOVA; a rebuild writes the same bytes (`make report` stays stable)."""
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(study_name="two", storage=storage_url(None, tmp_path),
                                directions=["minimize", "maximize"],
                                sampler=optuna.samplers.RandomSampler(seed=1))
    for _ in range(8):
        trial = study.ask()
        pos = trial.suggest_float("reward.pos_scale", 0.5, 4.5)
        act = trial.suggest_float("reward.act_scale", 0.05, 2.0)
        trial.set_user_attr("overrides", [*OVERRIDES, f"reward.pos_scale={pos!r}"])
        study.tell(trial, ((pos - 2.0) ** 2, -act))  # survival: best at small act_scale
    write_study_file(tmp_path, "two", None, ["eval/final_pos_err_m", "eval/survival"],
                     ["minimize", "maximize"], OVERRIDES)
    paths = study_report(tmp_path)
    names = sorted(p.name for p in paths if p.suffix == ".png")
    assert names == ["history_eval_final_pos_err_m.png", "history_eval_survival.png",
                     "importance_eval_final_pos_err_m.png", "importance_eval_survival.png"]
    importance = pd.read_csv(tmp_path / "report" / "importance.csv", index_col="param")
    assert importance.loc["reward.act_scale", "eval/survival"] > \
        importance.loc["reward.pos_scale", "eval/survival"]
    first = {p: p.read_bytes() for p in paths}
    study_report(tmp_path)
    assert {p: p.read_bytes() for p in paths} == first
