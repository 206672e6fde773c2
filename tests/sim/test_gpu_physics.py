"""Physics on an accelerator (skipped on CPU-only hosts): hover holds at "highest" precision."""

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
import pytest
from mujoco import mjx

from multilift.envs import make_env
from multilift.envs.wrappers import TrainingEnv
from multilift.sim.mjcf import _quat_from_z, build_model
from multilift.sim.physics import TeamIndices, physics_step
from multilift.sim.statics import hover_mav_forces_n
from multilift.sim.team import TeamConfig

pytestmark = pytest.mark.skipif(
    jax.devices()[0].platform == "cpu", reason="needs a GPU/TPU jax backend"
)


def test_bare_hover_holds_on_device():
    team = TeamConfig(num_mavs=3)
    model = build_model(team)
    idx = TeamIndices.from_model(model, team)
    force = hover_mav_forces_n(team)
    data = mujoco.MjData(model)
    for i in range(3):
        a = idx.mav_qpos[i]
        data.qpos[a : a + 4] = _quat_from_z(force[i] / np.linalg.norm(force[i]))
    xfrc = np.zeros((model.nbody, 6), np.float32)
    xfrc[idx.mav_bodies, :3] = force
    sys = mjx.put_model(model)
    d = mjx.put_data(model, data).replace(xfrc_applied=jnp.asarray(xfrc))
    q0 = np.asarray(d.qpos)
    d = jax.jit(lambda d: jax.lax.fori_loop(0, 300, lambda _, x: physics_step(sys, x), d))(d)
    q = np.asarray(d.qpos)
    assert np.all(np.isfinite(q))
    assert np.max(np.abs(q - q0)) < 1e-2


@pytest.mark.parametrize("team", [3, 4])
def test_batched_env_stays_finite_on_device(team):
    env = TrainingEnv(make_env(team=team), episode_steps=10**6)
    state = jax.jit(env.reset)(jax.random.split(jax.random.PRNGKey(0), 1024))
    zero = jnp.zeros((1024, team, env.action_size))
    run = jax.jit(lambda s: jax.lax.fori_loop(0, 100, lambda _, x: env.step(x, zero), s))
    state = run(state)
    for leaf in jax.tree_util.tree_leaves((state.obs, state.pipeline_state.qpos)):
        assert np.all(np.isfinite(np.asarray(leaf)))
