"""TrainingEnv's auto-reset: the sliced reset path gives exactly the whole-batch reset."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from multilift.envs.wrappers import RESET_SLICE_DIVISOR, _where_done
from tests.train.toy_env import make_toy_env

BATCH, EPISODE = 64, 16


def _reference_step(env, state, action):
    """What step must return: every ended env restarted from its own reset key."""
    nstate = jax.vmap(env._advance)(state, action)
    return _where_done(nstate.done, env._fresh(state.info["reset_key"], nstate), nstate)


@pytest.mark.parametrize("ending", [0, 1, BATCH // RESET_SLICE_DIVISOR,
                                    BATCH // RESET_SLICE_DIVISOR + 1, BATCH])
def test_sliced_reset_equals_whole_batch_reset(ending):
    env = make_toy_env(episode_steps=EPISODE)
    state = env.reset(jax.random.split(jax.random.PRNGKey(0), BATCH))
    # The last `ending` envs (spread out by a permutation) reach their time limit on this step.
    order = np.random.default_rng(1).permutation(BATCH)
    steps = np.full(BATCH, 3.0, np.float32)
    steps[order[:ending]] = EPISODE - 1
    state = state.replace(info={**state.info, "steps": jnp.asarray(steps)})
    action = 0.1 * jnp.ones((BATCH, env.num_agents, env.action_size))

    got = jax.jit(env.step)(state, action)
    want = jax.jit(lambda s, a: _reference_step(env, s, a))(state, action)
    for a, b in zip(jax.tree_util.tree_leaves(got), jax.tree_util.tree_leaves(want), strict=True):
        # Same values; separately compiled programs may round the last ulp differently.
        np.testing.assert_allclose(np.asarray(a), np.asarray(b), rtol=1e-6, atol=1e-7)
    ended = np.asarray(got.done) > 0
    assert ended.sum() == ending
    np.testing.assert_array_equal(np.asarray(got.info["steps"])[ended], 0.0)  # restarted
    np.testing.assert_array_equal(np.asarray(got.info["steps"])[~ended], 4.0)  # carried on
    np.testing.assert_array_equal(np.asarray(got.info["episode_length"])[ended], EPISODE)
    moved = np.asarray(got.info["pos"]) != np.asarray(state.info["pos"])
    assert moved[~ended].all()
