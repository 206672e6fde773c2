"""TrainingEnv's auto-reset: the sliced reset path gives exactly the whole-batch reset; the
batched CPU step stays clear of jaxlib's thread-pool deadlock (issue 2)."""

import subprocess
import sys
from pathlib import Path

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


def _ending_on_next_step(env, state, count, seed):
    """`state` with `count` envs (spread out) at the step before their time limit."""
    steps = np.full(BATCH, 3.0, np.float32)
    steps[np.random.default_rng(seed).permutation(BATCH)[:count]] = EPISODE - 1
    return state.replace(info={**state.info, "steps": jnp.asarray(steps)})


@pytest.mark.parametrize("ending", [0, 1, BATCH // RESET_SLICE_DIVISOR,
                                    BATCH // RESET_SLICE_DIVISOR + 1, BATCH])
def test_sliced_reset_equals_whole_batch_reset(ending):
    env = make_toy_env(episode_steps=EPISODE)
    # `ending` envs (spread out by a permutation) reach their time limit on this step.
    state = _ending_on_next_step(env, env.reset(jax.random.split(jax.random.PRNGKey(0), BATCH)),
                                 ending, 1)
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


def test_a_step_vmapped_over_seeds_branches_once_and_is_each_seeds_own():
    """Seeds vmapped as one program: one seed needs the whole-batch reset (all its envs end),
    the other the slice (one ends). The step keeps one branch point for both (a batched
    predicate would make XLA compute both resets of every seed on every step) and gives each
    seed the state its own step gives it."""
    env = make_toy_env(episode_steps=EPISODE)
    keys = jax.random.split(jax.random.PRNGKey(0), 2 * BATCH).reshape(2, BATCH, 2)
    states = [_ending_on_next_step(env, env.reset(k), n, i)
              for i, (k, n) in enumerate(zip(keys, (BATCH, 1), strict=True))]
    action = 0.1 * jnp.ones((BATCH, env.num_agents, env.action_size))
    stacked = jax.tree_util.tree_map(lambda *x: jnp.stack(x), *states)
    seeds_step = jax.jit(jax.vmap(env.step, in_axes=(0, None)))
    assert "stablehlo.case" in seeds_step.lower(stacked, action).as_text()

    together = seeds_step(stacked, action)
    for i, state in enumerate(states):
        alone = jax.jit(env.step)(state, action)
        got = jax.tree_util.tree_map(lambda x, i=i: x[i], together)
        for a, b in zip(jax.tree_util.tree_leaves(got), jax.tree_util.tree_leaves(alone),
                        strict=True):
            np.testing.assert_allclose(np.asarray(a), np.asarray(b), rtol=1e-6, atol=1e-7)
    assert [int(np.sum(np.asarray(together.done[i]) > 0)) for i in (0, 1)] == [BATCH, 1]


@pytest.fixture(scope="module")
def weighted_steps(key):
    """The 2-MAV env at the paper's reward weights and with pos_scale doubled, and the text of
    each one's lowered batched step (auto-reset included)."""
    from multilift.envs import make_env
    from multilift.envs.wrappers import TrainingEnv

    envs = [make_env(team=2, history=1, reward=r) for r in ({}, {"pos_scale": 3.0})]
    batched = [TrainingEnv(e, EPISODE) for e in envs]
    state = jax.eval_shape(batched[0].reset, jax.random.split(key, 4))
    action = jax.ShapeDtypeStruct((4, 2, envs[0].action_size), jnp.float32)
    return envs, [jax.jit(e.step).lower(state, action).as_text() for e in batched]


def test_reward_weights_are_data_of_the_compiled_step(key, weighted_steps):
    """Tasks differing only in a weight lower to one batched step (auto-reset included); one
    compiled env step given either task's weights scales exactly that term: the paper's
    pos_scale 1.5 doubled doubles reward/pos and leaves the other five terms alone."""
    from tests.conftest import quick_jit

    envs, lowered = weighted_steps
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


@pytest.mark.skipif(jax.default_backend() != "cpu", reason="XLA:CPU only")
def test_cpu_step_calls_no_lapack(weighted_steps):
    """The batched CPU step (physics and auto-reset) factors no matrix with LAPACK: jaxlib 0.10's
    batched Cholesky blocks a pool thread on its own pool tasks, and two at once hung the N = 4
    step at 64 envs forever (issue 2; multilift/sim/physics.py). With MJX's dense mass matrix
    this step calls lapack_spotrf_ffi and lapack_strsm_ffi."""
    assert "lapack_" not in weighted_steps[1][0]


@pytest.mark.slow
def test_four_mav_scan_at_64_envs_returns_on_cpu():
    """Issue 2's reproduction, in a child process so that a hang fails at the timeout: 20 scanned
    steps of the N = 4 TrainingEnv at 64 envs (~100 s of compile on the 2-core CPU)."""
    code = "from multilift.bench import env_steps_per_s as f; print(f(4, 64, 20, 1))"
    proc = subprocess.run([sys.executable, "-c", code], cwd=Path(__file__).parents[2],
                          capture_output=True, text=True, timeout=400)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert float(proc.stdout.split()[-1]) > 0.0
