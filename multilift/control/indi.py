"""Incremental nonlinear dynamic inversion (INDI) body-rate controller.

Smeur et al. (2016), Tal & Karaman (2021): the torque command is the torque the rotors are
producing now plus the inertia times the missing angular acceleration,
    tau_des = tau_filt + J (alpha_des - alpha_filt),
with tau_filt from low-passed rotor speeds and alpha_filt the finite difference of the low-passed
gyro. Both go through the same filter (synchronous filtering), so the unmodelled torque
(disturbances, inertia cross terms, model error) drops out without being modelled.
"""

import jax.numpy as jnp

from multilift.control.params import MavParams
from multilift.control.rotor import body_wrench, speed_command_from_wrench


def indi_torque(
    rate_ref: jnp.ndarray,
    gyro: jnp.ndarray,
    gyro_filt: jnp.ndarray,
    gyro_filt_prev: jnp.ndarray,
    speed_filt: jnp.ndarray,
    p: MavParams,
) -> jnp.ndarray:
    """Body torque command [..., 3] (N m).

    Args:
      rate_ref: body-rate reference [..., 3], rad/s.
      gyro: raw gyro [..., 3], rad/s (the proportional loop sees no filter lag).
      gyro_filt, gyro_filt_prev: low-passed gyro now and one dt earlier, [..., 3].
      speed_filt: low-passed measured rotor speeds [..., 4], rad/s.
    """
    alpha_des = jnp.asarray(p.rate_gain) * (rate_ref - gyro)
    alpha_filt = (gyro_filt - gyro_filt_prev) / p.dt_s
    _, torque_filt = body_wrench(speed_filt, p)
    return torque_filt + jnp.asarray(p.inertia_kg_m2) * (alpha_des - alpha_filt)


def indi_speed_command(
    rate_ref: jnp.ndarray,
    thrust: jnp.ndarray,
    gyro: jnp.ndarray,
    gyro_filt: jnp.ndarray,
    gyro_filt_prev: jnp.ndarray,
    speed_filt: jnp.ndarray,
    p: MavParams,
) -> jnp.ndarray:
    """Rotor-speed command [..., 4] (rad/s) for collective thrust [...] (N) and a rate reference."""
    torque = indi_torque(rate_ref, gyro, gyro_filt, gyro_filt_prev, speed_filt, p)
    return speed_command_from_wrench(thrust, torque, p)
