"""The evaluation's crash definition (`eval.terminations`) on the in-flight failure scenario."""

import numpy as np
import pytest

from multilift.envs import env_config
from multilift.envs.config import Perturbations
from multilift.eval import metrics as m
from multilift.eval.harness import evaluate_scenario, goal_reference, scenario_env_config
from multilift.pipeline.evaluation import configure_eval
from tests.conftest import fast_compile, shipped_scenario


def test_eval_terminations_default_physical_and_bad_value_refused():
    setup = configure_eval(["controller=geometric", "scenario=failure"])
    nominal, physical, sc = setup.base, setup.env_cfg, setup.scenario
    assert physical.terminations == "physical" and env_config().terminations == "training"
    assert nominal.team.layout == "hardware"  # the baseline's model knows the basket
    assert physical.team.layout == "hardware" and physical.team.floor_contact_mav == 0
    assert physical.sampling.spawn_z_m == (2.0, 2.0) and sc.failed_mav == 0
    training = configure_eval(["controller=geometric", "scenario=failure",
                               "eval.terminations=training"]).env_cfg
    assert training.terminations == "training"
    with pytest.raises(ValueError, match=r"eval.terminations='gazebo' is not one of"):
        configure_eval(["controller=geometric", "eval.terminations=gazebo"])
    with pytest.raises(ValueError, match=r"terminations='gazebo' is not one of"):
        env_config(terminations="gazebo")


def test_hardware_layout_only_where_a_3_mav_basket_exists():
    sc = shipped_scenario("setpoint")
    assert scenario_env_config(env_config(team=3), sc, Perturbations()).team.layout == "hardware"
    assert scenario_env_config(env_config(team=4), sc, Perturbations()).team.layout == "default"


@pytest.fixture(scope="module")
def failure_rollouts():  # two compiled rollouts: ~1 min each on a shared 2-core CPU
    """The shipped failure scenario, shortened: the MAV fails at 0.2 s, 1.5 s in all, a
    zero-action controller, under both definitions."""
    import jax.numpy as jnp

    from multilift.envs.env import MultiLiftEnv

    sc = shipped_scenario("failure", duration_s=1.5, failure_time_s=0.2)
    out = {}
    with fast_compile():
        for name in ("physical", "training"):
            env = MultiLiftEnv(scenario_env_config(env_config(team=3, history=1), sc,
                                                   Perturbations(), name))
            zero = jnp.zeros((3, env.action_size))
            out[name] = evaluate_scenario(env, lambda obs, zero=zero: zero, sc, 1, 0)
    return sc, out


@pytest.mark.slow
def test_failed_mav_hanging_below_the_load_is_no_crash(failure_rollouts):
    sc, out = failure_rollouts
    series, rows = out["physical"]
    assert rows[0][m.CRASHED] == 0.0 and rows[0]["crash_cause"] == ""
    assert np.isfinite(rows[0][m.POS_RMSE]) and np.isnan(rows[0][m.CRASH_TIME])
    # The failed MAV fell: it drops on its cable to hang below the load, where it swings (so
    # its lowest point counts, not the last instant), while the powered ones stay above.
    above = series["mav_pos"][0, :, :, 2] - series["load_pos"][0, :, None, 2]  # [T, N]
    assert above[:, 0].min() < -0.5 and above[:, 1:].min() > 0.5
    assert rows[0][m.GROUND_CONTACTS] == 0.0  # started 2 m up: it never reaches the floor


@pytest.mark.slow
def test_training_definition_ends_it_on_the_hanging_cable(failure_rollouts):
    sc, out = failure_rollouts
    _, rows = out["training"]
    # Ended by a cable-angle limit of the hanging cable (which of the two trips first depends
    # on how it swings), not by contact with the ground.
    assert rows[0][m.CRASHED] == 1.0
    assert rows[0]["crash_cause"] in ("load_cable_angle", "cable_mav_angle")
    assert sc.failure_time_s < rows[0][m.CRASH_TIME] < sc.failure_time_s + 1.0
    assert np.isnan(rows[0][m.POS_RMSE])  # a crashed repetition has no whole-flight RMSE


def test_failure_commands_scenario_follows_the_papers_times_from_2_m():
    sc = shipped_scenario("failure_commands")
    ref = goal_reference(sc)
    t = np.arange(sc.steps) * 0.01
    start = np.array([0.0, 0.0, 2.0])
    np.testing.assert_allclose(ref["pos"][t < 25.0 - 1e-6], np.broadcast_to(start, (2500, 3)))
    np.testing.assert_allclose(ref["pos"][-1], start + [0.0, 1.0, -0.5], atol=1e-6)
    yaw = m.attitude_error_deg(ref["quat"], np.broadcast_to([1.0, 0, 0, 0], ref["quat"].shape))
    assert yaw[t < 15.0 - 1e-6].max() < 1e-3 and yaw[t > 15.0 + 1e-6].min() > 179.9
    assert sc.failed_mav == 0 and sc.failure_time_s < 15.0 and sc.team["layout"] == "hardware"
