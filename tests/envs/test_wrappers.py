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



def test_reward_weights_are_data_of_the_compiled_step(key):
    """Tasks differing only in a weight lower to one batched step (auto-reset included); one
    compiled env step given either task's weights scales exactly that term: the paper's
    pos_scale 1.5 doubled doubles reward/pos and leaves the other five terms alone."""
    from multilift.envs import make_env
    from multilift.envs.wrappers import TrainingEnv
    from tests.conftest import quick_jit

    envs = [make_env(team=2, history=1, reward=r) for r in ({}, {"pos_scale": 3.0})]
    batched = [TrainingEnv(e, EPISODE) for e in envs]
    keys = jax.random.split(key, 4)
    state = jax.eval_shape(batched[0].reset, keys)
    action = jax.ShapeDtypeStruct((4, 2, envs[0].action_size), jnp.float32)
    lowered = [jax.jit(e.step).lower(state, action).as_text() for e in batched]
    assert lowered[0] == lowered[1]

    def first_step(k, task):
        s = envs[0].reset(k)
        return envs[0].step(s.replace(info={**s.info, **task}), 0.1 * jnp.ones((2, 5)))

    step = quick_jit(first_step, key, envs[0].task_data)
    paper, doubled = (step(key, e.task_data) for e in envs)
    for term in ("pos", "ori", "down", "act", "br", "thrust"):
        scale = 2.0 if term == "pos" else 1.0
        np.testing.assert_allclose(doubled.metrics[f"reward/{term}"],
                                   scale * paper.metrics[f"reward/{term}"], rtol=1e-6)
    assert float(paper.done) == 0.0 and float(paper.metrics["reward/pos"]) > 1e-4
    assert float(doubled.reward - paper.reward) == pytest.approx(
        float(paper.metrics["reward/pos"]), rel=1e-5)
