"""Noise-free episode evaluation of a policy on goals drawn from a held-out seed."""

from collections.abc import Callable

import jax
import jax.numpy as jnp
import numpy as np

from multilift.eval.metrics import summarize_episodes
from multilift.sim.rotations import quat_angle


def rollout_episodes(env, policy: Callable, num_episodes: int, seed: int, steps: int):
    """Run `num_episodes` full episodes; a crashed episode freezes at its crash.

    Returns numpy arrays [E]: final position error (m), final attitude error (rad), survived
    (bool), return.
    """
    keys = jax.random.split(jax.random.PRNGKey(seed), num_episodes)

    def one(key):
        state = env.reset(key)

        def policy_step(carry, _):
            s, alive, ret = carry
            nxt = env.step(s, policy(s.obs["actor"]))
            ret = ret + alive * nxt.reward
            keep = alive * (1.0 - nxt.done)
            s = jax.tree_util.tree_map(lambda a, b: jnp.where(alive > 0, a, b), nxt, s)
            return (s, keep, ret), None

        (state, alive, ret), _ = jax.lax.scan(
            policy_step, (state, jnp.ones(()), jnp.zeros(())), None, length=steps
        )
        k_pos = state.pipeline_state.xpos[env.idx.load_body]
        k_quat = state.pipeline_state.xquat[env.idx.load_body]
        goal = state.info["goal"]
        return (jnp.linalg.norm(goal["pos"] - k_pos), quat_angle(goal["quat"], k_quat),
                alive > 0, ret)

    return tuple(np.asarray(x) for x in jax.jit(jax.vmap(one))(keys))


def evaluate_policy(env, policy: Callable, num_episodes: int, seed: int,
                    steps: int | None = None) -> dict[str, float]:
    """Summary metrics (eval/...) of `policy` over held-out episodes."""
    steps = steps or env.cfg.episode_steps
    return summarize_episodes(*rollout_episodes(env, policy, num_episodes, seed, steps))
