"""The job side of a trial: intermediate training rows reach the pruner, which can stop it."""

import optuna
import pytest

from multilift.tune.study import open_storage, storage_url
from multilift.tune.trial import TuningTrial

PRUNER = {"_target_": "optuna.pruners.MedianPruner", "n_startup_trials": 1, "n_warmup_steps": 0}


def sweeper_config(**changes) -> dict:
    return {"study_name": "s", "storage": None, "pruner": PRUNER, "compilation_cache": None,
            "pruning": {"metric": "episode/return", "direction": "maximize"},
            "objective": {"metrics": {"eval/final_pos_err_m": "minimize"}, "scenario": None},
            **changes}


def study_with_one_good_trial(tmp_path) -> optuna.Study:
    storage = open_storage(storage_url(None, tmp_path))
    study = optuna.create_study(study_name="s", storage=storage, direction="minimize",
                                pruner=optuna.pruners.MedianPruner(1, 0))
    good = study.ask()
    for step in (1, 2, 3):
        good.report(-10.0, step)  # return 10 each iteration (a minimised study sees -return)
    study.tell(good, 0.1)
    return study


def test_a_trial_below_the_median_return_is_pruned(tmp_path):
    study = study_with_one_good_trial(tmp_path)
    running = study.ask()
    trial = TuningTrial(sweeper_config(), tmp_path, running.number)
    trial.report({"charts/iteration": 1, "episode/return": None})  # no episode ended yet
    with pytest.raises(optuna.TrialPruned, match="pruned at iteration 2"):
        trial.report({"charts/iteration": 2, "episode/return": 3.0})
    assert study.trials[running.number].intermediate_values == {2: -3.0}


def test_a_trial_above_the_median_return_runs_on(tmp_path):
    study = study_with_one_good_trial(tmp_path)
    trial = TuningTrial(sweeper_config(), tmp_path, study.ask().number)
    for step in (1, 2, 3):
        trial.report({"charts/iteration": step, "episode/return": 20.0})


def test_without_a_pruner_nothing_is_reported(tmp_path):
    study = study_with_one_good_trial(tmp_path)
    running = study.ask()
    TuningTrial(sweeper_config(pruner=None), tmp_path, running.number).report(
        {"charts/iteration": 1, "episode/return": -1e9})
    assert study.trials[running.number].intermediate_values == {}
