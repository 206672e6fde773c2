"""Scenario plumbing: env changes per scenario and the model-based agent override."""

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from multilift.envs import env_config, make_env
from multilift.envs.config import Perturbations
from multilift.eval.harness import Scenario, model_based_agent, scenario_env_config
from tests.conftest import quick_jit, shipped_scenario


def test_scenario_changes_reach_the_env_config():
    base = env_config(team=3)
    sc = Scenario(name="failure", duration_s=2.0, reference="hover", load_mass_scale=1.154,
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



def _load_mismatch_env(history=1):
    from multilift.envs.env import MultiLiftEnv

    sc = shipped_scenario("load_mismatch")
    return sc, MultiLiftEnv(scenario_env_config(env_config(team=3, history=history), sc,
                                                Perturbations()))


def test_load_mismatch_carries_loose_items_and_keeps_observation_sizes():
    """The shipped scenario: +15.4 % total mass, the extra in four sliding items; the env's
    observations (traced, not compiled) keep every actor and critic width."""
    sc, env = _load_mismatch_env()
    team = env.cfg.team
    assert team.loose_items == 4 and team.total_load_mass_kg == pytest.approx(1.4 * 1.154)
    assert team.load_mass_kg == pytest.approx(1.4 * 1.154 - 4 * 0.054)
    assert env.team_model.mj_model.nq == 7 + 3 * (2 + 4) + 4 * 2
    state = jax.eval_shape(env.reset, jax.random.PRNGKey(0))  # step observes with the same code
    plain = make_env(team=3, history=1).observation_size
    assert {k: v.shape for k, v in state.obs.items()} == {k: (3, w) for k, w in plain.items()}
    with pytest.raises(ValueError, match="unknown scenario.team key"):
        Scenario(name="x", duration_s=1.0, team={"loose_itemz": 2})
    with pytest.raises(ValueError, match="must weigh less than"):
        scenario_env_config(env_config(team=3), dataclasses.replace(
            sc, team={"loose_items": 4, "loose_item_mass_kg": 0.5}), Perturbations())


@pytest.mark.slow
def test_loose_items_lag_behind_when_the_team_accelerates():
    """Closed loop in the MJX env: a full +x acceleration command slides every item back."""
    _, env = _load_mismatch_env()
    key = jax.random.PRNGKey(0)
    state = jax.jit(env.reset)(key)
    forward = jnp.zeros((3, env.action_size)).at[:, 0].set(1.0)
    step = jax.jit(env.step)
    for _ in range(80):
        state = step(state, forward)
    model = env.team_model.mj_model
    item_x = [model.jnt_qposadr[model.joint(f"load_item{k}_x").id] for k in range(4)]
    assert float(state.done) == 0.0 and bool(jnp.all(jnp.isfinite(state.obs["actor"])))
    assert np.all(np.asarray(state.pipeline_state.qpos)[item_x] < -0.01)  # slid back > 1 cm
