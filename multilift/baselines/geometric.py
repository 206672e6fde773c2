"""Centralized geometric cascade for N MAVs carrying one cable-suspended load.

Model: the load is a rigid body (nominal mass plus half of every cable, nominal inertia), each
cable a massless rigid link of length L from its attachment point to its MAV, and every MAV an
acceleration-controlled point: the shared low-level chain (acceleration controller with
external-force estimation, then INDI) makes MAV i follow an acceleration reference whatever its
cable pulls. The cascade, once per policy step (100 Hz), all in the world frame:

1. Load pose error -> desired load accelerations (PD + reference feed-forward):
       a_L = a_ref + kp sat(p_G - p_L) + kd (v_ref - v_L),   |a_L| <= max_acc
       alpha = kr phi - kw w_L,   phi = rotation vector of R_G R_L^T,   |alpha| <= max_ang_acc
2. Desired wrench on the load: F = m (a_L + g z), M = J alpha + w x J w (J in the world frame).
3. Cable-force allocation (`allocation.allocate_cable_forces`): minimum-norm forces plus the
   null-space part of the nominal hover distribution, tensions kept in [T_min, T_max].
4. Per-MAV acceleration references: the desired acceleration of its attachment point
   (a_L + alpha x r_i + w x (w x r_i)) plus a PD pulling the MAV onto the point L along the
   allocated cable direction from its attachment (kc, dc). Along the cable the rigid link takes
   up the difference as tension; across it, the PD steers the cable direction.

The references go out as the env's ACC / ACCBR action (acceleration / acc_scale, no body-rate
feed-forward), through the same adapter and INDI loop as the learned policy. The controller is
centralized: it reads the whole team's state from the `full` observation set (every agent's row
holds the global state), so it sees the same pose noise and observation latency as a policy.
With a history of 3 frames it also reads the goal's velocity and acceleration by finite
differences; a jump in the goal (faster than `max_ff_speed_m_s`) carries no feed-forward.
Its model is the nominal team: scenario changes (heavier load, failed MAV) are unknown to it.
"""

import dataclasses
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from multilift import constants as c
from multilift.baselines.allocation import allocate_cable_forces
from multilift.baselines.config import GeometricGains
from multilift.envs.config import EnvConfig
from multilift.envs.observations import observation_size
from multilift.sim.rotations import rotation_vector
from multilift.sim.statics import hover_tensions_n
from multilift.sim.team import TeamConfig

HISTORY = 3  # frames: the goal's position, velocity and acceleration by finite differences
ACTION_SPACES = ("acc", "accbr")  # adapters whose first three entries are an acceleration


@dataclasses.dataclass(frozen=True)
class LoadModel:
    """What the controller knows of the team (nominal values)."""

    mass_kg: float  # load plus half of every cable
    inertia_kg_m2: np.ndarray  # [3] principal, load frame
    attachments_m: np.ndarray  # [N, 3] load frame, from the body origin
    com_m: np.ndarray  # [3] centre of mass, load frame
    cable_length_m: float
    hover_forces_n: np.ndarray  # [N, 3] nominal cable forces on the load, load frame

    @classmethod
    def from_team(cls, team: TeamConfig) -> "LoadModel":
        """The nominal model of a team config."""
        forces = hover_tensions_n(team)[:, None] * team.cable_directions()
        return cls(mass_kg=team.load_mass_kg + team.num_mavs * team.cable_mass_kg / 2,
                   inertia_kg_m2=np.asarray(team.load_inertia_kg_m2, float),
                   attachments_m=team.attachment_points(),
                   com_m=np.asarray(team.load_com_offset_m, float),
                   cable_length_m=team.cable_length_m, hover_forces_n=forces)


class TeamState(NamedTuple):
    """One frame of the `full` observation, unpacked (world frame)."""

    load_pos: jax.Array  # [3]
    load_rot: jax.Array  # [3, 3] world-from-load
    load_vel: jax.Array  # [3]
    load_ang: jax.Array  # [3]
    goal_pos: jax.Array  # [3]
    goal_from_load: jax.Array  # [3, 3] R_G R_L^T
    mav_pos: jax.Array  # [N, 3]
    mav_vel: jax.Array  # [N, 3]


def read_full_frame(frame: jax.Array, n: int) -> TeamState:
    """Unpack one frame [30 + 19 N] of `observations.full_obs` (the global state s, then e_i)."""
    mavs = frame[30:30 + 18 * n].reshape(n, 18)
    return TeamState(load_pos=frame[0:3], load_rot=frame[3:12].reshape(3, 3),
                     load_vel=frame[12:15], load_ang=frame[15:18],
                     goal_pos=frame[18:21] + frame[0:3], goal_from_load=frame[21:30].reshape(3, 3),
                     mav_pos=mavs[:, 0:3], mav_vel=mavs[:, 12:15])


def _clip_norm(v: jax.Array, limit: float) -> jax.Array:
    norm = jnp.linalg.norm(v, axis=-1, keepdims=True)
    return v * jnp.minimum(1.0, limit / jnp.maximum(norm, 1e-9))


def _below(v: jax.Array, limit: float) -> jax.Array:
    """v where |v| <= limit, else zero (a jump has no derivative to feed forward)."""
    return jnp.where(jnp.linalg.norm(v) <= limit, v, 0.0)


def goal_feedforward(goal_pos: jax.Array, dt: float, max_speed: float, max_acc: float):
    """Velocity and acceleration [3] of the goal from its last three positions [3, 3]; a
    faster motion (a jump) feeds nothing forward."""
    vel = _below((goal_pos[2] - goal_pos[1]) / dt, max_speed)
    acc = (goal_pos[2] - 2.0 * goal_pos[1] + goal_pos[0]) / dt**2
    return vel, _below(acc, max_acc) * (jnp.linalg.norm(vel) > 0)


def read_team(obs: jax.Array, n: int, width: int, dt: float, max_ff_speed: float,
              max_ff_acc: float):
    """(TeamState of the newest frame, goal velocity [3], goal acceleration [3]) of a `full`
    observation with HISTORY frames, obs [N, HISTORY * width] (every row holds the global state)."""
    frames = obs[0].reshape(HISTORY, width)
    states = [read_full_frame(f, n) for f in frames]
    goal_vel, goal_acc = goal_feedforward(jnp.stack([s.goal_pos for s in states]), dt,
                                          max_ff_speed, max_ff_acc)
    return states[-1], goal_vel, goal_acc


def acceleration_action(acc: jax.Array, scale: float, size: int) -> jax.Array:
    """ACC / ACCBR action [N, size] of MAV accelerations [N, 3] (no body-rate feed-forward)."""
    n = acc.shape[0]
    return jnp.clip(jnp.zeros((n, size)).at[:, :3].set(acc / scale), -1.0, 1.0)


def mav_acceleration_references(s: TeamState, goal_vel, goal_acc, model: LoadModel,
                                gains: GeometricGains) -> jax.Array:
    """The cascade of the module docstring: team state -> MAV accelerations [N, 3] (m/s^2)."""
    g = gains
    rot, w = s.load_rot, s.load_ang
    acc = goal_acc + g.pos_kp_1_s2 * _clip_norm(s.goal_pos - s.load_pos, g.max_pos_error_m) \
        + g.pos_kd_1_s * (goal_vel - s.load_vel)
    acc = _clip_norm(acc, g.max_acc_m_s2)
    alpha = g.att_kp_1_s2 * rotation_vector(s.goal_from_load) - g.att_kd_1_s * w
    alpha = _clip_norm(alpha, g.max_ang_acc_rad_s2)
    inertia = rot @ jnp.diag(jnp.asarray(model.inertia_kg_m2, jnp.float32)) @ rot.T
    force = model.mass_kg * (acc + jnp.array([0.0, 0.0, c.GRAVITY_M_S2]))
    moment = inertia @ alpha + jnp.cross(w, inertia @ w)
    attach = jnp.asarray(model.attachments_m, jnp.float32) @ rot.T  # [N, 3] from the origin
    lever = attach - rot @ jnp.asarray(model.com_m, jnp.float32)
    internal = jnp.asarray(model.hover_forces_n, jnp.float32) @ rot.T
    forces = allocate_cable_forces(jnp.concatenate([force, moment]), lever, internal,
                                   g.min_tension_n, g.max_tension_n)
    direction = forces / jnp.linalg.norm(forces, axis=-1, keepdims=True)
    lead = jnp.cross(_clip_norm(rotation_vector(s.goal_from_load), g.lead_att_rad), lever)
    target = s.load_pos + attach + lead + model.cable_length_m * direction
    attach_vel = s.load_vel + jnp.cross(w, attach)
    attach_acc = acc + jnp.cross(alpha, lever) + jnp.cross(w, jnp.cross(w, lever))
    return (attach_acc + g.cable_kp_1_s2 * (target - s.mav_pos)
            + g.cable_kd_1_s * (attach_vel - s.mav_vel))


def full_team_env_config(cfg: EnvConfig) -> EnvConfig:
    """The task of `cfg`, observed as the centralized baselines (geometric, NMPC) need: the
    `full` set, 3 frames."""
    if cfg.action_space not in ACTION_SPACES:
        raise ValueError(f"controller=geometric/nmpc needs action_space in {list(ACTION_SPACES)}, "
                         f"got action_space={cfg.action_space!r}")
    return dataclasses.replace(cfg, observation="full", history=HISTORY)


def make_geometric_controller(env, team: TeamConfig | None = None,
                              gains: GeometricGains | None = None):
    """policy(obs_actor [N, 3 * (30 + 19 N)]) -> action [N, A] for an env of
    `full_team_env_config`; `team` is the model the controller assumes (default: the env's)."""
    cfg = env.cfg
    if cfg.observation != "full" or cfg.history != HISTORY:
        raise ValueError(f"controller=geometric reads observation='full' with history={HISTORY}, "
                         f"got observation={cfg.observation!r}, history={cfg.history}")
    full_team_env_config(cfg)  # checks the action space
    n, gains = env.num_agents, gains or GeometricGains()
    model = LoadModel.from_team(team or cfg.team)
    width = observation_size("full", n)
    scale, size = env.adapter.acc_scale_m_s2, env.action_size

    @jax.jit
    def policy(obs):
        state, goal_vel, goal_acc = read_team(obs, n, width, env.dt, gains.max_ff_speed_m_s,
                                              gains.max_ff_acc_m_s2)
        acc = mav_acceleration_references(state, goal_vel, goal_acc, model, gains)
        return acceleration_action(acc, scale, size)

    return policy
