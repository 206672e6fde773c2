"""Loose items on the load (load-mismatch scenario): inert when off, mass, motion, CoM shift."""

import dataclasses

import jax.numpy as jnp
import mujoco
import numpy as np
import pytest
from mujoco import mjx

from multilift import constants as c
from multilift.sim.mjcf import body_names, build_mjcf, build_model
from multilift.sim.physics import TeamIndices, physics_step
from multilift.sim.statics import hover_tensions_n
from multilift.sim.team import TeamConfig
from tests.conftest import quick_jit

OFF = TeamConfig(num_mavs=3)
ON = TeamConfig(num_mavs=3, loose_items=4)
PUSH_M_S2 = 4.0  # horizontal acceleration of the whole team in the motion tests


def _item_qpos(model, team) -> np.ndarray:
    """[K, 2] qpos addresses of each item's x and y slide."""
    return np.array([[model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT,
                                                          f"load_item{k}_{a}")] for a in "xy"]
                     for k in range(team.loose_items)])


def _pushed(team, seconds=0.5):
    """Native model of `team` in zero gravity, the load pushed along +x at PUSH_M_S2."""
    model = build_model(team)
    model.opt.gravity[:] = 0.0
    data = mujoco.MjData(model)
    load = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "load")
    data.xfrc_applied[load, 0] = model.body_subtreemass[load] * PUSH_M_S2
    for _ in range(int(seconds / team.timestep_s)):
        mujoco.mj_step(model, data)
    return model, data


def _load_com_in_load_frame(model, data, team) -> np.ndarray:
    """Centre of mass of the load box plus its items, in the load frame."""
    names = ["load", *body_names(team)["loose_items"]]
    ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, n) for n in names]
    mass = model.body_mass[ids]
    com = (mass[:, None] * data.xipos[ids]).sum(0) / mass.sum()
    load = ids[0]
    return data.xmat[load].reshape(3, 3).T @ (com - data.xpos[load])


def test_no_items_leaves_the_model_as_before():
    other_settings = dataclasses.replace(OFF, loose_item_mass_kg=1.0, loose_item_travel_m=0.0,
                                         loose_item_damping_ns_m=3.0, loose_item_friction_n=2.0)
    assert build_mjcf(OFF) == build_mjcf(other_settings)
    assert "slide" not in build_mjcf(OFF) and OFF.total_load_mass_kg == OFF.load_mass_kg
    model = build_model(OFF)  # world, load, 3 rods, 3 MAVs; free joint, 3 x (2 hinges + ball)
    assert (model.nbody, model.nq, model.nv) == (8, 7 + 3 * (2 + 4), 6 + 3 * (2 + 3))


def test_items_keep_every_index_and_add_their_mass():
    off, on = build_model(OFF), build_model(ON)
    idx_off, idx_on = TeamIndices.from_model(off, OFF), TeamIndices.from_model(on, ON)
    for field in dataclasses.fields(TeamIndices):
        np.testing.assert_array_equal(getattr(idx_on, field.name), getattr(idx_off, field.name))
    assert (on.nq, on.nv, on.nbody) == (off.nq + 8, off.nv + 8, off.nbody + 4)
    load = idx_on.load_body
    added = on.body_subtreemass[load] - off.body_subtreemass[load]
    assert added == pytest.approx(4 * 0.054) and ON.total_load_mass_kg == pytest.approx(1.616)
    # The quasi-static hover carries the items too.
    vertical = hover_tensions_n(ON) @ ON.cable_directions()[:, 2]
    weight = (ON.total_load_mass_kg + 3 * ON.cable_mass_kg / 2) * c.GRAVITY_M_S2
    assert vertical == pytest.approx(weight)
    # At rest the items' centroid is on the load's vertical axis (nominal hover stays balanced).
    np.testing.assert_allclose(ON.loose_item_rest_m()[:, :2].mean(0), 0.0, atol=1e-12)


def test_items_slide_back_under_acceleration_and_shift_the_com():
    """Pushed along +x, the items lag to their -x limit; the load's CoM moves back with them."""
    rest = build_model(ON)
    rest_data = mujoco.MjData(rest)
    mujoco.mj_kinematics(rest, rest_data)
    com_rest = _load_com_in_load_frame(rest, rest_data, ON)
    model, data = _pushed(ON)
    q = data.qpos[_item_qpos(model, ON)]
    np.testing.assert_allclose(q[:, 0], -ON.loose_item_travel_m, atol=3e-3)  # soft limit
    np.testing.assert_allclose(q[:, 1], 0.0, atol=1e-3)
    shift = _load_com_in_load_frame(model, data, ON) - com_rest
    expected = -4 * 0.054 * ON.loose_item_travel_m / ON.total_load_mass_kg  # ~ -13 mm
    assert shift[0] == pytest.approx(expected, rel=0.1)
    assert abs(shift[1]) < 1e-3 and abs(shift[2]) < 1e-3


def test_dry_friction_holds_items_against_a_weaker_pull():
    """0.054 kg x 4 m/s^2 = 0.22 N < 0.5 N of friction: the items only creep (MuJoCo's dry
    friction is a soft constraint), a few mm where they slid 0.1 m without it."""
    model, data = _pushed(dataclasses.replace(ON, loose_item_friction_n=0.5))
    assert np.max(np.abs(data.qpos[_item_qpos(model, ON)])) < 5e-3


def test_invalid_items_fail_by_name():
    with pytest.raises(ValueError, match="team.loose_items=-1"):
        TeamConfig(loose_items=-1)
    with pytest.raises(ValueError, match="team.loose_item_mass_kg"):
        TeamConfig(loose_items=2, loose_item_mass_kg=0.0)
    with pytest.raises(ValueError, match="team.loose_item_travel_m=0.3 lets the items leave"):
        TeamConfig(loose_items=4, loose_item_travel_m=0.3)
    with pytest.raises(ValueError, match="team.loose_item_friction_n"):
        TeamConfig(loose_item_friction_n=-1.0)


def test_mjx_moves_the_items_as_native_does():
    model, native = _pushed(ON, seconds=0.2)
    sys = mjx.put_model(model)
    data = mjx.put_data(model, mujoco.MjData(model))
    xfrc = jnp.asarray(native.xfrc_applied, jnp.float32)
    step = quick_jit(lambda d: physics_step(sys, d.replace(xfrc_applied=xfrc)), data)
    for _ in range(int(0.2 / ON.timestep_s)):
        data = step(data)
    adr = _item_qpos(model, ON)
    assert float(native.qpos[adr[0, 0]]) < -0.02  # they did move
    np.testing.assert_allclose(np.asarray(data.qpos)[adr], native.qpos[adr], atol=2e-3)
