"""Rotor model: allocation, thrust map, first-order speed dynamics."""

import math

import jax
import numpy as np
import pytest

from multilift.control import MavParams
from multilift.control.rotor import (
    allocation_matrix,
    body_wrench,
    rotor_speed_step,
    rotor_thrusts,
    speed_command_from_wrench,
)


def test_allocation_entries_for_front_left_rotor(params):
    arm_xy = 0.106 / math.sqrt(2.0)  # rotor 0 sits at (+arm_xy, +arm_xy)
    np.testing.assert_allclose(
        allocation_matrix(params)[:, 0], [1.0, arm_xy, -arm_xy, 0.022], rtol=1e-12
    )
    np.testing.assert_allclose(allocation_matrix(params).sum(axis=1), [4.0, 0.0, 0.0, 0.0])


def test_wrench_round_trip_inside_limits(params):
    rng = np.random.default_rng(0)
    forces = rng.uniform(params.thrust_min_n * 1.01, params.thrust_max_n * 0.99, (64, 4))
    wrench = forces @ allocation_matrix(params).T
    with jax.enable_x64(True):
        speed = speed_command_from_wrench(wrench[:, 0], wrench[:, 1:], params)
        thrust, torque = body_wrench(speed, params)
    np.testing.assert_allclose(thrust, wrench[:, 0], rtol=1e-6)
    np.testing.assert_allclose(torque, wrench[:, 1:], rtol=1e-6, atol=1e-12)


def test_speed_command_clips_to_rotor_limits(params):
    speed = speed_command_from_wrench(np.array([100.0, 0.0]), np.zeros((2, 3)), params)
    max_speed = math.sqrt(params.thrust_max_n / params.thrust_coeff_n_s2)
    np.testing.assert_allclose(speed[0], max_speed, rtol=1e-6)
    np.testing.assert_allclose(speed[1], params.speed_min_rad_s, rtol=1e-6)


def test_rotor_thrusts_quadratic_and_saturated(params):
    thrust = rotor_thrusts(np.array([0.0, 1000.0, 2800.0, -1000.0]), params)
    np.testing.assert_allclose(thrust, [0.0, 1.5625, 6.25, 1.5625], rtol=1e-6)


def test_rotor_speed_step_first_order_response():
    p = MavParams(dt_s=0.0033)  # tau = 10 dt exactly
    speed = np.full(4, 500.0)
    for _ in range(10):
        speed = rotor_speed_step(speed, np.full(4, 1500.0), p)
    np.testing.assert_allclose((speed - 500.0) / 1000.0, 1.0 - math.exp(-1.0), rtol=1e-5)
    assert (speed - 500.0)[0] / 1000.0 == pytest.approx(0.632, abs=1e-3)


def test_rotor_speed_step_clips_command(params):
    speed = np.array([1000.0, 1000.0, 2800.0, 150.0])
    for _ in range(2000):
        speed = rotor_speed_step(speed, np.array([5000.0, 0.0, 1e4, -1e4]), params)
    np.testing.assert_allclose(speed, [2800.0, 150.0, 2800.0, 150.0], rtol=1e-5)
