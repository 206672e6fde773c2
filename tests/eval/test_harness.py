"""Scenario plumbing: env changes per scenario and the model-based agent override."""

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from multilift.envs import env_config, make_env
from multilift.envs.config import Perturbations
from multilift.eval.harness import Scenario, model_based_agent, scenario_env_config
from tests.conftest import quick_jit


def test_scenario_changes_reach_the_env_config():
    base = env_config(team=3)
    sc = Scenario(name="failure", duration_s=2.0, reference="failure", load_mass_scale=1.154,
                  failed_mav=0, failure_time_s=1.0)
    cfg = scenario_env_config(base, sc, Perturbations(obs_latency_steps=1))
    assert cfg.team.load_mass_kg == pytest.approx(1.4 * 1.154)
    assert cfg.perturbations.failed_mav == 0 and cfg.perturbations.obs_latency_steps == 1
    assert cfg.sampling.spawn_xy_m == 0.0 and cfg.episode_s == 2.0 and sc.steps == 200
    with pytest.raises(ValueError, match="scenario.reference='nowhere'"):
        Scenario(name="x", duration_s=1.0, reference="nowhere")
    with pytest.raises(ValueError, match="scenario.model_based_mav=7"):
        scenario_env_config(base, Scenario(name="h", duration_s=1.0, model_based_mav=7),
                            Perturbations())


def test_model_based_agent_replaces_one_agent_with_a_pd_pull():
    from multilift.envs.env import MultiLiftEnv

    sc = Scenario(name="heterogeneous", duration_s=1.0, reference="hover", model_based_mav=0,
                  out_time_s=0.0)
    env = MultiLiftEnv(scenario_env_config(env_config(team=3, history=1), sc, Perturbations()))
    override = model_based_agent(env, sc)
    state = quick_jit(env.reset, jax.random.PRNGKey(0))(jax.random.PRNGKey(0))
    load = state.pipeline_state.xpos[env.idx.load_body]  # level, yaw 0: the goal frame is world
    state = state.replace(info={**state.info, "goal": {"pos": load,
                                                       "quat": jnp.array([1.0, 0, 0, 0])}})
    policy_actions = jnp.full((3, env.action_size), 0.25)
    out = np.asarray(override(state, 99, policy_actions))
    np.testing.assert_array_equal(out[1:], 0.25)  # the others keep the policy's actions
    assert np.all(out[0, 3:] == 0.0)  # no rate feed-forward
    # Pulled out 0.7 m: the commanded acceleration points away from the load (radially out).
    radial = env.cfg.team.nominal_mav_positions()[0][:2]
    assert float(out[0, :2] @ radial) > 0.0
    ctbr = make_env(team=3, action_space="ctbr", history=1)
    with pytest.raises(ValueError, match="model_based_mav"):
        model_based_agent(ctbr, dataclasses.replace(sc))
