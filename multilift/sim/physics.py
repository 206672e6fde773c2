"""MJX physics for a team: model upload, name-based indices, wrench application, stepping.

Physics always runs under `jax.default_matmul_precision("highest")`: on an H100 the default and
"high" precisions let a hovering model go NaN within a second (docs/plant.md), at no speed gain.

On XLA:CPU the uploaded model keeps its mass matrix sparse, factored by MJX's own LDL in JAX,
never by LAPACK (issue 2). jaxlib 0.10's CPU Cholesky (`lapack_spotrf_ffi`) splits a large enough
batch (64 envs of the 42-dof N = 4 model) into tasks on XLA's intra-op thread pool and blocks its
own pool thread until they are done. Each MJX step factors two matrices that XLA may run at once
(M in `forward`, M + h D in the Euler integrator's implicit damping); when both take a pool
thread on this 2-core machine, no thread is left for their tasks and the program waits forever.
GPUs keep MJX's default (dense below 60 dofs, where it is fastest there).
"""

import copy
import dataclasses

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from brax.io import mjcf as brax_mjcf
from mujoco import mjx

from multilift.sim.mjcf import body_names, build_model
from multilift.sim.team import TeamConfig

PHYSICS_PRECISION = "highest"


@dataclasses.dataclass(frozen=True)
class TeamIndices:
    """Body, joint and address indices looked up by name once at construction."""

    load_body: int
    mav_bodies: np.ndarray  # [N]
    cable_bodies: np.ndarray  # [N, S], segment 0 at the load
    load_qpos: int  # address of the load free joint (pos 3, quat 4)
    mav_qpos: np.ndarray  # [N] addresses of the MAV ball joints (quat 4)
    cable_qpos: np.ndarray  # [N, S, 2] addresses of the segment hinges (x, y), segment 0 first
    cable_length_m: float
    segment_length_m: float

    @classmethod
    def from_model(cls, model: mujoco.MjModel, team: TeamConfig) -> "TeamIndices":
        names = body_names(team)

        def bid(name: str) -> int:
            return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)

        def qadr(name: str) -> int:
            return int(model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)])

        return cls(
            load_body=bid("load"),
            mav_bodies=np.array([bid(n) for n in names["mavs"]]),
            cable_bodies=np.array([[bid(n) for n in cable] for cable in names["cables"]]),
            load_qpos=qadr("load"),
            mav_qpos=np.array([qadr(n) for n in names["mavs"]]),
            cable_qpos=np.array([[[qadr(f"{seg}_{a}") for a in "xy"] for seg in cable]
                                 for cable in names["cables"]]),
            cable_length_m=team.cable_length_m,
            segment_length_m=team.cable_length_m / team.segments,
        )


@dataclasses.dataclass(frozen=True)
class TeamModel:
    """A team's native model, its brax/MJX system and its indices."""

    team: TeamConfig
    mj_model: mujoco.MjModel
    sys: object  # brax.System (an mjx.Model)
    idx: TeamIndices


def mjx_source(mj_model: mujoco.MjModel) -> mujoco.MjModel:
    """The model MJX uploads: a copy (brax edits what it loads), with a sparse mass matrix on
    XLA:CPU (module docstring); the native model is left as built."""
    source = copy.deepcopy(mj_model)
    if jax.default_backend() == "cpu":
        source.opt.jacobian = mujoco.mjtJacobian.mjJAC_SPARSE
    return source


def build_team_model(team: TeamConfig) -> TeamModel:
    """Generate, compile and upload the team model."""
    mj_model = build_model(team)
    sys = brax_mjcf.load_model(mjx_source(mj_model))
    return TeamModel(team, mj_model, sys, TeamIndices.from_model(mj_model, team))


def spawn_qpos(tm: TeamModel, load_pos: jax.Array, load_quat: jax.Array,
               mav_quat: jax.Array | None = None) -> jax.Array:
    """Nominal-shape qpos with the load at `load_pos` [3] and orientation `load_quat` [4].

    `mav_quat` [N, 4] sets each MAV's ball joint: its attitude in the load frame (the joint's
    zero is the load's attitude), so a tilt given there turns with the load's heading. None:
    every MAV has the load's attitude.
    """
    q = jnp.asarray(tm.mj_model.qpos0, dtype=jnp.float32)
    a = tm.idx.load_qpos
    q = q.at[a : a + 3].set(load_pos).at[a + 3 : a + 7].set(load_quat)
    if mav_quat is not None:
        q = q.at[tm.idx.mav_qpos[:, None] + np.arange(4)].set(mav_quat)
    return q


def mav_wrench_xfrc(tm: TeamModel, force_world: jax.Array, torque_world: jax.Array) -> jax.Array:
    """xfrc_applied [nbody, 6] carrying each MAV's force and torque [N, 3] (world frame)."""
    xfrc = jnp.zeros((tm.mj_model.nbody, 6), dtype=force_world.dtype)
    return xfrc.at[tm.idx.mav_bodies].set(jnp.concatenate([force_world, torque_world], -1))


def physics_step(sys, data: mjx.Data) -> mjx.Data:
    """One MJX step at full matmul precision."""
    with jax.default_matmul_precision(PHYSICS_PRECISION):
        return mjx.step(sys, data)


def total_energy(mj_model: mujoco.MjModel, mj_data: mujoco.MjData) -> float:
    """Potential + kinetic energy (J) of a native state."""
    mujoco.mj_forward(mj_model, mj_data)
    mujoco.mj_energyPos(mj_model, mj_data)
    mujoco.mj_energyVel(mj_model, mj_data)
    return float(mj_data.energy[0] + mj_data.energy[1])
