"""Quaternion (w, x, y, z) and rotation-matrix helpers in jax.numpy; broadcast over leading axes."""

import jax.numpy as jnp

from multilift.sim import euler


def quat_mul(a, b):
    """Hamilton product a * b; [..., 4]."""
    aw, ax, ay, az = jnp.moveaxis(a, -1, 0)
    bw, bx, by, bz = jnp.moveaxis(b, -1, 0)
    return jnp.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        -1,
    )


def quat_conj(q):
    """Conjugate (inverse of a unit quaternion); [..., 4]."""
    return q * jnp.array([1.0, -1.0, -1.0, -1.0], dtype=q.dtype)


def quat_to_mat(q):
    """Rotation matrix [..., 3, 3] of a unit quaternion [..., 4]."""
    w, x, y, z = jnp.moveaxis(q, -1, 0)
    return jnp.stack(
        [
            jnp.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            jnp.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            jnp.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        -2,
    )


def quat_from_euler(roll, pitch, yaw):
    """Unit quaternion of intrinsic z-y'-x'' (yaw, pitch, roll) angles in rad; [..., 4]."""
    return euler.quat_from_euler(roll, pitch, yaw, xp=jnp)


def quat_from_z(u):
    """Unit quaternion [..., 4] of the shortest rotation taking +z onto the unit vector u [..., 3]
    (the half-way form [1 + u_z, z x u], normalised; undefined for u = -z)."""
    q = jnp.stack([1.0 + u[..., 2], -u[..., 1], u[..., 0], jnp.zeros_like(u[..., 0])], -1)
    return q / jnp.linalg.norm(q, axis=-1, keepdims=True)


def quat_angle(q_a, q_b):
    """Axis-angle norm (rad, in [0, pi]) of q_a * conj(q_b); [...]."""
    d = quat_mul(q_a, quat_conj(q_b))
    return 2.0 * jnp.arctan2(jnp.linalg.norm(d[..., 1:], axis=-1), jnp.abs(d[..., 0]))


def vector_angle(u, v):
    """Angle (rad) between vectors [..., 3]."""
    cross = jnp.linalg.norm(jnp.cross(u, v), axis=-1)
    return jnp.arctan2(cross, jnp.sum(u * v, axis=-1))


def mat_to_quat(rot):
    """Unit quaternion [..., 4] (w >= 0) of a rotation matrix [..., 3, 3] (Shepperd's method).

    Each of the four candidate formulas divides by the largest of (w, x, y, z), so the result
    stays accurate at every angle, 180 deg included.
    """
    m = rot
    tr = m[..., 0, 0] + m[..., 1, 1] + m[..., 2, 2]
    cands = jnp.stack([
        jnp.stack([1 + tr, m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0],
                   m[..., 1, 0] - m[..., 0, 1]], -1),
        jnp.stack([m[..., 2, 1] - m[..., 1, 2], 1 + 2 * m[..., 0, 0] - tr,
                   m[..., 0, 1] + m[..., 1, 0], m[..., 0, 2] + m[..., 2, 0]], -1),
        jnp.stack([m[..., 0, 2] - m[..., 2, 0], m[..., 0, 1] + m[..., 1, 0],
                   1 + 2 * m[..., 1, 1] - tr, m[..., 1, 2] + m[..., 2, 1]], -1),
        jnp.stack([m[..., 1, 0] - m[..., 0, 1], m[..., 0, 2] + m[..., 2, 0],
                   m[..., 1, 2] + m[..., 2, 1], 1 + 2 * m[..., 2, 2] - tr], -1),
    ], -2)  # row k is 4 q_k * q: the best-conditioned row has the largest diagonal entry
    diag = jnp.stack([1 + tr, 1 + 2 * m[..., 0, 0] - tr, 1 + 2 * m[..., 1, 1] - tr,
                      1 + 2 * m[..., 2, 2] - tr], -1)
    best = jnp.take_along_axis(cands, jnp.argmax(diag, -1)[..., None, None], -2)[..., 0, :]
    q = best / jnp.linalg.norm(best, axis=-1, keepdims=True)
    return q * jnp.where(q[..., :1] < 0, -1.0, 1.0)


def rotation_vector(rot):
    """Axis times angle [..., 3] (rad, angle in [0, pi]) of a rotation matrix [..., 3, 3]."""
    q = mat_to_quat(rot)
    sin_half = jnp.linalg.norm(q[..., 1:], axis=-1, keepdims=True)
    angle = 2.0 * jnp.arctan2(sin_half, q[..., :1])
    return q[..., 1:] * angle / jnp.maximum(sin_half, 1e-12)
