"""Losses, GAE and the advantage filter against hand-computed numbers."""

import jax
import jax.numpy as jnp
import numpy as np
from jax.scipy.stats import norm

from multilift.train import losses
from multilift.train.networks import gaussian_entropy, gaussian_log_prob


def test_gae_with_done_and_truncation():
    # T = 3, B = 2 (env 0: failure at t=1, time-out at t=2; env 1: no episode end), N = 2.
    rewards = jnp.array([[1.0, 1.0], [2.0, 1.0], [3.0, 1.0]])
    values = jnp.array([
        [[0.5, 1.0], [0.0, 0.0]],
        [[0.2, 0.4], [0.0, 0.0]],
        [[0.3, 0.6], [0.0, 0.0]],
    ])
    dones = jnp.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0]])
    truncation = jnp.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0]])
    # Only env 0 at t=2 is a time-out; the other entries must be ignored.
    truncation_values = jnp.full((3, 2, 2), 100.0).at[2, 0].set(jnp.array([2.0, 4.0]))
    bootstrap = jnp.array([[9.0, 9.0], [10.0, 0.0]])  # env 0's is cut by the done at t=2

    adv, ret = losses.compute_gae(rewards, values, bootstrap, dones, truncation,
                                  truncation_values, discount=0.9, gae_lambda=0.8)

    # Env 0, agent 0: A2 = 3 + .9*2 - .3 = 4.5; A1 = 2 - .2 = 1.8 (done cuts t=2);
    # A0 = 1 + .9*.2 - .5 + .72*1.8 = 1.976. Agent 1: 3 + .9*4 - .6 = 6; 1.6; 0.36 + .72*1.6.
    # Env 1, agent 0: A2 = 1 + .9*10 = 10; A1 = 1 + .72*10 = 8.2; A0 = 1 + .72*8.2 = 6.904.
    # Env 1, agent 1 (bootstrap 0): 1; 1.72; 2.2384.
    expected = np.array([
        [[1.976, 1.512], [6.904, 2.2384]],
        [[1.8, 1.6], [8.2, 1.72]],
        [[4.5, 6.0], [10.0, 1.0]],
    ])
    np.testing.assert_allclose(adv, expected, rtol=1e-6)
    np.testing.assert_allclose(ret, expected + np.asarray(values), rtol=1e-6)


def test_policy_loss_ratio_is_per_agent():
    # One step, two agents sharing advantage 1: ratios 1.5 and 0.5, clip 0.2.
    old = jnp.log(jnp.array([[0.2, 0.4]]))
    new = old + jnp.log(jnp.array([[1.5, 0.5]]))
    adv = jnp.ones((1, 2))
    loss, stats = losses.policy_loss(new, old, adv, clip_ratio=0.2)
    # Per agent: min(1.5, 1.2) = 1.2 and min(0.5, 0.8) = 0.5 -> -(1.2 + 0.5) / 2.
    np.testing.assert_allclose(loss, -0.85, rtol=1e-6)
    np.testing.assert_allclose(stats["clip_fraction"], 1.0)
    kl = np.mean([0.5 - np.log(1.5), -0.5 - np.log(0.5)])
    np.testing.assert_allclose(stats["approx_kl"], kl, rtol=1e-5)

    # A joint-action ratio (product 0.75, inside the clip) would give -0.75 instead.
    joint_ratio = jnp.exp(jnp.sum(new - old))
    joint = -jnp.minimum(joint_ratio, jnp.clip(joint_ratio, 0.8, 1.2))
    np.testing.assert_allclose(joint, -0.75, rtol=1e-6)
    assert abs(float(loss) - float(joint)) > 0.05


def test_value_loss_clips_the_update():
    old = jnp.zeros(3)
    values = jnp.array([0.5, -0.05, 0.3])
    returns = jnp.array([1.0, 1.0, -1.0])
    loss = losses.value_loss(values, old, returns, clip_value=0.1)
    # Clipped predictions 0.1, -0.05, 0.1.
    np.testing.assert_allclose(loss, (0.81 + 1.05**2 + 1.1**2) / 3, rtol=1e-6)
    grad = jax.grad(losses.value_loss)(values, old, returns, 0.1)
    np.testing.assert_allclose(grad, [0.0, -2 * 1.05 / 3, 0.0], rtol=1e-6)


def test_advantage_filter_keeps_top_magnitudes():
    adv = jax.random.normal(jax.random.PRNGKey(0), (101,))
    kept = np.asarray(losses.advantage_filter_indices(adv, 0.5))
    assert len(kept) == len(set(kept)) == 101 - 50
    dropped = np.setdiff1d(np.arange(101), kept)
    assert np.abs(adv)[kept].min() >= np.abs(adv)[dropped].max()
    np.testing.assert_array_equal(losses.advantage_filter_indices(adv, 0.0), np.arange(101))
    assert len(losses.advantage_filter_indices(jnp.ones(10), 0.35)) == 7  # ties: exact count


def test_filtered_policy_loss_averages_the_kept_samples():
    # Advantages 1, -2, 100, 0.5 with ratio 1: dropping half keeps -2 and 100 -> -(98 / 2).
    adv = jnp.array([1.0, -2.0, 100.0, 0.5])
    kept = losses.advantage_filter_indices(adv, 0.5)
    logp = jnp.zeros(4)
    loss, _ = losses.policy_loss(logp[kept], logp[kept], adv[kept], clip_ratio=0.2)
    np.testing.assert_allclose(loss, -49.0)


def test_gaussian_helpers_match_scipy():
    mean = jnp.array([[0.1, -0.3], [0.5, 0.0]])
    log_std = jnp.array([-0.5, 0.2])
    x = jnp.array([[0.0, 0.4], [-1.0, 2.0]])
    expected = norm.logpdf(x, mean, jnp.exp(log_std)).sum(-1)
    np.testing.assert_allclose(gaussian_log_prob(mean, log_std, x), expected, rtol=1e-5)
    np.testing.assert_allclose(
        gaussian_entropy(log_std), np.sum(0.5 * np.log(2 * np.pi * np.e) + log_std), rtol=1e-6
    )


def test_explained_variance():
    targets = jnp.array([1.0, 2.0, 3.0])
    np.testing.assert_allclose(losses.explained_variance(targets, targets), 1.0)
    np.testing.assert_allclose(losses.explained_variance(jnp.zeros(3) + 2.0, targets), 0.0)
