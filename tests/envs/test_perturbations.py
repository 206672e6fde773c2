"""Each perturbation measurably acts, by the configured amount."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from multilift.envs import make_env
from multilift.envs.config import Perturbations
from multilift.envs.kinematics import read_kinematics
from multilift.envs.perturbations import delay, gust_step, noisy_kinematics, quadratic_drag
from tests.conftest import quick_jit
from tests.envs.test_terminations import nominal

STEPS = 8


def test_pose_noise_has_the_configured_std():
    p = Perturbations(pos_noise_m=0.02, att_noise_rad=0.05, vel_noise_m_s=0.1)
    k = nominal()
    sample = jax.jit(jax.vmap(lambda key: noisy_kinematics(key, k, p)))(
        jax.random.split(jax.random.PRNGKey(0), 4000))
    assert np.std(np.asarray(sample.mav_pos - k.mav_pos)) == pytest.approx(0.02, rel=0.05)
    assert np.std(np.asarray(sample.load_vel - k.load_vel)) == pytest.approx(0.1, rel=0.05)
    # Small rotations: the skew part of R_noisy R^T holds the rotation vector.
    d = np.asarray(sample.load_rot) @ np.asarray(k.load_rot).T
    rv = 0.5 * np.stack([d[:, 2, 1] - d[:, 1, 2], d[:, 0, 2] - d[:, 2, 0],
                         d[:, 1, 0] - d[:, 0, 1]], -1)
    assert np.std(rv) == pytest.approx(0.05, rel=0.05)


def test_drag_opposes_relative_velocity_quadratically():
    f = quadratic_drag(jnp.array([[2.0, 0.0, 0.0]]), jnp.array([0.5, 0.0, 0.0]), 0.1)
    np.testing.assert_allclose(f, [[-0.1 * 1.5 * 1.5, 0.0, 0.0]], rtol=1e-6)


def test_gust_is_stationary_with_the_configured_std():
    p = Perturbations(gust_std_m_s=0.4, gust_time_constant_s=0.5)

    def run(key):
        def body(g, k):
            g = gust_step(k, g, p, 0.01)
            return g, g
        return jax.lax.scan(body, jnp.zeros(3), jax.random.split(key, 3000))[1]

    gusts = np.asarray(jax.jit(run)(jax.random.PRNGKey(1)))[500:]
    assert np.std(gusts) == pytest.approx(0.4, rel=0.15)


def test_delay_queue_is_fifo():
    q = jnp.zeros((2, 1))
    popped = []
    for x in (1.0, 2.0, 3.0, 4.0):
        q, out = delay(q, jnp.array([x]))
        popped.append(float(out[0]))
    assert popped == [0.0, 0.0, 1.0, 2.0]
    same, out = delay(jnp.zeros((0, 1)), jnp.array([5.0]))
    assert float(out[0]) == 5.0 and same.shape == (0, 1)


@pytest.fixture(scope="module")
def perturbed_rollout():
    """8 steps with 2-step observation latency, 4-substep command latency, MAV 1 failing."""
    p = dict(obs_latency_steps=2, cmd_latency_substeps=4, failed_mav=1, failure_time_s=0.02,
             mav_drag_coeff=0.05, load_drag_coeff=0.1, wind_mean_m_s=(1.0, 0.0, 0.0))
    env = make_env(team=3, history=1, perturbations=p)
    actions = 0.1 * jnp.arange(1, STEPS + 1)[:, None, None] * jnp.ones((1, 3, env.action_size))

    def run(key):
        state = env.reset(key)

        def body(s, a):
            s = env.step(s, a)
            truth = env._obs_fn(read_kinematics(s.pipeline_state, env.idx), s.info["goal"])
            return s, (s.obs["actor"], truth, s.info["applied_actions"], s.info["rotor_speed"])

        return jax.lax.scan(body, state, actions)[1]

    return actions, [np.asarray(x) for x in jax.jit(run)(jax.random.PRNGKey(0))]


def test_observation_latency_shifts_by_exactly_k_steps(perturbed_rollout):
    _, (obs, truth, _, _) = perturbed_rollout
    np.testing.assert_array_equal(obs[2:], truth[:-2])


def test_command_latency_in_substeps(perturbed_rollout):
    actions, (_, _, applied, _) = perturbed_rollout
    a = np.asarray(actions)
    for t in range(2, STEPS):  # 4 substeps late: [a_{t-2}, a_{t-1}, a_{t-1}]
        np.testing.assert_array_equal(applied[t], np.stack([a[t - 2], a[t - 1], a[t - 1]]))


def test_failed_mav_produces_no_thrust(perturbed_rollout):
    _, (_, _, _, rotor) = perturbed_rollout
    assert np.all(rotor[2:, 1] == 0.0) and np.all(rotor[:, [0, 2]] > 100.0)


def test_bad_perturbation_rejected():
    with pytest.raises(ValueError, match="perturbations.pos_noise_m"):
        Perturbations(pos_noise_m=-0.1)
    with pytest.raises(ValueError, match="perturbations.failed_mav=5"):
        make_env(team=3, perturbations={"failed_mav": 5})


@pytest.mark.slow
def test_finer_physics_step_keeps_control_rate_and_agrees():
    """900 Hz integration under the same 300 Hz control: same policy dt, nearby trajectory.
    Slow (two 30-step programs, 28-51 s on a 2-core CPU with a cold compile cache): no shipped
    preset sets `physics_substeps`."""
    fine = make_env(team=3, history=1, perturbations={"physics_substeps": 3})
    base = make_env(team=3, history=1)
    assert float(fine.sys.opt.timestep) == pytest.approx(1 / 900)
    assert fine.dt == pytest.approx(base.dt) == pytest.approx(0.01)
    zero = jnp.zeros((3, base.action_size))

    def run(env):
        def go(key):
            s = env.reset(key)
            s = jax.lax.fori_loop(0, 30, lambda _, x: env.step(x, zero), s)
            return s.pipeline_state.xpos[env.idx.load_body]
        key = jax.random.PRNGKey(2)
        return np.asarray(quick_jit(go, key)(key))  # two programs run once: compile fast

    a, b = run(fine), run(base)
    assert np.all(np.isfinite(a)) and np.abs(a - b).max() < 0.01
