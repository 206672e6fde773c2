"""Objectives: directions, weighted scores, and refusal of missing or non-finite metrics."""

import math
from pathlib import Path

import pytest
from omegaconf import OmegaConf

from multilift.config_types import field_defaults
from multilift.pipeline.layout import CONF_DIR
from multilift.tune.objective import Objective

METRICS = {"eval/pos_rmse_m": 0.4, "eval/att_rmse_deg": 15.0, "eval/survival": 0.75}


def test_multi_objective_keeps_each_metric_and_direction():
    o = Objective(metrics={"eval/pos_rmse_m": "minimize", "eval/survival": "maximize"})
    assert o.names == ["eval/pos_rmse_m", "eval/survival"]
    assert o.directions == ["minimize", "maximize"]
    assert o.values(METRICS) == [0.4, 0.75]


def test_weighted_score_is_minimised_with_maximised_metrics_negated():
    o = Objective(metrics={"eval/pos_rmse_m": "minimize", "eval/att_rmse_deg": "minimize",
                           "eval/survival": "maximize"},
                  weights={"eval/pos_rmse_m": 1.0, "eval/att_rmse_deg": 0.02,
                           "eval/survival": 2.0})
    assert o.names == ["score"] and o.directions == ["minimize"]
    assert o.values(METRICS) == [pytest.approx(0.4 + 0.3 - 1.5)]


@pytest.mark.parametrize("value", [math.nan, math.inf])
def test_non_finite_metric_fails_the_trial(value):
    o = Objective(metrics={"eval/pos_rmse_m": "minimize"})
    with pytest.raises(ValueError, match="not finite"):
        o.values({"eval/pos_rmse_m": value})


def test_missing_metric_is_named():
    o = Objective(metrics={"eval/oscillation_m": "minimize"})
    with pytest.raises(ValueError, match=r"reported no \['eval/oscillation_m'\]"):
        o.values(METRICS)


@pytest.mark.parametrize("kwargs,message", [
    ({"metrics": {}}, "objective.metrics is empty"),
    ({"metrics": {"eval/pos_rmse": "minimize"}}, "objective metric 'eval/pos_rmse' is unknown"),
    ({"metrics": {"eval/pos_rmse_m": "lower"}}, "objective.metrics.eval/pos_rmse_m='lower'"),
    ({"metrics": {"eval/pos_rmse_m": "minimize"}, "weights": {"eval/survival": 1.0}},
     "not in both"),
    ({"metrics": {"eval/pos_rmse_m": "minimize"}, "repetitions": 0},
     "objective.repetitions=0"),
])
def test_bad_objective_config_names_the_key(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Objective(**kwargs)


def test_a_trial_without_survivors_counts_the_worst_flight_for_its_rmse():
    """Every repetition crashed: no whole-scenario RMSE exists; the score stays defined."""
    o = Objective(metrics={"eval/pos_rmse_m": "minimize", "eval/att_rmse_deg": "minimize",
                           "eval/crashed": "minimize"},
                  weights={"eval/pos_rmse_m": 1.0, "eval/att_rmse_deg": 0.0333,
                           "eval/crashed": 2.0})
    crashed = {"eval/pos_rmse_m": math.nan, "eval/att_rmse_deg": math.nan, "eval/crashed": 1.0}
    assert o.values(crashed) == [pytest.approx(5.0 + 0.0333 * 180.0 + 2.0)]
    # A survivor's flight scores better than any crash-only trial.
    assert o.values({"eval/pos_rmse_m": 2.0, "eval/att_rmse_deg": 90.0,
                     "eval/crashed": 0.5}) < o.values(crashed)


def test_a_nan_rmse_with_survivors_still_fails_the_trial():
    o = Objective(metrics={"eval/pos_rmse_m": "minimize"})
    with pytest.raises(ValueError, match="not finite"):
        o.values({"eval/pos_rmse_m": math.nan, "eval/crashed": 0.5})


@pytest.mark.parametrize("value", [math.nan, "abc"])
def test_no_survivors_values_are_checked_by_name(value):
    with pytest.raises(ValueError, match=r"objective.no_survivors.eval/pos_rmse_m=.* must be a "
                                         r"finite number"):
        Objective(metrics={"eval/pos_rmse_m": "minimize"},
                  no_survivors={"eval/pos_rmse_m": value})


def test_the_sweeper_config_repeats_no_objective_default():
    """conf/hydra/sweeper/optuna.yaml starts from Objective's defaults (schema_objective) and
    sets only what differs; a repeated default would be a second place to change it."""
    own = OmegaConf.to_container(OmegaConf.load(Path(CONF_DIR) / "hydra/sweeper/optuna.yaml"))
    defaults = field_defaults(Objective)
    repeated = [k for k, v in own["objective"].items() if defaults.get(k) == v]
    assert not repeated, repeated
    assert set(own["objective"]) <= set(defaults)
