"""Batched, time-limited, auto-resetting view of a multi-agent env for training.

The trainer sees one interface whatever the task:
  reset(keys [B, 2]) -> State;  step(state, action [B, N, A]) -> State
with `state.obs = {"actor": [B, N, Da], "critic": [B, N, Dc]}`, `state.reward [B]`,
`state.done [B]` (1.0 on the step an episode ended, by failure or time-out) and in `state.info`:
  truncation [B]       1.0 where the episode ended by time-out only (bootstrap from the value)
  last_obs  {..}       the observation the step produced *before* any auto-reset; equals `obs`
                       where done is 0. Used for time-limit bootstrapping.
  episode_return [B], episode_length [B]   of the episode that just ended (valid where done)
  steps [B]            policy steps taken in the current episode
Every reset draws a fresh spawn and goal (no replay of a stored first state).
"""

from typing import Any

import jax
import jax.numpy as jnp
from brax.envs.base import Env, State


def _where_done(done: jax.Array, new: Any, old: Any) -> Any:
    """Select `new` where done, leaf by leaf; done [B] broadcasts over trailing axes."""

    def pick(x, y):
        d = jnp.reshape(done, done.shape + (1,) * (x.ndim - done.ndim))
        return jnp.where(d > 0, x, y)

    return jax.tree_util.tree_map(pick, new, old)


class TrainingEnv:
    """vmap + episode time limit + fresh-random auto-reset around a single-env `Env`."""

    def __init__(self, env: Env, episode_steps: int):
        if episode_steps < 1:
            raise ValueError(f"episode_steps={episode_steps} must be >= 1")
        self.env = env
        self.episode_steps = int(episode_steps)

    def __getattr__(self, name: str) -> Any:
        return getattr(self.env, name)

    def _reset_one(self, key: jax.Array) -> State:
        key, reset_key = jax.random.split(key)
        state = self.env.reset(reset_key)
        zero = jnp.zeros(())
        info = dict(state.info)
        info.update(
            reset_key=key,
            steps=zero,
            truncation=zero,
            last_obs=state.obs,
            return_so_far=zero,
            episode_return=zero,
            episode_length=zero,
        )
        return state.replace(info=info)

    def _step_one(self, state: State, action: jax.Array) -> State:
        nstate = self.env.step(state, action)
        steps = state.info["steps"] + 1.0
        timed_out = (steps >= self.episode_steps).astype(jnp.float32)
        failed = nstate.done
        done = jnp.maximum(failed, timed_out)
        ret = state.info["return_so_far"] + nstate.reward
        info = dict(nstate.info)
        info.update(
            steps=steps,
            truncation=timed_out * (1.0 - failed),
            last_obs=nstate.obs,
            return_so_far=ret,
            episode_return=ret,
            episode_length=steps,
        )
        nstate = nstate.replace(done=done, info=info)
        fresh = self._reset_one(state.info["reset_key"])
        fresh.info.update(
            truncation=info["truncation"],
            last_obs=nstate.obs,
            episode_return=ret,
            episode_length=steps,
        )
        fresh = fresh.replace(done=done, reward=nstate.reward, metrics=nstate.metrics)
        return _where_done(done, fresh, nstate)

    def reset(self, keys: jax.Array) -> State:
        """keys [B, 2] -> batched State."""
        return jax.vmap(self._reset_one)(keys)

    def step(self, state: State, action: jax.Array) -> State:
        """state (batched), action [B, N, A] in [-1, 1] -> next batched State."""
        return jax.vmap(self._step_one)(state, action)
