"""Action-space adapters: contract, step tracking on the MuJoCo MAV, registry errors."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from multilift.control import (
    ACTION_SPACES,
    MavParams,
    Measurement,
    init_controller_state,
    make_action_space,
)
from multilift.control.acceleration import tilt_rate_reference
from multilift.control.adapters import AccelerationChain


def _hover_measurement(params, batch):
    return Measurement(
        rot=jnp.broadcast_to(jnp.eye(3), (batch, 3, 3)),
        vel_world=jnp.zeros((batch, 3)),
        ang_vel_body=jnp.zeros((batch, 3)),
        specific_force_body=jnp.broadcast_to(
            jnp.array([0.0, 0.0, params.gravity_m_s2]), (batch, 3)
        ),
        rotor_speed=jnp.full((batch, 4), params.hover_speed_rad_s),
    )


@pytest.mark.parametrize("name", sorted(ACTION_SPACES))
def test_contract_batched_jit(name, params):
    space = make_action_space(name, params)
    meas = _hover_measurement(params, 3)
    state = init_controller_state(params, (3,), meas)
    action = jax.random.uniform(jax.random.key(0), (3, space.action_size), minval=-2, maxval=2)
    command, new_state = jax.jit(space.command)(action, meas, state)
    assert command.speed_cmd.shape == (3, 4)
    assert command.body_rate_cmd.shape == (3, 3)
    assert command.thrust_cmd.shape == (3,)
    assert jax.tree.map(jnp.shape, new_state) == jax.tree.map(jnp.shape, state)
    assert all(bool(jnp.isfinite(x).all()) for x in jax.tree.leaves((command, new_state)))
    single, _ = space.command(
        action[1], jax.tree.map(lambda x: x[1], meas), jax.tree.map(lambda x: x[1], state)
    )
    np.testing.assert_allclose(command.speed_cmd[1], single.speed_cmd, rtol=1e-5)


def test_zero_action_is_hover_for_acceleration_chain(params):
    meas = _hover_measurement(params, 1)
    state = init_controller_state(params, (1,))
    for name in ("accbr", "acc", "vel"):
        command, _ = jax.jit(make_action_space(name, params).command)(
            jnp.zeros((1, ACTION_SPACES[name].action_size)), meas, state
        )
        np.testing.assert_allclose(command.speed_cmd, meas.rotor_speed, rtol=1e-5)


def test_tilt_rate_reference_hand_computed(params):
    angle = 0.3
    z_des = jnp.array([0.0, -np.sin(angle), np.cos(angle)])  # z turned by +angle about x
    rate = tilt_rate_reference(jnp.eye(3), z_des, params)
    np.testing.assert_allclose(rate, [params.attitude_gain * angle, 0.0, 0.0], atol=1e-6)


def _settling_time(t, signal, target, tol, t0):
    outside = np.nonzero(np.abs(signal - target) > tol)[0]
    return t[outside[-1]] - t0 if outside.size else 0.0


def test_hover_holds_altitude_from_zero_action(sim):
    for name in ("accbr", "acc", "vel"):
        space = make_action_space(name, sim.params)
        run = sim.run(space, np.zeros(space.action_size), 3.0)
        assert np.abs(run["pos"] - run["pos"][0]).max() < 0.01, name


def test_acc_step_settles_within_10_percent_in_1_s(sim):
    acc = make_action_space("acc", sim.params)
    run = sim.run(acc, lambda t: np.array([0.4, 0.0, 0.0]) * (t >= 0.1), 1.5, yaw_rad=0.7)
    target = 2.0 * (run["t"] >= 0.1)
    settle = _settling_time(run["t"], run["acc"][:, 0], target, 0.2, 0.1)
    assert settle < 1.0
    assert run["acc"][:, 0].max() < 2.2
    assert np.abs(run["acc"][-30:, 1:]).max() < 0.05


def test_vel_step_settles_within_0p1(sim):
    vel = make_action_space("vel", sim.params)
    run = sim.run(vel, lambda t: np.array([0.5, 0.0, 0.0]) * (t >= 0.1), 2.5)
    settle = _settling_time(run["t"], run["vel"][:, 0], 1.0 * (run["t"] >= 0.1), 0.1, 0.1)
    assert settle < 1.5
    assert run["vel"][:, 0].max() < 1.1
    assert abs(run["vel"][-1, 0] - 1.0) < 0.01


def test_ctbr_tracks_body_rate_step(sim):
    p = sim.params
    hover = p.mass_kg * p.gravity_m_s2 / (2.0 * p.thrust_max_n) - 1.0
    ctbr = make_action_space("ctbr", p)
    run = sim.run(ctbr, lambda t: np.array([hover, 0.0, -0.5 * (t >= 0.1), 0.0]), 0.6)
    pitch_rate = run["omega"][:, 1]
    settle = _settling_time(run["t"], pitch_rate, -1.5 * (run["t"] >= 0.1), 0.15, 0.1)
    assert settle < 0.25
    assert pitch_rate.min() > -1.5 * 1.1
    assert np.abs(run["omega"][:, [0, 2]]).max() < 0.01


def test_accbr_tracks_acceleration_and_rate_feedforward(sim):
    accbr = make_action_space("accbr", sim.params)
    step = sim.run(accbr, lambda t: np.array([0.0, 0.4, 0.0, 0.0, 0.0]) * (t >= 0.1), 1.5)
    settle = _settling_time(step["t"], step["acc"][:, 1], 2.0 * (step["t"] >= 0.1), 0.2, 0.1)
    assert settle < 1.0
    pulse = sim.run(accbr, lambda t: np.array([0.0, 0.0, 0.0, 0.3, 0.0]) * (t < 0.2), 1.5)
    roll_rate = pulse["omega"][:, 0]
    assert roll_rate[:60].max() > 0.5  # the 0.9 rad/s feed-forward rolls the MAV
    assert np.abs(pulse["omega"][:, 1:]).max() < 0.01
    assert abs(pulse["rot"][-1, 2, 2] - 1.0) < 1e-3  # tilt loop levels it again
    assert np.abs(pulse["acc"][-30:]).max() < 0.1


def test_unknown_action_space_raises():
    with pytest.raises(ValueError) as info:
        make_action_space("foo")
    assert str(info.value) == "action_space='foo' is not one of ['acc', 'accbr', 'ctbr', 'vel']"


def test_unknown_or_mistyped_scale_is_refused_by_name():
    with pytest.raises(ValueError) as info:
        make_action_space("vel", acc_scale_m_s2=5.0)
    assert str(info.value) == ("unknown action_space.scales key(s) ['acc_scale_m_s2']; "
                               "allowed: ['compensate_disturbance', 'vel_scale_m_s']")
    with pytest.raises(ValueError, match="action_space.scales.vel_scale_m_s='2' must be a num"):
        make_action_space("vel", vel_scale_m_s="2")


def test_invalid_params_raise_naming_field():
    with pytest.raises(ValueError, match="mass_kg"):
        MavParams(mass_kg=-1)
    with pytest.raises(ValueError, match="rate_gain"):
        MavParams(rate_gain=(16.0, 0.0, 8.0))


def test_commanded_rates_are_the_rate_part_of_the_action(params):
    """r_br's omega: ACCBR's p, q (yaw 0) and CTBR's p, q, r at 3 rad/s full scale, clipped;
    nothing for ACC and VEL, whatever their acceleration or velocity command."""
    expected = {
        "accbr": ([0.1, -0.4, 0.9, 0.5, -2.0], [1.5, -3.0, 0.0]),
        "ctbr": ([0.2, 0.5, -0.25, 1.0], [1.5, -0.75, 3.0]),
        "acc": ([0.3, -0.6, 0.9], [0.0, 0.0, 0.0]),
        "vel": ([1.0, 1.0, -1.0], [0.0, 0.0, 0.0]),
    }
    for name, (action, rates) in expected.items():
        got = make_action_space(name, params).commanded_rates(jnp.array([action, action]))
        np.testing.assert_allclose(got, [rates, rates], rtol=1e-6, err_msg=name)


def test_pd_action_is_the_pd_law_in_each_spaces_own_units(params):
    """kp = 4, kd = 3 on an error of 0.5 m (x) and 0.2 m/s (y): ACCBR and ACC ask for the
    acceleration (2.0, -0.6, 0) m/s^2 at 5 m/s^2 full scale, VEL for the velocity kp/kd * 0.5 m
    at 2 m/s; entries past the reference stay 0 and a large error saturates at 1. CTBR has no
    acceleration or velocity reference: it is no AccelerationChain (the harness refuses it)."""
    error, vel = jnp.array([[0.5, 0.0, 0.0], [9.0, 0.0, 0.0]]), jnp.array([[0.0, 0.2, 0.0]] * 2)
    expected = {"accbr": [0.4, -0.12, 0.0, 0.0, 0.0], "acc": [0.4, -0.12, 0.0],
                "vel": [4.0 / 3.0 * 0.5 / 2.0, 0.0, 0.0]}
    for name, first in expected.items():
        action = np.asarray(make_action_space(name, params).pd_action(error, vel, 4.0, 3.0))
        assert action.shape == (2, ACTION_SPACES[name].action_size)
        np.testing.assert_allclose(action[0], first, atol=1e-6)
        assert action[1, 0] == 1.0
    assert not isinstance(make_action_space("ctbr", params), AccelerationChain)
