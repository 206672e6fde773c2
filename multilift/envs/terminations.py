"""What ends an episode, each cause a named boolean so it can be logged.

Two definitions, picked at env construction by `EnvConfig.terminations` (TERMINATION_SETS):
- "training": the early terminations that shape learning (cable angles, slack, proximity,
  a 0.1 m ground margin, bounds);
- "physical": an evaluation crash, as a real flight ends: the load or a powered MAV touches the
  ground plane, two MAVs touch, a MAV touches another MAV's cable or the load, or the state is
  not finite. Bodies keep their size: the load is its box, a MAV a sphere of its rotor-tip
  radius. A MAV that has lost power (the failure scenario) is part of no contact check. A state
  whose bodies move faster than any flight of this platform can (DIVERGED_SPEED_M_S,
  DIVERGED_RATE_RAD_S) is a numerical divergence of the integrator, named `diverged` rather
  than scored as the contact it flings a body into.
"""

from collections.abc import Callable

import jax
import jax.numpy as jnp
import numpy as np

from multilift.envs.config import EnvConfig, TerminationLimits
from multilift.envs.kinematics import Kinematics
from multilift.sim.mjcf import MAV_TIP_RADIUS_M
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
# First, so that a tie (a diverging body flung into the floor at the same step) names the cause.
CRASH_CAUSES = ("diverged", "load_ground", "mav_ground", "mav_collision", "mav_cable", "mav_load",
                "nan")
# Bounds of a physical state, every body (powered or not): a free fall of 10 m ends at 14 m/s,
# and the unpowered MAV of the failure scenarios, spun by floor impacts, reached
# ~35 rad/s. The Euler step's blow-up of a tumbling team (docs/plant.md, "Known limitation")
# passes both within a few steps, on its way to 1e3-1e4 J per MAV (hundreds of m/s).
DIVERGED_SPEED_M_S = 50.0
DIVERGED_RATE_RAD_S = 200.0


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


def point_segment_distance(x, p, q):
    """Distance from points x [..., 3] to segments [p, q] ([..., 3] each, broadcast)."""
    d = q - p
    t = jnp.clip(jnp.sum((x - p) * d, -1) / jnp.maximum(jnp.sum(d * d, -1), 1e-12), 0.0, 1.0)
    return jnp.linalg.norm(x - (p + d * t[..., None]), axis=-1)


def load_lowest_z(load_pos, load_rot, half_size_m) -> jax.Array:
    """Height of the load box's lowest corner; load_pos [3], load_rot [3, 3], half_size_m [3]."""
    return load_pos[2] - jnp.sum(jnp.abs(load_rot[2]) * jnp.asarray(half_size_m))


def crash_causes(k: Kinematics, powered, load_half_size_m, tip_radius_m: float = MAV_TIP_RADIUS_M
                 ) -> dict[str, jax.Array]:
    """Boolean per physical crash cause, in CRASH_CAUSES order.

    Args:
      k: the team's kinematics (N MAVs, S segments per cable);
      powered: [N] bool, False for a MAV that has lost power (in no check, as body or cable);
      load_half_size_m: [3] the load box; tip_radius_m: a MAV's rotor-tip radius (m).
    """
    n = k.mav_pos.shape[0]
    finite = (jnp.all(jnp.isfinite(k.load_pos)) & jnp.all(jnp.isfinite(k.mav_pos))
              & jnp.all(jnp.isfinite(k.mav_rot)) & jnp.all(jnp.isfinite(k.load_rot)))
    pair = powered[:, None] & powered[None] & ~jnp.eye(n, dtype=bool)
    centre_dist = jnp.linalg.norm(k.mav_pos[:, None] - k.mav_pos[None], axis=-1)
    # [N (MAV), N (cable), S]: MAV i against every segment of cable j.
    to_cable = point_segment_distance(k.mav_pos[:, None, None], k.seg_start[None], k.seg_end[None])
    near_cable = jnp.any(to_cable < tip_radius_m, -1) & pair
    local = (k.mav_pos - k.load_pos) @ k.load_rot  # [N, 3] in the load frame
    in_load = jnp.all(jnp.abs(local) < jnp.asarray(load_half_size_m) + tip_radius_m, -1)
    speed = jnp.linalg.norm(jnp.concatenate([k.load_vel[None], k.mav_vel], 0), axis=-1)
    rate = jnp.linalg.norm(jnp.concatenate([k.load_ang[None], k.mav_ang], 0), axis=-1)
    return {
        "diverged": jnp.any(speed > DIVERGED_SPEED_M_S) | jnp.any(rate > DIVERGED_RATE_RAD_S),
        "load_ground": load_lowest_z(k.load_pos, k.load_rot, load_half_size_m) < 0.0,
        "mav_ground": jnp.any(powered & (k.mav_pos[:, 2] < tip_radius_m)),
        "mav_collision": jnp.any(pair & (centre_dist < 2.0 * tip_radius_m)),
        "mav_cable": jnp.any(near_cable),
        "mav_load": jnp.any(powered & in_load),
        "nan": ~finite,
    }


# (k, tensions_n [N], powered [N] bool) -> {cause: bool}, and the cause names, for a config.
Terminations = tuple[Callable[..., dict[str, jax.Array]], tuple[str, ...]]


def _training(cfg: EnvConfig) -> Terminations:
    def causes(k, tensions_n, powered):
        return termination_causes(k, tensions_n, cfg.limits, cfg.slack_tension_n)

    return causes, TERMINATION_CAUSES


def _physical(cfg: EnvConfig) -> Terminations:
    half = np.asarray(cfg.team.load_half_size_m, np.float32)

    def causes(k, tensions_n, powered):
        return crash_causes(k, powered, half)

    return causes, CRASH_CAUSES


TERMINATION_SETS: dict[str, Callable[[EnvConfig], Terminations]] = {
    "training": _training,
    "physical": _physical,
}


def make_terminations(cfg: EnvConfig) -> Terminations:
    """The termination function and cause names that `cfg.terminations` selects."""
    return TERMINATION_SETS[cfg.terminations](cfg)
