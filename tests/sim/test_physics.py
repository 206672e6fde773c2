"""Physical checks of the generated team model: statics, free fall, MJX vs native, energy."""

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
import pytest
from mujoco import mjx

from multilift import constants as c
from multilift.control.params import MavParams
from multilift.control.rotor import body_wrench
from multilift.sim.mjcf import _quat_from_z, build_model
from multilift.sim.physics import TeamIndices, physics_step, total_energy
from multilift.sim.team import TeamConfig


def _apply(model, data, idx, forces):
    data.xfrc_applied[:] = 0.0
    data.xfrc_applied[idx.mav_bodies, :3] = forces


@pytest.mark.parametrize("n", range(2, 9))
def test_every_team_size_builds_and_holds_together(n):
    team = TeamConfig(num_mavs=n)
    model = build_model(team)
    data = mujoco.MjData(model)
    idx = TeamIndices.from_model(model, team)
    assert model.nu == 0 and len(idx.mav_bodies) == n and idx.cable_bodies.shape[1] == team.segments
    weight_share = (team.load_mass_kg / n + team.mav_mass_kg + team.cable_mass_kg) * c.GRAVITY_M_S2
    for _ in range(300):
        _apply(model, data, idx, np.array([0.0, 0.0, weight_share]))
        mujoco.mj_step(model, data)
    assert np.all(np.isfinite(data.qpos))
    # Rigid cables keep every MAV within one cable length of its attachment point.
    for i in range(n):
        site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f"load_attach{i}")
        attach = data.site_xpos[site]
        dist = np.linalg.norm(data.xpos[idx.mav_bodies[i]] - attach)
        assert dist <= team.cable_length_m + 1e-6


def test_static_hover_matches_hand_solution():
    """Symmetric 3-MAV hover: tension T = W / (N cos(tilt)) along each rod, thrust balances it."""
    team = TeamConfig(num_mavs=3)
    model = build_model(team)
    data = mujoco.MjData(model)
    idx = TeamIndices.from_model(model, team)
    n, g = 3, c.GRAVITY_M_S2
    tilt = np.deg2rad(team.cable_tilt_deg)
    tension = (team.load_mass_kg + n * team.cable_mass_kg / 2) * g / (n * np.cos(tilt))
    angles = 2 * np.pi * np.arange(n) / n
    u = np.stack([np.sin(tilt) * np.cos(angles), np.sin(tilt) * np.sin(angles),
                  np.full(n, np.cos(tilt))], -1)
    force = tension * u + (team.mav_mass_kg + team.cable_mass_kg / 2) * g * np.array([0, 0, 1.0])
    p = MavParams()
    speed = np.sqrt(np.linalg.norm(force, axis=-1) / (4 * p.thrust_coeff_n_s2))
    thrust, torque = body_wrench(jnp.asarray(np.repeat(speed[:, None], 4, 1)), p)
    np.testing.assert_allclose(thrust, np.linalg.norm(force, axis=-1), rtol=1e-5)
    np.testing.assert_allclose(torque, 0.0, atol=1e-6)
    for i in range(n):  # tilt each MAV so its thrust axis points along its required force
        a = idx.mav_qpos[i]
        data.qpos[a : a + 4] = _quat_from_z(force[i] / np.linalg.norm(force[i]))
    q0 = data.qpos.copy()
    for _ in range(300):
        mujoco.mj_forward(model, data)
        axis = data.xmat[idx.mav_bodies].reshape(n, 3, 3)[:, :, 2]
        _apply(model, data, idx, axis * np.asarray(thrust)[:, None])
        mujoco.mj_step(model, data)
    mujoco.mj_forward(model, data)
    mujoco.mj_rnePostConstraint(model, data)
    assert np.max(np.abs(data.qpos - q0)) < 1e-3
    # cfrc_int: force the parent (the rod) exerts on each MAV, in the world frame: the axial
    # tension plus half the rod's weight.
    rod_pull = data.cfrc_int[idx.mav_bodies, 3:]
    expected = -(tension * u + team.cable_mass_kg * g / 2 * np.array([0.0, 0.0, 1.0]))
    np.testing.assert_allclose(rod_pull, expected, rtol=0.01, atol=0.01 * tension)


def test_free_fall_accelerates_at_g():
    team = TeamConfig(num_mavs=3)
    model = build_model(team)
    sys = mjx.put_model(model)
    data = mjx.put_data(model, mujoco.MjData(model))
    step = jax.jit(physics_step)
    steps = 90
    for _ in range(steps):
        data = step(sys, data)
    t = steps * team.timestep_s
    assert float(data.qvel[2]) == pytest.approx(-c.GRAVITY_M_S2 * t, rel=1e-4)
    # The whole team falls rigidly: no relative motion appears in the cable and MAV joints.
    assert float(jnp.max(jnp.abs(data.qvel[6:]))) < 1e-4


def test_mjx_matches_native_over_one_second():
    team = TeamConfig(num_mavs=3)
    model = build_model(team)
    idx = TeamIndices.from_model(model, team)
    native = mujoco.MjData(model)
    sys = mjx.put_model(model)
    data = mjx.put_data(model, mujoco.MjData(model))
    step = jax.jit(physics_step)
    rng = np.random.default_rng(0)
    pushes = rng.normal(size=(300, 3, 3)) + np.array([0.0, 0.0, 11.0])
    for k in range(300):
        native.xfrc_applied[idx.mav_bodies, :3] = pushes[k]
        mujoco.mj_step(model, native)
        xfrc = np.zeros((model.nbody, 6), np.float32)
        xfrc[idx.mav_bodies, :3] = pushes[k]
        data = step(sys, data.replace(xfrc_applied=jnp.asarray(xfrc)))
    assert np.max(np.abs(native.qpos[:3] - np.asarray(data.qpos[:3]))) < 2e-3
    mjx_mav = np.asarray(data.xpos)[idx.mav_bodies]
    assert np.max(np.abs(native.xpos[idx.mav_bodies] - mjx_mav)) < 5e-3


def _energy_trace(integrator, seconds=1.0):
    team = TeamConfig(num_mavs=3, joint_damping_nms=0.0)
    model = build_model(team)
    model.opt.integrator = integrator
    data = mujoco.MjData(model)
    data.qvel[:] = 0.5 * np.random.default_rng(1).normal(size=model.nv)  # tumbling start
    e0 = total_energy(model, data)
    trace = []
    for _ in range(int(seconds / team.timestep_s)):
        mujoco.mj_step(model, data)
        trace.append(total_energy(model, data) - e0)
    return np.array(trace), e0


def test_energy_is_conserved_without_damping_or_thrust():
    """The model is conservative (RK4 keeps energy); the 300 Hz Euler step never gains any."""
    drift_rk4, e0 = _energy_trace(mujoco.mjtIntegrator.mjINT_RK4)
    assert np.max(np.abs(drift_rk4)) < 1e-3 * e0
    drift_euler, e0 = _energy_trace(mujoco.mjtIntegrator.mjINT_EULER)
    assert np.max(drift_euler) < 1e-3 * e0  # no blow-up
    assert np.min(drift_euler) > -0.02 * e0  # and only slight numerical damping


def test_invalid_team_fails_before_building():
    with pytest.raises(ValueError, match="team.num_mavs=1"):
        TeamConfig(num_mavs=1)
    with pytest.raises(ValueError, match="team.load_mass_kg"):
        TeamConfig(load_mass_kg=-1.0)
