"""The six shared reward terms of docs/task.md as pure functions of the team state.

`reward_terms` returns each term already weighted and multiplied by the policy dt ("normalised
by the simulation frequency"); the env logs each as `reward/<name>` and sums them. The weights
enter as an array (`weight_vector`), so they are data of a compiled step, not constants in it:
runs that differ only in their weights (a tuning study) share compiled programs.
"""

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np

from multilift.envs.config import RewardWeights
from multilift.sim.rotations import quat_angle

_EPS = 1e-6
# lambda_1..lambda_9 by name, in the order of the weight vector.
WEIGHT_NAMES = tuple(f.name for f in dataclasses.fields(RewardWeights))


def weight_vector(weights: RewardWeights) -> np.ndarray:
    """The weights as float32 [9], ordered as WEIGHT_NAMES."""
    return np.asarray([getattr(weights, name) for name in WEIGHT_NAMES], np.float32)


def thrust_plane_intersection(mav_pos, thrust_axis, load_pos, load_normal):
    """f_int(p, t) = p + ((d - n.p) / (n.t)) t with d = n.p_L; [N, 3].

    Args:
      mav_pos, thrust_axis: [N, 3]; load_pos, load_normal: [3].
    """
    n_dot_t = thrust_axis @ load_normal
    n_dot_t = jnp.where(jnp.abs(n_dot_t) < _EPS, _EPS, n_dot_t)
    s = (load_normal @ load_pos - mav_pos @ load_normal) / n_dot_t
    return mav_pos + s[:, None] * thrust_axis


def downwash_distance(mav_pos, thrust_axis, load_pos, load_normal):
    """min_i ||f_int(p_i, t_i) - p_L||: how close the nearest thrust axis passes the load (m)."""
    hit = thrust_plane_intersection(mav_pos, thrust_axis, load_pos, load_normal)
    return jnp.min(jnp.linalg.norm(hit - load_pos, axis=-1))


def reward_terms(
    *,
    load_pos,
    load_quat,
    load_normal,
    goal_pos,
    goal_quat,
    mav_pos,
    thrust_axis,
    action,
    prev_action,
    body_rate_cmd,
    rotor_thrust,
    thrust_max_n: float,
    weights: jax.Array,
    dt: float,
) -> dict[str, jax.Array]:
    """Weighted reward terms (scalars) of one policy step.

    Args:
      load_pos [3], load_quat [4], load_normal [3] (load z axis), goal_pos [3], goal_quat [4],
      mav_pos [N, 3], thrust_axis [N, 3], action / prev_action [N, A], body_rate_cmd [N, 3]
      (rad/s; the body-rate part of the policy's command, `ActionSpace.commanded_rates`),
      rotor_thrust [N, 4] (N), weights [9] (`weight_vector`).
    """
    w = dict(zip(WEIGHT_NAMES, jnp.unstack(jnp.asarray(weights)), strict=True))
    n = mav_pos.shape[0]
    pos_err = jnp.linalg.norm(goal_pos - load_pos)
    ori_err = quat_angle(goal_quat, load_quat)
    down = downwash_distance(mav_pos, thrust_axis, load_pos, load_normal)
    terms = {
        "pos": w["pos_scale"] * jnp.exp(-w["pos_sharpness"] * pos_err),
        "ori": w["ori_scale"] * jnp.exp(-w["ori_sharpness"] * ori_err),
        "down": w["down_scale"] * (1.0 - jnp.exp(-w["down_sharpness"] * down)),
        "act": w["act_scale"] * jnp.exp(-jnp.sum(((action - prev_action) / n) ** 2)),
        "br": w["br_scale"] * jnp.exp(-jnp.linalg.norm(body_rate_cmd / n)),
        "thrust": w["thrust_scale"] * jnp.exp(-jnp.max(rotor_thrust / thrust_max_n)),
    }
    return {k: v * dt for k, v in terms.items()}
