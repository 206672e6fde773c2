"""Shared test pieces: one tiny config, the toy env, a rollout-return helper, a compile cache."""

import dataclasses

import jax
import numpy as np
import pytest

from multilift.train.config import TrainConfig
from tests.train.toy_env import make_toy_env

EPISODE_STEPS = 16

TINY = TrainConfig(
    num_envs=32,
    rollout_steps=16,
    epochs=4,
    minibatches=4,
    actor_hidden=(32, 32),
    critic_hidden=(32, 32),
    lr_actor=3e-3,
    lr_critic=3e-3,
    total_env_steps=32 * 16 * 4,
    checkpoint_every=2,
    checkpoint_keep=None,
)


def tiny(**changes) -> TrainConfig:
    """The tiny test config with some fields changed."""
    return dataclasses.replace(TINY, **changes)


@pytest.fixture(scope="session")
def toy_env():
    return make_toy_env(EPISODE_STEPS)


@pytest.fixture(scope="session")
def shared_critic_env():
    """The toy task whose critic input is the same for every agent."""
    return make_toy_env(EPISODE_STEPS, shared_critic=True)


def rollout_return(env, policy, num_envs: int = 256, seed: int = 123) -> float:
    """Mean undiscounted team return of one episode per env under `policy(obs_actor)`."""

    @jax.jit
    def run(keys):
        def step(state, _):
            state = env.step(state, policy(state.obs["actor"]))
            return state, (state.reward, state.done)

        _, (rewards, dones) = jax.lax.scan(step, env.reset(keys), None, length=EPISODE_STEPS)
        return rewards, dones

    rewards, dones = jax.device_get(run(jax.random.split(jax.random.PRNGKey(seed), num_envs)))
    # Count each env's first episode only (auto-reset restarts it after a failure).
    alive = np.cumprod(np.concatenate([np.ones((1, num_envs)), 1.0 - dones[:-1]]), axis=0)
    return float(np.mean(np.sum(rewards * alive, axis=0)))
