"""Every registered variant jits reset and step, with the documented shapes and no NaNs."""

import dataclasses
import itertools

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from multilift.envs import env_config, make_env
from multilift.envs.config import DEFAULT_HISTORY, REWARD_TERMS
from multilift.envs.env import MultiLiftEnv
from multilift.envs.terminations import TERMINATION_CAUSES, TERMINATION_SETS
from multilift.envs.variants import VARIANTS
from tests.conftest import quick_jit

HISTORY = 2  # steps of observation history in every variant checked
ACTION_SIZES = {"accbr": 5, "ctbr": 4, "acc": 3, "vel": 3}
OBS_SIZES = {  # per step, per agent (docs/task.md "Observations")
    ("partial", 3): 45, ("partial", 4): 46,
    ("augmented", 3): 48 + 6 + 3, ("augmented", 4): 48 + 9 + 4,
    ("full", 3): 30 + 57, ("full", 4): 30 + 76,
}


def _policy_rates(action_space: str, action: np.ndarray) -> np.ndarray:
    """[N, 3] body-rate part of an action at the default 3 rad/s scale (zero for ACC, VEL)."""
    rates = np.zeros((action.shape[0], 3))
    if action_space == "accbr":
        rates[:, :2] = 3.0 * action[:, 3:5]
    elif action_space == "ctbr":
        rates[:] = 3.0 * action[:, 1:]
    return rates


def _variants(compiled: bool):
    """By default every action space (with the partial observation) and every observation set
    (with ACCBR) at 3 MAVs (rigid cables), and the paper's variant at 4 (segmented cables): each
    registered piece at least once, traced (`compiled` false: shapes and keys, no XLA compile).
    Compiled and run by default: the paper's variant at 3 and 4 MAVs and CTBR (the one action
    space that bypasses the acceleration controller). The rest of the product is `slow` (CI
    time: each variant is a fresh compile of 20-40 s on a 2-core machine; the pieces are
    independent modules, each with its own tests)."""
    names = VARIANTS
    for action_space, observation, n in itertools.product(names["action_space"],
                                                          names["observation"], (3, 4)):
        paper = (action_space, observation) == ("accbr", "partial")
        one_piece = n == 3 and (observation == "partial" or action_space == "accbr")
        default = paper or (one_piece and (not compiled or action_space == "ctbr"))
        yield pytest.param(action_space, observation, n,
                           marks=[] if default else [pytest.mark.slow])


def _env(action_space, observation, n):
    env = make_env(team=n, action_space=action_space, observation=observation, history=HISTORY)
    assert env.num_agents == n and env.action_size == ACTION_SIZES[action_space]
    assert env.observation_size == {"actor": HISTORY * OBS_SIZES[(observation, n)],
                                    "critic": 30 + 18 * n}
    return env


def _reset_and_step(env, n):
    """(reset, one step of a fixed action) of key k: the program each variant is checked on."""
    def rollout(k):
        state = env.reset(k)
        action = 0.3 * jnp.sin(jnp.arange(n * env.action_size)).reshape(n, env.action_size)
        return state, env.step(state, action)
    return rollout


def test_variants_are_the_registries_and_each_observation_has_a_default_history():
    assert VARIANTS["terminations"] == tuple(TERMINATION_SETS)
    assert sorted(DEFAULT_HISTORY) == sorted(VARIANTS["observation"])


def test_a_config_built_around_env_config_is_still_checked_before_compiling():
    cfg = dataclasses.replace(env_config(3), terminations="gentle")
    with pytest.raises(ValueError, match=r"terminations='gentle' is not one of \['physical', "
                                         r"'training'\]"):
        MultiLiftEnv(cfg)


@pytest.mark.parametrize("action_space,observation,n", list(_variants(compiled=False)))
def test_variant_shapes(action_space, observation, n, key):
    """Every variant traces reset and step to the documented shapes and metric keys."""
    env = _env(action_space, observation, n)
    obs_dim = OBS_SIZES[(observation, n)]
    first, state = jax.eval_shape(_reset_and_step(env, n), key)
    for s in (first, state):
        assert s.obs["actor"].shape == (n, HISTORY * obs_dim)
        assert s.obs["critic"].shape == (n, 30 + 18 * n)
        assert s.reward.shape == () and s.done.shape == ()
    assert set(state.metrics) == {f"reward/{t}" for t in REWARD_TERMS} | {
        f"termination/{t}" for t in TERMINATION_CAUSES
    }


@pytest.mark.parametrize("action_space,observation,n", list(_variants(compiled=True)))
def test_variant_contract(action_space, observation, n, key):
    """Compiled and run: finite observations, reward and state, the body-rate reward of the
    commanded rates, alive after one step."""
    env = _env(action_space, observation, n)
    obs_dim = OBS_SIZES[(observation, n)]
    first, state = quick_jit(_reset_and_step(env, n), key)(key)
    action = 0.3 * np.sin(np.arange(n * env.action_size)).reshape(n, env.action_size)
    r_br = 0.5 * np.exp(-np.linalg.norm(_policy_rates(action_space, action) / n)) * env.dt
    assert float(state.metrics["reward/br"]) == pytest.approx(r_br, rel=1e-5)
    for s in (first, state):
        assert s.obs["actor"].shape == (n, HISTORY * obs_dim)
        for leaf in jax.tree_util.tree_leaves((s.obs, s.reward, s.pipeline_state.qpos)):
            assert np.all(np.isfinite(np.asarray(leaf)))
    assert float(state.done) == 0.0 and float(state.reward) > 0.0
    if n > 3:  # load-mass randomisation above three MAVs
        assert 1.0 <= float(state.info["load_mass_kg"]) <= 1.8
