"""MJCF generator: a free load, N cables of rigid segments, N MAVs, all in one kinematic tree.

Joint layout (why): each cable segment hangs from its parent by a universal joint (two hinges
perpendicular to the segment) because a thin rod has almost no inertia about its own axis and a
ball joint would leave that twist as a stiff, physically meaningless mode at a 3.3 ms step. Each
MAV sits on the last segment with a ball joint at its centre of mass, so the cable transmits
force but no torque and the MAV's attitude is its own. Thrust enters as `xfrc_applied` on the MAV
bodies, so the model has no actuators and (contacts off) no constraint rows: no solver work.
"""

import xml.etree.ElementTree as ET

import mujoco
import numpy as np

from multilift import constants as c
from multilift.sim.team import TeamConfig

MAV_HALF_SIZE_M = (0.08, 0.08, 0.025)
ROTOR_RADIUS_M = 0.05
MAV_TIP_RADIUS_M = c.ROTOR_ARM_M + ROTOR_RADIUS_M  # centre to rotor tip: a MAV's size in crashes
LOOSE_ITEM_RADIUS_M = 0.02  # drawn size and inertia of a loose item (a small ball)
LOOSE_ITEM_PREFIX = "load_item"  # bodies load_item<k>, slide joints load_item<k>_x / _y
# Limit stiffness of the item slides: a 0.01 s time constant (MuJoCo's default 0.02 s lets an
# item leaning on its limit overshoot by ~1 cm); still > 2 physics steps of 3.3 ms.
LOOSE_ITEM_LIMIT_SOLREF = (0.01, 1.0)
# Rotational damping (N m s) of the failure scenario's MAV (`floor_contact_mav`) on its ball joint.
# Unpowered, nothing else damps its spin (a real one's is damped by air drag on its frame and
# stopped rotors and by friction at the cable's attachment), and MuJoCo's Euler integrator,
# which treats the gyroscopic term explicitly, pumps energy into a torque-free spinning body
# until it goes non-finite: spun up to ~35 rad/s by floor impacts, it did, 8 s later, in one
# gazebo_like failure repetition. Joint damping is integrated implicitly and removes that
# growth; 0.003 gives a spin time constant I / b of 0.5-1 s. Other MAVs keep none (their INDI
# rate loop damps them), so a model without a failing MAV is unchanged.
FAILED_MAV_SPIN_DAMPING_NMS = 0.003


def _fmt(values) -> str:
    return " ".join(f"{float(v):.10g}" for v in np.ravel(values))


def _quat_from_z(u: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of the shortest rotation taking +z to the unit vector u."""
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(z, u)
    s = np.linalg.norm(axis)
    if s < 1e-12:
        return np.array([1.0, 0.0, 0.0, 0.0])
    angle = np.arctan2(s, float(np.dot(z, u)))
    axis = axis / s
    return np.concatenate([[np.cos(angle / 2)], np.sin(angle / 2) * axis])


def _quat_conj(q: np.ndarray) -> np.ndarray:
    return np.array([q[0], -q[1], -q[2], -q[3]])


def body_names(team: TeamConfig) -> dict[str, list[str]]:
    """Names of the bodies the rest of the package looks up: load, mavs, cable segments."""
    n, s = team.num_mavs, team.segments
    return {
        "load": ["load"],
        "mavs": [f"mav{i}" for i in range(n)],
        "cables": [[f"cable{i}_{k}" for k in range(s)] for i in range(n)],
        "loose_items": [f"{LOOSE_ITEM_PREFIX}{k}" for k in range(team.loose_items)],
    }


def _add_mav(parent: ET.Element, name: str, pos, quat, team: TeamConfig) -> None:
    mav = ET.SubElement(parent, "body", name=name, pos=_fmt(pos), quat=_fmt(quat))
    damping = FAILED_MAV_SPIN_DAMPING_NMS if name == f"mav{team.floor_contact_mav}" else 0.0
    ET.SubElement(mav, "joint", name=name, type="ball", damping=_fmt(damping), armature="0")
    ET.SubElement(
        mav, "inertial", pos="0 0 0", mass=_fmt(team.mav_mass_kg),
        diaginertia=_fmt(team.mav_inertia_kg_m2),
    )
    ET.SubElement(mav, "geom", name=f"{name}_frame", type="box", size=_fmt(MAV_HALF_SIZE_M),
                  mass="0", rgba="0.2 0.2 0.25 1", **_collision(team, name))
    arm = c.ROTOR_ARM_M / np.sqrt(2.0)
    for j, (sx, sy) in enumerate(((1, -1), (-1, -1), (-1, 1), (1, 1))):
        rotor_pos = (sx * arm, sy * arm, MAV_HALF_SIZE_M[2])
        ET.SubElement(mav, "site", name=f"{name}_rotor{j}", pos=_fmt(rotor_pos), type="cylinder",
                      size=_fmt((ROTOR_RADIUS_M, 0.003)), rgba="0.9 0.5 0.1 0.6")
    ET.SubElement(mav, "site", name=f"{name}_imu", pos="0 0 0", size="0.01")


def _collision(team: TeamConfig, geom: str) -> dict[str, str]:
    """contype / conaffinity of a geom when only the floor and one MAV touch (`floor_contact_mav`):
    the floor and that MAV's frame collide, with each other alone; {} (MuJoCo's defaults) else."""
    if team.contacts or team.floor_contact_mav < 0:
        return {}
    touches = geom in ("floor", f"mav{team.floor_contact_mav}")
    return {"contype": "1", "conaffinity": "1"} if touches else {"contype": "0", "conaffinity": "0"}


def _add_cable(parent: ET.Element, i: int, attach: np.ndarray, direction: np.ndarray,
               team: TeamConfig) -> None:
    seg_len = team.cable_length_m / team.segments
    seg_mass = team.cable_mass_kg / team.segments
    i_perp = seg_mass * seg_len**2 / 12.0
    i_axis = 0.5 * seg_mass * c.CABLE_RADIUS_M**2
    tilt = _quat_from_z(direction)
    body, pos, quat = parent, attach, tilt
    for k in range(team.segments):
        body = ET.SubElement(body, "body", name=f"cable{i}_{k}", pos=_fmt(pos), quat=_fmt(quat))
        for axis_name, axis in (("x", "1 0 0"), ("y", "0 1 0")):
            ET.SubElement(body, "joint", name=f"cable{i}_{k}_{axis_name}", type="hinge",
                          axis=axis, armature=_fmt(team.joint_armature_kg_m2),
                          damping=_fmt(team.joint_damping_nms))
        ET.SubElement(body, "inertial", pos=_fmt((0, 0, seg_len / 2)), mass=_fmt(seg_mass),
                      diaginertia=_fmt((i_perp, i_perp, i_axis)))
        ET.SubElement(body, "geom", name=f"cable{i}_{k}", type="capsule",
                      fromto=_fmt((0, 0, 0, 0, 0, seg_len)), size=_fmt(c.CABLE_RADIUS_M),
                      mass="0", rgba="0.1 0.1 0.1 1", **_collision(team, "cable"))
        pos, quat = (0.0, 0.0, seg_len), (1.0, 0.0, 0.0, 0.0)
    _add_mav(body, f"mav{i}", (0.0, 0.0, seg_len), _quat_conj(tilt), team)


def _add_loose_items(load: ET.Element, team: TeamConfig) -> None:
    """Point masses on the load's floor, each sliding along load x and y within joint limits.

    Limits, damping and dry friction keep them inside the box without contacts (no collision
    work in MJX); they are added after the cables so every other body, joint and qpos address
    keeps its index.
    """
    inertia = 0.4 * team.loose_item_mass_kg * LOOSE_ITEM_RADIUS_M**2
    travel = team.loose_item_travel_m
    for name, rest in zip(body_names(team)["loose_items"], team.loose_item_rest_m(), strict=True):
        item = ET.SubElement(load, "body", name=name, pos=_fmt(rest))
        for axis_name, axis in (("x", "1 0 0"), ("y", "0 1 0")):
            ET.SubElement(item, "joint", name=f"{name}_{axis_name}", type="slide",
                          axis=axis, range=_fmt((-travel, travel)),
                          solreflimit=_fmt(LOOSE_ITEM_LIMIT_SOLREF),
                          damping=_fmt(team.loose_item_damping_ns_m),
                          frictionloss=_fmt(team.loose_item_friction_n))
        ET.SubElement(item, "inertial", pos="0 0 0", mass=_fmt(team.loose_item_mass_kg),
                      diaginertia=_fmt((inertia,) * 3))
        ET.SubElement(item, "geom", name=name, type="sphere", size=_fmt(LOOSE_ITEM_RADIUS_M),
                      mass="0", contype="0", conaffinity="0", rgba="0.9 0.8 0.1 1")


def build_mjcf(team: TeamConfig) -> str:
    """MJCF text of the team, load at the origin of its free joint (spawn sets the pose)."""
    root = ET.Element("mujoco", model=f"flycrane_{team.num_mavs}")
    ET.SubElement(root, "compiler", angle="radian", autolimits="true")
    option = ET.SubElement(root, "option", timestep=_fmt(team.timestep_s),
                           gravity=_fmt((0, 0, -c.GRAVITY_M_S2)), integrator="Euler")
    if not (team.contacts or team.floor_contact_mav >= 0):
        ET.SubElement(option, "flag", contact="disable")
    ET.SubElement(root, "size", memory="4M")
    visual = ET.SubElement(root, "visual")
    ET.SubElement(visual, "global", offwidth="1280", offheight="720")
    world = ET.SubElement(root, "worldbody")
    ET.SubElement(world, "light", pos="0 0 6", dir="0 0 -1", directional="true")
    floor = {"contype": "1" if team.contacts else "0", "conaffinity": "1"}
    ET.SubElement(world, "geom", name="floor", type="plane", size="6 6 0.1",
                  rgba="0.8 0.85 0.9 1", **{**floor, **_collision(team, "floor")})
    load = ET.SubElement(world, "body", name="load", pos="0 0 1")
    ET.SubElement(load, "freejoint", name="load")
    ET.SubElement(load, "inertial", pos=_fmt(team.load_com_offset_m), mass=_fmt(team.load_mass_kg),
                  diaginertia=_fmt(team.load_inertia_kg_m2))
    ET.SubElement(load, "geom", name="load", type="box", size=_fmt(team.load_half_size_m),
                  mass="0", rgba="0.55 0.35 0.2 1", **_collision(team, "load"))
    ET.SubElement(load, "camera", name="track", mode="trackcom", pos="0 -4.5 2.5",
                  xyaxes="1 0 0 0 0.5 1")
    for i, (a, u) in enumerate(zip(team.attachment_points(), team.cable_directions(), strict=True)):
        ET.SubElement(load, "site", name=f"load_attach{i}", pos=_fmt(a), size="0.01")
        _add_cable(load, i, a, u, team)
    _add_loose_items(load, team)
    ET.indent(root)
    return ET.tostring(root, encoding="unicode")


def build_model(team: TeamConfig) -> mujoco.MjModel:
    """Compiled native MuJoCo model of the team."""
    return mujoco.MjModel.from_xml_string(build_mjcf(team))
