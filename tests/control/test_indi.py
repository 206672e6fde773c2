"""Synchronous filters, INDI rate loop and f_ext estimation against constant disturbances."""

import math

import jax.numpy as jnp
import numpy as np
import pytest

from multilift.control import Command, make_action_space
from multilift.control.filters import lowpass, lowpass_coeff
from multilift.control.indi import indi_torque
from multilift.control.rotor import body_wrench, speed_command_from_wrench


def test_lowpass_coeff_hand_computed():
    # 1 - exp(-2 pi 12 / 300) = 1 - exp(-0.251327) = 1 - 0.777768
    assert lowpass_coeff(12.0, 1.0 / 300.0) == pytest.approx(0.222232, abs=1e-6)


def test_lowpass_step_matches_continuous_first_order():
    coeff, dt = lowpass_coeff(12.0, 1.0 / 300.0), 1.0 / 300.0
    y = jnp.zeros(())
    for n in range(1, 31):
        y = lowpass(y, 1.0, coeff)
        np.testing.assert_allclose(y, 1.0 - math.exp(-2.0 * math.pi * 12.0 * n * dt), rtol=1e-5)


def test_indi_torque_is_filtered_torque_plus_inertia_times_missing_acceleration(params):
    speed = jnp.array([900.0, 1000.0, 1100.0, 950.0])
    gyro_prev, gyro_now = jnp.array([0.1, -0.2, 0.0]), jnp.array([0.11, -0.2, 0.01])
    rate_ref, gyro = jnp.array([0.5, 0.0, 0.0]), jnp.array([0.2, 0.1, 0.0])
    torque = indi_torque(rate_ref, gyro, gyro_now, gyro_prev, speed, params)
    alpha_des = np.array(params.rate_gain) * np.array([0.3, -0.1, 0.0])
    alpha_filt = np.array([0.01, 0.0, 0.01]) / params.dt_s
    expected = body_wrench(speed, params)[1] + np.array(params.inertia_kg_m2) * (
        alpha_des - alpha_filt
    )
    np.testing.assert_allclose(torque, expected, rtol=1e-5, atol=1e-7)


def _ndi_rate_loop(ctbr, p):
    """Reference non-incremental rate loop: tau = J K (w_ref - w) + w x J w (same gains)."""
    inertia, gain = jnp.asarray(p.inertia_kg_m2), jnp.asarray(p.rate_gain)

    def command(action, meas, state):
        thrust, rate_ref = ctbr.references(jnp.clip(action, -1.0, 1.0), meas, state)
        w = meas.ang_vel_body
        torque = inertia * gain * (rate_ref - w) + jnp.cross(w, inertia * w)
        return Command(speed_command_from_wrench(thrust, torque, p), rate_ref, thrust), state

    return command


def test_indi_rejects_constant_torque_where_ndi_does_not(sim, params):
    ctbr = make_action_space("ctbr", params)
    hover = params.mass_kg * params.gravity_m_s2 / (2.0 * params.thrust_max_n) - 1.0
    action = np.array([hover, 0.0, 0.0, 0.0])
    errors = {}
    for name, controller in (("indi", ctbr), ("ndi", _ndi_rate_loop(ctbr, params))):
        run = sim.run(controller, action, 1.5, torque_body=(0.05, 0.0, 0.0), disturbance_from_s=0.5)
        errors[name] = np.abs(run["omega"] - run["rate_cmd"])[-150:].max()
    assert errors["indi"] < 0.02  # rad/s, last 0.5 s
    assert errors["ndi"] > 1.0  # 0.05 / (J_x K) = 1.9 rad/s
    assert errors["ndi"] > 50.0 * errors["indi"]


def test_fext_estimate_rejects_constant_force(sim, params):
    pull = (3.0, 0.0, 0.0)  # N, like a cable
    accel = {}
    for compensate in (True, False):
        acc = make_action_space("acc", params, compensate_disturbance=compensate)
        run = sim.run(acc, np.zeros(3), 2.0, force_world=pull, disturbance_from_s=0.5, yaw_rad=-1.2)
        accel[compensate] = np.abs(run["acc"][-150:].mean(axis=0))
    assert accel[True].max() < 0.05  # m/s^2
    np.testing.assert_allclose(accel[False][0], 3.0 / params.mass_kg, rtol=0.02)
