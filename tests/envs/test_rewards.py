"""Reward terms against hand-computed values."""

import jax.numpy as jnp
import numpy as np
import pytest

from multilift.envs.config import RewardWeights
from multilift.envs.rewards import (
    WEIGHT_NAMES,
    downwash_distance,
    reward_terms,
    thrust_plane_intersection,
    weight_vector,
)
from multilift.sim.rotations import quat_from_euler


def test_thrust_axis_meets_load_plane_where_expected():
    # MAV 1 m above a level load, thrust axis tilted 45 deg about y: the axis line crosses the
    # plane z = 0 one metre to the side of the MAV's foot point.
    mav = jnp.array([[0.5, 0.0, 1.0]])
    axis = jnp.array([[np.sqrt(0.5), 0.0, np.sqrt(0.5)]])
    hit = thrust_plane_intersection(mav, axis, jnp.zeros(3), jnp.array([0.0, 0.0, 1.0]))
    np.testing.assert_allclose(hit, [[-0.5, 0.0, 0.0]], atol=1e-6)
    two = jnp.concatenate([mav, jnp.array([[2.0, 0.0, 1.0]])])
    axes = jnp.concatenate([axis, jnp.array([[0.0, 0.0, 1.0]])])
    d = downwash_distance(two, axes, jnp.zeros(3), jnp.array([0.0, 0.0, 1.0]))
    assert float(d) == pytest.approx(0.5, abs=1e-6)  # min(0.5, 2.0)


def test_reward_terms_hand_computed():
    w = RewardWeights()
    n = 2
    goal_quat = quat_from_euler(0.0, 0.0, 0.5)  # 0.5 rad away from identity
    action = jnp.array([[0.2, 0.0, 0.0], [0.0, 0.0, 0.4]])
    rates = jnp.array([[0.3, 0.0, 0.0], [0.0, 0.4, 0.0]])
    thrust = jnp.array([[1.0, 2.0, 3.125, 1.0], [0.5, 0.5, 0.5, 0.5]])
    dt = 0.01
    terms = reward_terms(
        load_pos=jnp.zeros(3), load_quat=jnp.array([1.0, 0, 0, 0]),
        load_normal=jnp.array([0.0, 0.0, 1.0]), goal_pos=jnp.array([0.3, 0.4, 0.0]),
        goal_quat=goal_quat, mav_pos=jnp.array([[1.0, 0.0, 1.0], [-1.0, 0.0, 1.0]]),
        thrust_axis=jnp.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0]]), action=action,
        prev_action=jnp.zeros((n, 3)), body_rate_cmd=rates, rotor_thrust=thrust,
        thrust_max_n=6.25, weights=weight_vector(w), dt=dt,
    )
    expected = {
        "pos": 1.5 * np.exp(-1.5 * 0.5),
        "ori": 1.5 * np.exp(-1.5 * 0.5),
        "down": 0.5 * (1 - np.exp(-3.0 * 1.0)),
        "act": 0.5 * np.exp(-(0.1**2 + 0.2**2)),
        "br": 0.5 * np.exp(-np.sqrt(0.15**2 + 0.2**2)),
        "thrust": 0.5 * np.exp(-0.5),
    }
    for name, value in expected.items():
        assert float(terms[name]) == pytest.approx(value * dt, rel=1e-5), name


def test_weight_vector_follows_the_names():
    w = RewardWeights(ori_sharpness=2.25, thrust_scale=0.75)
    vector = weight_vector(w)
    assert vector.dtype == np.float32 and vector.shape == (9,)
    assert dict(zip(WEIGHT_NAMES, vector.tolist(), strict=True)) == {
        "pos_scale": 1.5, "pos_sharpness": 1.5, "ori_scale": 1.5, "ori_sharpness": 2.25,
        "down_scale": 0.5, "down_sharpness": 3.0, "act_scale": 0.5, "br_scale": 0.5,
        "thrust_scale": 0.75}


def test_negative_weight_rejected():
    with pytest.raises(ValueError, match="reward.pos_scale"):
        RewardWeights(pos_scale=-1.0)
