"""Attachment layouts (`team.layout`) and the failed MAV's floor (`team.floor_contact_mav`)."""

import mujoco
import numpy as np
import pytest
from mujoco import mjx

from multilift import constants as c
from multilift.sim.mjcf import build_mjcf, build_model
from multilift.sim.statics import hover_tensions_n
from multilift.sim.team import TeamConfig


def test_hardware_layout_is_the_papers_basket_and_an_equilibrium():
    team = TeamConfig(num_mavs=3, layout="hardware")
    np.testing.assert_allclose(team.attachment_points(), c.HW_ATTACHMENTS_M)
    same_side = team.attachment_points()[:, 0] > 0
    assert same_side.tolist() == [True, True, False]  # MAVs 0 and 1 on the +x side
    # The cables meet on the load's vertical axis: hover needs no moment on the load.
    pulls = hover_tensions_n(team)[:, None] * team.cable_directions()  # [N, 3] on the load
    assert np.abs(np.cross(team.attachment_points(), pulls).sum(0)).max() < 1e-9
    assert pulls[:, :2].sum(0) == pytest.approx([0.0, 0.0], abs=1e-9)
    assert np.all(hover_tensions_n(team) > 0)
    assert not np.allclose(TeamConfig(num_mavs=3).attachment_points(), c.HW_ATTACHMENTS_M)


def test_bad_layouts_are_refused_by_name():
    with pytest.raises(ValueError, match="team.layout='basket'"):
        TeamConfig(layout="basket")
    with pytest.raises(ValueError, match="team.num_mavs=4 has none"):
        TeamConfig(num_mavs=4, layout="hardware")
    with pytest.raises(ValueError, match="team.floor_contact_mav=3"):
        TeamConfig(num_mavs=3, floor_contact_mav=3)


def test_default_model_is_unchanged_by_the_floor_key():
    assert build_mjcf(TeamConfig()) == build_mjcf(TeamConfig(floor_contact_mav=-1))
    assert 'contact="disable"' in build_mjcf(TeamConfig())


def test_floor_stops_only_the_chosen_mav_and_mjx_takes_the_pair():
    """Dropped from 0.2 m with no thrust, the floor catches MAV 0's frame; nothing else collides
    (the load and other MAVs fall through). MJX accepts the model (plane-box pair)."""
    model = build_model(TeamConfig(num_mavs=3, floor_contact_mav=0))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    mav = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"mav{i}") for i in range(3)]
    data.qpos[2] -= data.xpos[mav, 2].min() - 0.2
    for _ in range(600):  # 2 s
        mujoco.mj_step(model, data)
    assert data.ncon > 0
    floor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    frame = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "mav0_frame")
    pairs = {tuple(sorted((int(con.geom1), int(con.geom2)))) for con in data.contact[:data.ncon]}
    assert pairs == {tuple(sorted((floor, frame)))}
    assert data.xpos[mav[0], 2] > 0.0 and data.xpos[mav[1:], 2].max() < -0.5
    mjx.put_model(model)


def _spin_energy_ratios(model: mujoco.MjModel, spin: np.ndarray, seconds: float) -> list[float]:
    """MAV 0's rotational kinetic energy every second over its initial one, spun at `spin`
    (rad/s) with no gravity and no thrust (native MuJoCo, the model's Euler step)."""
    model.opt.gravity[:] = 0.0
    dof = model.jnt_dofadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "mav0")]
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    data.qvel[dof:dof + 3] = spin
    inertia = np.asarray(TeamConfig().mav_inertia_kg_m2)
    start, ratios = 0.5 * np.sum(inertia * spin ** 2), []
    per_second = round(1.0 / model.opt.timestep)
    for step in range(round(seconds * per_second)):
        mujoco.mj_step(model, data)
        if (step + 1) % per_second == 0:
            ratios.append(0.5 * np.sum(inertia * data.qvel[dof:dof + 3] ** 2) / start)
    return ratios


def test_the_failed_mavs_spin_decays_where_the_euler_step_would_pump_it_up():
    """The spin of the failure repetition that went non-finite (2.4, 33.9, -7.7 rad/s, and 3x
    that): with the failed MAV's joint damping it dies out; without it the same Euler step
    multiplies its energy (the defect the damping removes). Only that MAV is damped."""
    spin = np.array([2.4, 33.9, -7.7])
    team = TeamConfig(num_mavs=3, floor_contact_mav=0)
    for scale in (1.0, 3.0):
        ratios = _spin_energy_ratios(build_model(team), scale * spin, 5.0)
        assert np.isfinite(ratios).all() and ratios[1] < 0.05 and max(ratios) < 1.0
    model, nominal = build_model(team), build_model(TeamConfig(num_mavs=3))
    changed = {mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, model.dof_jntid[d])
               for d in np.flatnonzero(model.dof_damping != nominal.dof_damping)}
    assert changed == {"mav0"}  # the cables' damping as before, the other MAVs' none
    model.dof_damping[:] = nominal.dof_damping
    assert _spin_energy_ratios(model, spin, 10.0)[-1] > 5.0
