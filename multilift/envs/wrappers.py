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
Every reset draws a fresh spawn and goal (no replay of a stored first state). The inner env's
`task_data` entries (e.g. the reward weights) are carried over from the ended episode, not
taken from the reset: the step's program then reads them as data only (never as constants of
the reset inside it), so tasks that differ only in them share one compiled step.
"""

from typing import Any

import jax
import jax.numpy as jnp
from brax.envs.base import Env, State

RESET_SLICE_DIVISOR = 32  # at most batch // this many envs restart on a step without a full reset
# What a restarted env still reports of the step that ended its last episode.
_ENDED_INFO = ("truncation", "last_obs", "episode_return", "episode_length")


def with_task_data(state: State, task: dict) -> State:
    """`state` with its task data (`env.task_data` entries) replaced by `task`, broadcast over
    the state's batch axes: a program taking `task` as an argument serves every task that
    differs only in it."""
    batch = jnp.shape(state.reward)
    return state.replace(info={**state.info, **{
        k: jnp.broadcast_to(v, batch + jnp.shape(v)) for k, v in task.items()}})


@jax.custom_batching.custom_vmap
def _in_any_member(flag: jax.Array) -> jax.Array:
    """`flag`; under vmap, whether it is set in any member of the batch, unbatched.

    A `lax.cond` whose predicate is batched (the step of S seeds vmapped as one program)
    becomes a `select` that computes both branches for every member: there, the whole-batch
    reset on every step. Only for a choice between branches that give the same result, so that
    each member may take the branch any other member needs."""
    return flag


@_in_any_member.def_vmap
def _in_any_member_vmap(axis_size, in_batched, flag):
    del axis_size
    (batched,) = in_batched
    return (jnp.any(flag) if batched else flag), False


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
        self._carried = tuple(getattr(env, "task_data", {}))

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

    def _advance(self, state: State, action: jax.Array) -> State:
        """One env step with episode bookkeeping; no reset yet."""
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
        return nstate.replace(done=done, info=info)

    def _restart(self, fresh: State, ended: State) -> State:
        """A fresh episode's state that still reports the step that ended the last one (and
        keeps its task data)."""
        info = dict(fresh.info)
        info.update({k: ended.info[k] for k in (*_ENDED_INFO, *self._carried)})
        return fresh.replace(info=info, done=ended.done, reward=ended.reward,
                             metrics=ended.metrics)

    def _fresh(self, keys: jax.Array, ended: State) -> State:
        return jax.vmap(self._restart)(jax.vmap(self._reset_one)(keys), ended)

    def reset(self, keys: jax.Array) -> State:
        """keys [B, 2] -> batched State."""
        return jax.vmap(self._reset_one)(keys)

    def step(self, state: State, action: jax.Array) -> State:
        """state (batched), action [B, N, A] in [-1, 1] -> next batched State.

        Ended episodes restart from a fresh reset drawn from their own reset key. Only few envs
        end on any one step, so resets are computed for a slice of at most B // 32 of them
        (gathered, reset, scattered back); a step where more end resets the whole batch. Both
        paths give identical states: the reset of an env depends on its key alone. So a step
        vmapped over seeds takes one path for all of them (the whole reset where any seed
        needs it) instead of computing both for each.
        """
        nstate = jax.vmap(self._advance)(state, action)
        done, keys = nstate.done, state.info["reset_key"]
        width = max(1, done.shape[0] // RESET_SLICE_DIVISOR)

        def whole(_):
            return _where_done(done, self._fresh(keys, nstate), nstate)

        def sliced(_):
            idx = jnp.nonzero(done > 0, size=width, fill_value=0)[0]
            ended = jax.tree_util.tree_map(lambda x: x[idx], nstate)
            picked = _where_done(done[idx], self._fresh(keys[idx], ended), ended)
            # Padding repeats index 0 with its own (reset or kept) state: duplicates agree.
            return jax.tree_util.tree_map(lambda x, y: x.at[idx].set(y), nstate, picked)

        return jax.lax.cond(_in_any_member(jnp.sum(done > 0) > width), whole, sliced, None)
