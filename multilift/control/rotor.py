"""Quadrotor rotor model: thrust map, wrench allocation, first-order speed dynamics.

Rotor order (X configuration, body x forward, y left, z up; arms at 45 deg to the axes):
    0: front-left  (+x, +y), spins clockwise seen from above (reaction yaw torque +z)
    1: rear-left   (-x, +y), counter-clockwise (reaction yaw torque -z)
    2: rear-right  (-x, -y), clockwise
    3: front-right (+x, -y), counter-clockwise
"""

import functools

import jax.numpy as jnp
import numpy as np

from multilift.control.params import MavParams

_ROTOR_XY_SIGN = np.array([[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]])
_ROTOR_YAW_SIGN = np.array([1.0, -1.0, 1.0, -1.0])


@functools.cache
def allocation_matrix(p: MavParams) -> np.ndarray:
    """[4, 4] map from rotor thrusts f (N) to the wrench [T (N), tau_x, tau_y, tau_z (N m)]."""
    xy = _ROTOR_XY_SIGN * p.arm_m / np.sqrt(2.0)
    matrix = np.stack([np.ones(4), xy[:, 1], -xy[:, 0], p.torque_coeff_m * _ROTOR_YAW_SIGN])
    matrix.setflags(write=False)  # cached: shared by every caller
    return matrix


@functools.cache
def _inverse_allocation(p: MavParams) -> np.ndarray:
    return np.linalg.inv(allocation_matrix(p))


def rotor_thrusts(speed: jnp.ndarray, p: MavParams) -> jnp.ndarray:
    """Per-rotor thrust k w^2 clipped to [0, thrust_max] (N); speed [..., 4] rad/s -> [..., 4]."""
    return jnp.clip(p.thrust_coeff_n_s2 * jnp.square(speed), 0.0, p.thrust_max_n)


def body_wrench(speed: jnp.ndarray, p: MavParams) -> tuple[jnp.ndarray, jnp.ndarray]:
    """Collective thrust [...] (N) and body torque [..., 3] (N m) from rotor speeds [..., 4]."""
    wrench = rotor_thrusts(speed, p) @ jnp.asarray(allocation_matrix(p).T)
    return wrench[..., 0], wrench[..., 1:]


def speed_command_from_wrench(
    thrust: jnp.ndarray, torque_body: jnp.ndarray, p: MavParams
) -> jnp.ndarray:
    """Rotor-speed command [..., 4] (rad/s) realising thrust [...] and body torque [..., 3]."""
    wrench = jnp.concatenate([thrust[..., None], torque_body], axis=-1)
    forces = wrench @ jnp.asarray(_inverse_allocation(p).T)
    forces = jnp.clip(forces, p.thrust_min_n, p.thrust_max_n)
    return jnp.sqrt(forces / p.thrust_coeff_n_s2)


def rotor_speed_step(speed: jnp.ndarray, speed_cmd: jnp.ndarray, p: MavParams) -> jnp.ndarray:
    """Rotor speeds [..., 4] after one dt of the first-order lag (exact zero-order hold)."""
    decay = float(np.exp(-p.dt_s / p.tau_s))
    target = jnp.clip(speed_cmd, p.speed_min_rad_s, p.speed_max_rad_s)
    return target + decay * (speed - target)
