"""World-frame kinematic snapshot of a team, read from MJX data by precomputed body indices."""

from typing import NamedTuple

import jax
import jax.numpy as jnp

from multilift.sim.physics import TeamIndices


class Kinematics(NamedTuple):
    """Load, MAV and cable-segment state, all in the world frame."""

    load_pos: jax.Array  # [3]
    load_quat: jax.Array  # [4] (w, x, y, z)
    load_rot: jax.Array  # [3, 3] world-from-load
    load_vel: jax.Array  # [3]
    load_ang: jax.Array  # [3]
    mav_pos: jax.Array  # [N, 3]
    mav_rot: jax.Array  # [N, 3, 3] world-from-body
    mav_vel: jax.Array  # [N, 3]
    mav_ang: jax.Array  # [N, 3]
    seg_start: jax.Array  # [N, S, 3] segment 0 starts at the load
    seg_end: jax.Array  # [N, S, 3] the last segment ends at the MAV


def read_kinematics(data, idx: TeamIndices) -> Kinematics:
    """Snapshot from a brax-MJX pipeline state (`xd` is indexed without the world body)."""
    load, mavs, segs = idx.load_body, idx.mav_bodies, idx.cable_bodies
    seg_start = data.xpos[segs]
    seg_end = seg_start + idx.segment_length_m * data.xmat[segs][..., :, 2]
    return Kinematics(
        load_pos=data.xpos[load],
        load_quat=data.xquat[load],
        load_rot=data.xmat[load],
        load_vel=data.xd.vel[load - 1],
        load_ang=data.xd.ang[load - 1],
        mav_pos=data.xpos[mavs],
        mav_rot=data.xmat[mavs],
        mav_vel=data.xd.vel[mavs - 1],
        mav_ang=data.xd.ang[mavs - 1],
        seg_start=seg_start,
        seg_end=seg_end,
    )


def body_state(pos, rot, vel, ang) -> jax.Array:
    """x = [p (3), R (9, row-major), v (3), w (3)] along the last axis."""
    return jnp.concatenate([pos, rot.reshape(rot.shape[:-2] + (9,)), vel, ang], -1)
