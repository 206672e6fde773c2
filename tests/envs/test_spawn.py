"""A reset is a hover: MAVs along their hover forces, controller at that equilibrium, and a zero
command holds every body in place."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from multilift import constants as c
from multilift.control.acceleration import external_force
from multilift.envs import env_config, make_env
from multilift.sim.rotations import rotation_vector
from multilift.sim.statics import hover_mav_forces_n, hover_tensions_n
from tests.conftest import quick_jit

HOLD_S = 3.0
HOLD_M = 0.03  # "a few centimetres"


def _hold(action_space: str, n: int, seed: int = 0):
    """Largest displacement (m) of the load or a MAV over HOLD_S of zero command, and whether
    the episode ended."""
    env = make_env(team=n, action_space=action_space)
    steps = int(round(HOLD_S / env.dt))
    zero = jnp.zeros((n, env.action_size))

    def rollout(key):
        start = env.reset(key)

        def body(s, _):
            s = env.step(s, zero)
            return s, (s.pipeline_state.xpos, s.done)

        _, (xpos, done) = jax.lax.scan(body, start, None, length=steps)
        return start.pipeline_state.xpos, xpos, done

    key = jax.random.PRNGKey(seed)
    x0, xs, done = quick_jit(rollout, key)(key)
    bodies = np.concatenate([[env.idx.load_body], env.idx.mav_bodies])
    moved = np.linalg.norm(np.asarray(xs)[:, bodies] - np.asarray(x0)[bodies], axis=-1)
    return float(moved.max()), bool(np.asarray(done).any())


@pytest.mark.parametrize("action_space,n", [
    ("accbr", 3), pytest.param("acc", 3, marks=pytest.mark.slow),
    pytest.param("accbr", 4, marks=pytest.mark.slow),
])
def test_zero_command_from_the_spawn_holds(action_space, n):
    moved, ended = _hold(action_space, n)
    assert not ended and moved < HOLD_M, moved


@pytest.fixture(scope="module")
def spawned():
    """Resets of 4 MAVs (segmented cables, sampled load mass, random heading) for 3 keys."""
    env = make_env(team=4)
    keys = jax.random.split(jax.random.PRNGKey(5), 3)
    return env, quick_jit(jax.vmap(env.reset), keys)(keys)


def test_spawn_is_the_hover_of_the_sampled_load(spawned):
    env, state = spawned
    team = env.cfg.team
    for b in range(3):
        mass = float(state.info["load_mass_kg"][b])
        load_rot = np.asarray(state.pipeline_state.xmat[b, env.idx.load_body])
        force = hover_mav_forces_n(team, mass) @ load_rot.T  # world frame
        rot = np.asarray(state.pipeline_state.xmat[b, env.idx.mav_bodies])
        axis = force / np.linalg.norm(force, axis=-1, keepdims=True)
        np.testing.assert_allclose(rot[:, :, 2], axis, atol=1e-5)  # thrust axis along the force
        # Heading: the load's, tilted by the shortest rotation (its axis lies in the load's
        # xy plane: no turn about the load's z).
        tilt = rotation_vector(jnp.einsum("ji,njk->nik", load_rot, rot))
        np.testing.assert_allclose(tilt[:, 2], 0.0, atol=1e-5)
        assert np.all(np.linalg.norm(tilt, axis=-1) > 0.1)  # visibly tilted outward
        np.testing.assert_allclose(state.info["prev_thrust_world"][b], force, rtol=1e-5,
                                   atol=1e-5)
        # The controller's external-force estimate is the cable's pull on the MAV at rest.
        ctrl = jax.tree_util.tree_map(lambda x, b=b: x[b], state.info["ctrl"])
        f_ext = external_force(jnp.asarray(rot), ctrl.accel_filt, ctrl.speed_filt, env.mav)
        weight = np.array([0.0, 0.0, team.mav_mass_kg * c.GRAVITY_M_S2])
        np.testing.assert_allclose(f_ext, weight - force, atol=1e-4)
        assert not np.any(ctrl.gyro_filt) and not np.any(ctrl.gyro_filt_prev)
        # Sensed tensions: axial hover tension plus the half cable weight along the cable.
        dirs = team.cable_directions()
        half_cable = team.cable_mass_kg * c.GRAVITY_M_S2 / 2 * dirs[:, 2]
        np.testing.assert_allclose(state.info["tension_n"][b],
                                   hover_tensions_n(team, mass) + half_cable, rtol=1e-4)
    masses = np.asarray(state.info["load_mass_kg"])
    assert np.ptp(masses) > 0.05  # the keys drew different loads: per-mass hover forces


def test_hover_forces_are_affine_in_the_load_mass():
    team = env_config(team=4).team
    f1, f2, f3 = (hover_mav_forces_n(team, m) for m in (1.0, 1.4, 1.8))
    np.testing.assert_allclose(f2, (f1 + f3) / 2, atol=1e-9)
    np.testing.assert_allclose(hover_mav_forces_n(team), f2, atol=1e-9)
    total = (1.4 + 4 * team.mav_mass_kg + 4 * team.cable_mass_kg) * c.GRAVITY_M_S2
    assert f2[:, 2].sum() == pytest.approx(total)


def test_perturbed_starts_only_on_request(spawned):
    env, state = spawned
    assert not np.any(np.asarray(state.pipeline_state.qpos)[:, env.idx.cable_qpos.ravel()])
    tilted = make_env(team=3, sampling={"spawn_perturbation_deg": 10.0})
    key = jax.random.PRNGKey(5)
    start = quick_jit(tilted.reset, key)(key)
    hinges = np.abs(np.asarray(start.pipeline_state.qpos)[tilted.idx.cable_qpos.ravel()])
    assert 0.01 < hinges.max() <= np.deg2rad(10.0) + 1e-6
    rot = np.asarray(start.pipeline_state.xmat[tilted.idx.mav_bodies])
    thrust = np.asarray(start.info["prev_thrust_world"])
    off_axis = np.arccos(np.sum(rot[:, :, 2] * thrust, -1) / np.linalg.norm(thrust, axis=-1))
    np.testing.assert_allclose(off_axis, 0.0, atol=1e-3)  # thrust stays along the body axis
    hover_axis = hover_mav_forces_n(tilted.cfg.team)
    load_rot = np.asarray(start.pipeline_state.xmat[tilted.idx.load_body])
    hover_axis = hover_axis @ load_rot.T / np.linalg.norm(hover_axis, axis=-1, keepdims=True)
    tilt = np.degrees(np.arccos(np.clip(np.sum(rot[:, :, 2] * hover_axis, -1), -1, 1)))
    assert np.all(tilt < 15.0) and tilt.max() > 0.5  # roll and pitch each within 10 deg
