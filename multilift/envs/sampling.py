"""Spawn and goal distributions (docs/task.md "Episodes"): uniform boxes and angle ranges."""

import jax
import jax.numpy as jnp

from multilift.envs.config import SamplingRanges
from multilift.sim.rotations import quat_from_euler


def _uniform(key, low, high, shape=()):
    return jax.random.uniform(key, shape, minval=low, maxval=high)


def sample_spawn(key, r: SamplingRanges):
    """Load position [3] and level, randomly headed orientation [4]."""
    kxy, kz, kyaw = jax.random.split(key, 3)
    xy = _uniform(kxy, -r.spawn_xy_m, r.spawn_xy_m, (2,))
    z = _uniform(kz, *r.spawn_z_m)
    yaw = _uniform(kyaw, -jnp.deg2rad(r.spawn_yaw_deg), jnp.deg2rad(r.spawn_yaw_deg))
    return jnp.concatenate([xy, z[None]]), quat_from_euler(0.0, 0.0, yaw)


def sample_goal(key, r: SamplingRanges) -> dict:
    """Goal {"pos": [3], "quat": [4]}: position box, roll/pitch +-tilt, yaw +-yaw range."""
    kxy, kz, krp, kyaw = jax.random.split(key, 4)
    xy = _uniform(kxy, -r.goal_xy_m, r.goal_xy_m, (2,))
    z = _uniform(kz, *r.goal_z_m)
    tilt = jnp.deg2rad(r.goal_tilt_deg)
    roll, pitch = _uniform(krp, -tilt, tilt, (2,))
    yaw = _uniform(kyaw, -jnp.deg2rad(r.goal_yaw_deg), jnp.deg2rad(r.goal_yaw_deg))
    return {"pos": jnp.concatenate([xy, z[None]]), "quat": quat_from_euler(roll, pitch, yaw)}
