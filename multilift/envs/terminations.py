"""Early-termination conditions (DESIGN.md), each a named boolean so causes can be logged."""

import jax
import jax.numpy as jnp

from multilift.envs.config import TerminationLimits
from multilift.envs.kinematics import Kinematics
from multilift.sim.rotations import vector_angle

TERMINATION_CAUSES = (
    "ground",
    "load_cable_angle",
    "cable_mav_angle",
    "cable_proximity",
    "mav_proximity",
    "out_of_bounds",
    "slack",
    "nan",
)


def segment_distance(p1, q1, p2, q2):
    """Closest distance between segments [p1, q1] and [p2, q2] ([..., 3] each; Ericson 5.1.9)."""
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a = jnp.sum(d1 * d1, -1)
    e = jnp.sum(d2 * d2, -1)
    b = jnp.sum(d1 * d2, -1)
    c = jnp.sum(d1 * r, -1)
    f = jnp.sum(d2 * r, -1)
    denom = a * e - b * b
    s = jnp.where(denom > 1e-9, jnp.clip((b * f - c * e) / jnp.maximum(denom, 1e-9), 0, 1), 0.0)
    t = (b * s + f) / e
    t_clamped = jnp.clip(t, 0.0, 1.0)
    s = jnp.where(t == t_clamped, s, jnp.clip((b * t_clamped - c) / a, 0.0, 1.0))
    gap = (p1 + d1 * s[..., None]) - (p2 + d2 * t_clamped[..., None])
    return jnp.linalg.norm(gap, axis=-1)


def min_cable_distance(seg_start, seg_end):
    """Smallest distance between segments of different cables; seg_* [N, S, 3] -> scalar."""
    n, s, _ = seg_start.shape
    p, q = seg_start.reshape(n * s, 3), seg_end.reshape(n * s, 3)
    owner = jnp.repeat(jnp.arange(n), s)
    dist = segment_distance(p[:, None], q[:, None], p[None], q[None])
    return jnp.min(jnp.where(owner[:, None] != owner[None], dist, jnp.inf))


def min_pairwise_distance(points):
    """Smallest distance between distinct points [N, 3]."""
    n = points.shape[0]
    dist = jnp.linalg.norm(points[:, None] - points[None], axis=-1)
    return jnp.min(jnp.where(jnp.eye(n, dtype=bool), jnp.inf, dist))


def termination_causes(
    k: Kinematics, tensions_n, limits: TerminationLimits, slack_tension_n: float | None
) -> dict[str, jax.Array]:
    """Boolean per cause, in TERMINATION_CAUSES order. tensions_n [N] (cable force on MAV)."""
    load_z = k.load_rot[:, 2]
    first_dir = k.seg_end[:, 0] - k.seg_start[:, 0]
    last_dir = k.seg_end[:, -1] - k.seg_start[:, -1]
    bodies = jnp.concatenate([k.load_pos[None], k.mav_pos], 0)
    finite = jnp.all(jnp.isfinite(bodies)) & jnp.all(jnp.isfinite(k.mav_rot))
    slack = (
        jnp.any(tensions_n < slack_tension_n)
        if slack_tension_n is not None
        else jnp.zeros((), dtype=bool)
    )
    return {
        "ground": jnp.min(bodies[:, 2]) < limits.min_height_m,
        "load_cable_angle": jnp.max(vector_angle(first_dir, load_z[None]))
        > jnp.deg2rad(limits.max_load_cable_angle_deg),
        "cable_mav_angle": jnp.max(vector_angle(last_dir, k.mav_rot[:, :, 2]))
        > jnp.deg2rad(limits.max_cable_mav_angle_deg),
        "cable_proximity": min_cable_distance(k.seg_start, k.seg_end) < limits.min_cable_distance_m,
        "mav_proximity": min_pairwise_distance(k.mav_pos) < limits.min_mav_distance_m,
        "out_of_bounds": jnp.max(jnp.abs(bodies)) > limits.bounds_m,
        "slack": slack,
        "nan": ~finite,
    }
