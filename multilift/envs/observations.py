"""Per-agent observation sets and critic inputs (docs/task.md "Observations"); all world frame.

Each observation function maps (kinematics, goal) to one row per agent, [N, D]. The registry
below is what the env selects from at construction; nothing branches on the name when traced.
"""

from collections.abc import Callable

import jax
import jax.numpy as jnp

from multilift.envs.kinematics import Kinematics, body_state
from multilift.sim.rotations import quat_to_mat


def goal_state(k: Kinematics, goal: dict) -> jax.Array:
    """x_G = [p_goal - p_L (3), rotation load->goal R_goal R_L^T (9)]; goal = {"pos", "quat"}."""
    rot = quat_to_mat(goal["quat"]) @ k.load_rot.T
    return jnp.concatenate([goal["pos"] - k.load_pos, rot.reshape(9)])


def load_state(k: Kinematics) -> jax.Array:
    """x_L [18]."""
    return body_state(k.load_pos, k.load_rot, k.load_vel, k.load_ang)


def mav_states(k: Kinematics) -> jax.Array:
    """x_i for every MAV, [N, 18]."""
    return body_state(k.mav_pos, k.mav_rot, k.mav_vel, k.mav_ang)


def global_state(k: Kinematics, goal: dict) -> jax.Array:
    """s = [x_L, x_G, x_1 .. x_N], [18 + 12 + 18 N]."""
    return jnp.concatenate([load_state(k), goal_state(k, goal), mav_states(k).reshape(-1)])


def _tile(v: jax.Array, n: int) -> jax.Array:
    return jnp.broadcast_to(v, (n,) + v.shape)


def partial_obs(k: Kinematics, goal: dict) -> jax.Array:
    """[p_L, R_L, e_i, p_i, R_i, v_i, w_i, d_G, R_G] in the authors' order; [N, 42 + N]."""
    n = k.mav_pos.shape[0]
    load = jnp.concatenate([k.load_pos, k.load_rot.reshape(9)])
    return jnp.concatenate(
        [_tile(load, n), jnp.eye(n), mav_states(k), _tile(goal_state(k, goal), n)], -1
    )


def _others_positions(k: Kinematics) -> jax.Array:
    """[N, 3 (N - 1)]: for agent i the positions of MAVs i+1, i+2, ... (cyclic)."""
    n = k.mav_pos.shape[0]
    order = (jnp.arange(n)[:, None] + jnp.arange(1, n)[None, :]) % n
    return k.mav_pos[order].reshape(n, 3 * (n - 1))


def augmented_obs(k: Kinematics, goal: dict) -> jax.Array:
    """[x_L, x_G, p_j (j != i), x_i, e_i]; [N, 48 + 3 (N - 1) + N]."""
    n = k.mav_pos.shape[0]
    shared = jnp.concatenate([load_state(k), goal_state(k, goal)])
    return jnp.concatenate([_tile(shared, n), _others_positions(k), mav_states(k), jnp.eye(n)], -1)


def full_obs(k: Kinematics, goal: dict) -> jax.Array:
    """[s, e_i]; [N, 30 + 18 N + N]."""
    n = k.mav_pos.shape[0]
    return jnp.concatenate([_tile(global_state(k, goal), n), jnp.eye(n)], -1)


OBSERVATIONS: dict[str, Callable[[Kinematics, dict], jax.Array]] = {
    "partial": partial_obs,
    "augmented": augmented_obs,
    "full": full_obs,
}


def observation_size(name: str, num_agents: int) -> int:
    """Per-step observation width of a set, without history."""
    n = num_agents
    return {"partial": 42 + n, "augmented": 48 + 3 * (n - 1) + n, "full": 30 + 19 * n}[name]


def stack_history(history: jax.Array, obs: jax.Array) -> jax.Array:
    """Push obs [N, D] into history [H, N, D] (oldest first) and return the new history."""
    return jnp.concatenate([history[1:], obs[None]], 0)


def flatten_history(history: jax.Array) -> jax.Array:
    """[H, N, D] -> [N, H * D], oldest step first."""
    h, n, d = history.shape
    return jnp.transpose(history, (1, 0, 2)).reshape(n, h * d)


def centralized_critic(actor_obs: jax.Array, k: Kinematics, goal: dict) -> jax.Array:
    """Every agent's critic sees the global state s; [N, 30 + 18 N]."""
    return _tile(global_state(k, goal), actor_obs.shape[0])


def local_critic(actor_obs: jax.Array, k: Kinematics, goal: dict) -> jax.Array:
    """Each agent's critic sees only its own (history-stacked) observation; [N, H D]."""
    return actor_obs


CRITICS = {"centralized": centralized_critic, "local": local_critic}
# Critics whose input is the same for every agent of a team (the tiled global state): their
# value is one number per env step, which the trainer may compute once.
SHARED_INPUT_CRITICS = ("centralized",)


def critic_size(name: str, num_agents: int, actor_size: int) -> int:
    """Per-agent critic input width."""
    return 30 + 18 * num_agents if name == "centralized" else actor_size
