"""Disturbance-compensating acceleration controller (the paper's low-level chain).

    f_ext = m a_filt - f_filt,   z_des = (a_ref - g - f_ext/m) / ||.||,
then a tilt-error attitude loop turns z_des into a body-rate reference for INDI.
"""

import jax.numpy as jnp

from multilift.control.params import MavParams
from multilift.control.rotor import body_wrench

_EPS = 1e-9


def _rotate(rot: jnp.ndarray, v: jnp.ndarray) -> jnp.ndarray:
    return jnp.einsum("...ij,...j->...i", rot, v)


def _unrotate(rot: jnp.ndarray, v: jnp.ndarray) -> jnp.ndarray:
    return jnp.einsum("...ji,...j->...i", rot, v)


def external_force(
    rot: jnp.ndarray, accel_filt_body: jnp.ndarray, speed_filt: jnp.ndarray, p: MavParams
) -> jnp.ndarray:
    """External force estimate f_ext [..., 3] (world, N) = m R a_filt - T(w_filt) z_body.

    Both signals are filtered in the body frame, where the thrust axis is fixed, so the rotor
    thrust cancels exactly however the MAV rotates; only f_ext itself sees the filter lag.

    Args:
      rot: world-from-body rotation [..., 3, 3].
      accel_filt_body: low-passed accelerometer specific force [..., 3], body, m/s^2.
      speed_filt: low-passed rotor speeds [..., 4], rad/s.
    """
    thrust_filt, _ = body_wrench(speed_filt, p)
    return p.mass_kg * _rotate(rot, accel_filt_body) - thrust_filt[..., None] * rot[..., :, 2]


def tilt_rate_reference(rot: jnp.ndarray, z_des: jnp.ndarray, p: MavParams) -> jnp.ndarray:
    """Body rates [..., 3] (rad/s) = attitude_gain * tilt error turning body z onto z_des [..., 3].

    The error is the axis-angle of the shortest rotation, so it has no yaw component.
    """
    z_body = rot[..., :, 2]
    cross = jnp.cross(z_body, z_des)
    sin = jnp.linalg.norm(cross, axis=-1, keepdims=True)
    angle = jnp.arctan2(sin, jnp.sum(z_body * z_des, axis=-1, keepdims=True))
    error_world = cross * angle / jnp.maximum(sin, _EPS)
    return p.attitude_gain * _unrotate(rot, error_world)


def acceleration_controller(
    acc_ref: jnp.ndarray, rate_ff: jnp.ndarray, f_ext: jnp.ndarray, rot: jnp.ndarray, p: MavParams
) -> tuple[jnp.ndarray, jnp.ndarray]:
    """Collective thrust [...] (N) and body-rate reference [..., 3] (rad/s).

    The thrust is the desired force projected on the current body z, not its norm: while the
    MAV is still tilting towards z_des only the along-axis part is wanted, and the norm would
    push the off-axis remainder in the wrong direction (at 90 deg error it thrusts sideways).

    Args:
      acc_ref: world acceleration reference [..., 3], m/s^2 (0 = hover).
      rate_ff: body-rate feed-forward [..., 3], rad/s, added to the tilt loop's output.
      f_ext: external force estimate [..., 3], world, N.
      rot: world-from-body rotation [..., 3, 3].
    """
    gravity = jnp.array([0.0, 0.0, -p.gravity_m_s2])
    force = p.mass_kg * (acc_ref - gravity) - f_ext
    z_des = force / jnp.maximum(jnp.linalg.norm(force, axis=-1, keepdims=True), _EPS)
    thrust = jnp.clip(jnp.sum(force * rot[..., :, 2], axis=-1), 0.0, 4.0 * p.thrust_max_n)
    return thrust, tilt_rate_reference(rot, z_des, p) + rate_ff
