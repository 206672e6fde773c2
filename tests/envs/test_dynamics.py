"""Closed-loop behaviour of the env: stable hover from perturbed starts, time-out and auto-reset."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from multilift.envs import make_env
from multilift.envs.wrappers import TrainingEnv
from tests.conftest import fast_compile, quick_jit

EPISODE = 60  # policy steps


@pytest.fixture(scope="module")
def rollout():
    """60 + 1 zero-action steps of 2 envs from perturbed cable angles, compiled once."""
    env = TrainingEnv(make_env(team=3), episode_steps=EPISODE)
    # Everything jitted (an eager MJX reset dispatches thousands of ops) and compiled fast.
    with fast_compile():
        state = jax.jit(env.reset)(jax.random.split(jax.random.PRNGKey(3), 2))
    q = state.pipeline_state.qpos
    hinge = np.arange(7, q.shape[1])  # every joint after the load's free joint
    noise = 0.1 * jax.random.normal(jax.random.PRNGKey(4), (2, hinge.size))
    is_quat = np.zeros(q.shape[1], bool)
    for a in env.idx.mav_qpos:
        is_quat[a : a + 4] = True
    q = q.at[:, hinge].add(jnp.where(is_quat[hinge], 0.0, noise))
    with fast_compile():
        pipeline = jax.jit(jax.vmap(env.pipeline_init))(
            q, jnp.zeros_like(state.pipeline_state.qvel))
    state = state.replace(pipeline_state=pipeline)
    zero = jnp.zeros((2, env.num_agents, env.action_size))

    def run(s):
        def body(carry, _):
            nxt = env.step(carry, zero)
            return nxt, (nxt.done, nxt.info["truncation"], nxt.info["episode_length"],
                         nxt.pipeline_state.xmat[:, env.idx.mav_bodies, 2, 2],
                         nxt.pipeline_state.xpos[:, env.idx.load_body])
        return jax.lax.scan(body, s, None, length=EPISODE + 1)

    final, trace = quick_jit(run, state)(state)
    return env, state, final, [np.asarray(x) for x in trace]


def test_hover_from_perturbed_start_is_stable(rollout):
    _, start, _, (done, _, _, mav_up, load_pos) = rollout
    assert not done[: EPISODE - 1].any()
    assert np.all(np.isfinite(load_pos))
    assert mav_up[: EPISODE - 1].min() > np.cos(np.deg2rad(30))  # MAVs stay within 30 deg
    drop = np.asarray(start.pipeline_state.xpos[:, 1, 2]) - load_pos[EPISODE - 2, :, 2]
    assert np.all(np.abs(drop) < 0.3)


def test_time_out_truncates_and_resets(rollout):
    _, start, final, (done, truncation, length, _, load_pos) = rollout
    assert done[EPISODE - 1].all() and truncation[EPISODE - 1].all()
    assert (length[EPISODE - 1] == EPISODE).all()
    assert (np.asarray(final.info["steps"]) == 1).all()  # one step into the new episode
    # The step that timed out returns the first state of a fresh spawn, not the old episode's.
    assert np.abs(load_pos[EPISODE - 1] - load_pos[EPISODE - 2]).max() > 1e-2
    assert np.abs(load_pos[EPISODE] - load_pos[EPISODE - 1]).max() < 1e-2
