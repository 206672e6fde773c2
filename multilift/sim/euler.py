"""Euler angles to quaternions (w, x, y, z), written once for numpy and jax.numpy.

Imports no JAX, so host-side modules (the evaluation references) use it without loading JAX;
`multilift.sim.rotations.quat_from_euler` is its jax.numpy form.
"""

import numpy as np


def quat_from_euler(roll, pitch, yaw, xp=np):
    """Unit quaternion [..., 4] of R = Rz(yaw) Ry(pitch) Rx(roll) (intrinsic z-y'-x''; rad).

    `xp` is the array module: numpy (default; float64 on the host) or jax.numpy (traceable).
    """
    roll, pitch, yaw = (xp.asarray(a) for a in (roll, pitch, yaw))
    cr, sr = xp.cos(roll / 2), xp.sin(roll / 2)
    cp, sp = xp.cos(pitch / 2), xp.sin(pitch / 2)
    cy, sy = xp.cos(yaw / 2), xp.sin(yaw / 2)
    return xp.stack(
        [
            cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
        ],
        -1,
    )
