"""Plant and sensing perturbation mechanisms (magnitudes: `config.Perturbations`).

Every perturbation defaults to "off". All act identically on whatever controls the team
(learned policy or a model-based baseline).
"""

import math

import jax
import jax.numpy as jnp

from multilift.envs.config import Perturbations
from multilift.envs.kinematics import Kinematics


def _small_rotation(key, std, shape):
    """Rotation matrices [*shape, 3, 3] of Gaussian rotation vectors (Rodrigues)."""
    rv = std * jax.random.normal(key, (*shape, 3))
    angle = jnp.linalg.norm(rv, axis=-1, keepdims=True)[..., None]
    axis = rv / jnp.maximum(jnp.linalg.norm(rv, axis=-1, keepdims=True), 1e-12)
    x, y, z = axis[..., 0], axis[..., 1], axis[..., 2]
    zero = jnp.zeros_like(x)
    skew = jnp.stack([jnp.stack([zero, -z, y], -1), jnp.stack([z, zero, -x], -1),
                      jnp.stack([-y, x, zero], -1)], -2)
    eye = jnp.eye(3)
    return eye + jnp.sin(angle) * skew + (1 - jnp.cos(angle)) * skew @ skew


def noisy_kinematics(key, k: Kinematics, p: Perturbations) -> Kinematics:
    """Kinematics as the pose sensors report them: Gaussian position, attitude, velocity noise."""
    keys = jax.random.split(key, 6)
    n = k.mav_pos.shape[0]
    return k._replace(
        load_pos=k.load_pos + p.pos_noise_m * jax.random.normal(keys[0], (3,)),
        mav_pos=k.mav_pos + p.pos_noise_m * jax.random.normal(keys[1], (n, 3)),
        load_rot=_small_rotation(keys[2], p.att_noise_rad, ()) @ k.load_rot,
        mav_rot=_small_rotation(keys[3], p.att_noise_rad, (n,)) @ k.mav_rot,
        load_vel=k.load_vel + p.vel_noise_m_s * jax.random.normal(keys[4], (3,)),
        mav_vel=k.mav_vel + p.vel_noise_m_s * jax.random.normal(keys[5], (n, 3)),
    )


def quadratic_drag(vel, wind, coeff):
    """F = -c |v - w| (v - w); vel [..., 3], wind [3] -> force [..., 3] (N)."""
    rel = vel - wind
    return -coeff * jnp.linalg.norm(rel, axis=-1, keepdims=True) * rel


def gust_step(key, gust, p: Perturbations, dt: float):
    """Exact Ornstein-Uhlenbeck update of the gust velocity [3] over dt (stationary std kept)."""
    a = math.exp(-dt / p.gust_time_constant_s)
    return a * gust + p.gust_std_m_s * math.sqrt(1 - a * a) * jax.random.normal(key, (3,))


def downwash_force(mav_pos, thrust_axis, thrust, load_pos, p: Perturbations):
    """[3] push on the load from thrust axes passing near its centre (N)."""
    rel = load_pos - mav_pos
    along = jnp.sum(rel * thrust_axis, -1)
    miss = jnp.linalg.norm(rel - along[:, None] * thrust_axis, axis=-1)
    below = (along < 0).astype(thrust.dtype)  # load lies on the downwash side of the MAV
    weight = below * jnp.exp(-((miss / p.downwash_radius_m) ** 2))
    return -p.downwash_fraction * jnp.sum((weight * thrust)[:, None] * thrust_axis, 0)


def delay(queue, x):
    """Push x into a FIFO queue [L, ...] and pop its oldest entry; L = 0 returns x."""
    if queue.shape[0] == 0:
        return queue, x
    return jnp.concatenate([queue[1:], x[None]], 0), queue[0]
