"""The multi-agent cable-suspended-load env: a Brax `PipelineEnv` over MJX.

One policy step (100 Hz) runs three physics substeps (300 Hz); in each, every MAV's low-level
chain (filters, action-space adapter, INDI) turns the agent's action into rotor-speed commands,
the first-order rotors respond, and the resulting thrust and drag torque enter the physics as
`xfrc_applied`. Variants (action space, observation set, critic, load-mass randomisation) are
picked here at construction; the traced code never branches on a name.

The reward weights are data, not constants of the compiled step: `reset` puts them into
`state.info["reward_weights"]` (`task_data`) and `step` reads them from there, so envs that
differ only in their weights lower to the same program (a tuning study compiles it once).

Sensor timing: MuJoCo positions and velocities read after `mjx.step` belong to the start of that
step, so the low-level controller and the observations see the plant one physics step (3.3 ms)
late — a fixed, realistic sensing delay shared by training and evaluation.
"""

import dataclasses
import math

import jax
import jax.numpy as jnp
import numpy as np
from brax.envs.base import PipelineEnv, State

from multilift import constants as c
from multilift.control.adapters import Measurement, init_controller_state, make_action_space
from multilift.control.params import MavParams
from multilift.control.rotor import body_wrench, rotor_speed_step, rotor_thrusts
from multilift.envs.config import REWARD_TERMS, EnvConfig
from multilift.envs.kinematics import Kinematics, read_kinematics
from multilift.envs.observations import (
    CRITICS,
    OBSERVATIONS,
    SHARED_INPUT_CRITICS,
    critic_size,
    flatten_history,
    observation_size,
    stack_history,
)
from multilift.envs.perturbations import (
    delay,
    downwash_force,
    gust_step,
    noisy_kinematics,
    quadratic_drag,
)
from multilift.envs.rewards import reward_terms, weight_vector
from multilift.envs.sampling import sample_goal, sample_spawn
from multilift.envs.terminations import make_terminations
from multilift.envs.variants import check_variants
from multilift.sim.physics import build_team_model, mav_wrench_xfrc, spawn_qpos
from multilift.sim.rotations import quat_from_euler, quat_from_z, quat_mul
from multilift.sim.statics import hover_mav_forces_n

# numpy, not jnp: importing this module must not start a JAX backend (train.deterministic)
_GRAVITY = np.array([0.0, 0.0, -c.GRAVITY_M_S2], np.float32)


class MultiLiftEnv(PipelineEnv):
    """N MAVs carrying one load to a goal pose; actions [N, A] in [-1, 1]."""

    def __init__(self, cfg: EnvConfig, mav: MavParams | None = None):
        check_variants(cfg)  # a config built without env_config (dataclasses.replace)
        team = cfg.team
        self.cfg = cfg
        # Evaluation may integrate finer than the 300 Hz control rate (k physics steps each).
        self._physics_per_control = cfg.perturbations.physics_substeps
        physics_team = dataclasses.replace(
            team, timestep_s=team.timestep_s / self._physics_per_control)
        self.team_model = build_team_model(physics_team)
        super().__init__(self.team_model.sys, backend="mjx", n_frames=c.SUBSTEPS_PER_POLICY_STEP)
        self.idx = self.team_model.idx
        self.mav = mav or MavParams(mass_kg=team.mav_mass_kg, inertia_kg_m2=team.mav_inertia_kg_m2)
        self.adapter = make_action_space(cfg.action_space, self.mav, **cfg.action_scales)
        self.pert = cfg.perturbations
        # The plant's rotors may differ from the model the controller was tuned on.
        self.plant = dataclasses.replace(
            self.mav, tau_s=self.mav.tau_s * self.pert.rotor_tau_scale,
            thrust_coeff_n_s2=self.mav.thrust_coeff_n_s2 * self.pert.thrust_coeff_scale,
        )
        self.num_agents = team.num_mavs
        self._obs_fn = OBSERVATIONS[cfg.observation]
        self._critic_fn = CRITICS[cfg.critic]
        self._obs_dim = observation_size(cfg.observation, self.num_agents)
        self._mass_range = cfg.load_mass_range_kg
        self._terminations, self.termination_causes = make_terminations(cfg)

    # ---- sizes -------------------------------------------------------------------------------
    @property
    def dt(self) -> float:
        """Policy step (s): control substeps x control period, whatever the physics step."""
        return self.cfg.team.timestep_s * self._n_frames

    @property
    def action_size(self) -> int:
        """Per-agent action width."""
        return self.adapter.action_size

    @property
    def observation_size(self) -> dict[str, int]:
        """Per-agent widths of the actor and critic inputs."""
        actor = self.cfg.history * self._obs_dim
        return {"actor": actor, "critic": critic_size(self.cfg.critic, self.num_agents, actor)}

    @property
    def critic_input_shared(self) -> bool:
        """Whether every agent's critic sees the same input (`SHARED_INPUT_CRITICS`)."""
        return self.cfg.critic in SHARED_INPUT_CRITICS

    @property
    def task_data(self) -> dict[str, np.ndarray]:
        """`state.info` entries fixed for a task but read by `step` as data (the reward weights
        [9]): an auto-reset carries them over, a compiled rollout may take them as arguments."""
        return {"reward_weights": weight_vector(self.cfg.reward)}

    # ---- physics helpers ---------------------------------------------------------------------
    def _system(self, load_mass_kg: jax.Array):
        """The MJX model with the load mass (and its inertia, scaled alike) of this episode."""
        if self._mass_range is None:
            return self.sys
        b = self.idx.load_body
        scale = load_mass_kg / self.cfg.team.load_mass_kg
        return self.sys.replace(
            body_mass=self.sys.body_mass.at[b].set(load_mass_kg),
            body_inertia=self.sys.body_inertia.at[b].multiply(scale),
        )

    def _measure(self, k: Kinematics, prev_vel, rotor_speed, key=None) -> Measurement:
        """What each MAV's sensors report; noise-free without a key."""
        rot_t = jnp.swapaxes(k.mav_rot, -1, -2)
        accel_world = (k.mav_vel - prev_vel) / self.mav.dt_s
        accel_noise, speed_noise = 0.0, 0.0
        if key is not None:
            k_acc, k_rotor = jax.random.split(key)
            accel_noise = self.pert.accel_noise_m_s2 * jax.random.normal(k_acc, accel_world.shape)
            speed_noise = self.pert.rotor_speed_noise_rad_s * jax.random.normal(
                k_rotor, rotor_speed.shape)
        return Measurement(
            rot=k.mav_rot,
            vel_world=k.mav_vel,
            ang_vel_body=jnp.einsum("nij,nj->ni", rot_t, k.mav_ang),
            specific_force_body=jnp.einsum("nij,nj->ni", rot_t, accel_world - _GRAVITY)
            + accel_noise,
            rotor_speed=rotor_speed + speed_noise,
        )

    def _cable_tension(self, k: Kinematics, prev_vel, thrust_world) -> jax.Array:
        """[N] pull of each cable on its MAV along the last segment (N), from MAV dynamics."""
        accel = (k.mav_vel - prev_vel) / self.mav.dt_s
        cable_force = self.mav.mass_kg * (accel - _GRAVITY) - thrust_world
        last_dir = (k.seg_end[:, -1] - k.seg_start[:, -1]) / self.idx.segment_length_m
        return -jnp.sum(cable_force * last_dir, -1)

    # ---- observations ------------------------------------------------------------------------
    def _observe(self, k: Kinematics, goal: dict, history, obs_queue, key):
        """Actor sees noisy, possibly delayed poses; the critic (training only) sees the truth."""
        sensed = noisy_kinematics(key, k, self.pert) if self.pert.sensing_noise else k
        obs_queue, delayed = delay(obs_queue, self._obs_fn(sensed, goal))
        history = stack_history(history, delayed)
        actor = flatten_history(history)
        return {"actor": actor, "critic": self._critic_fn(actor, k, goal)}, history, obs_queue

    # ---- Env API -----------------------------------------------------------------------------
    def _hover_spawn(self, load_mass_kg: jax.Array, key: jax.Array):
        """MAV attitudes [N, 4] (ball joints, load frame) and rotor speeds [N, 4] of the hover.

        Each MAV's thrust axis lies along its quasi-static hover force for this load mass; its
        heading is the load's (the shortest rotation takes body z onto the force). With
        `sampling.spawn_perturbation_deg` > 0 roll and pitch are perturbed around that attitude.
        """
        force = jnp.asarray(hover_mav_forces_n(self.cfg.team, load_mass_kg), jnp.float32)
        thrust = jnp.linalg.norm(force, axis=-1)
        quat = quat_from_z(force / thrust[:, None])
        tilt = math.radians(self.cfg.sampling.spawn_perturbation_deg)
        if tilt > 0:
            roll, pitch = jax.random.uniform(key, (2, self.num_agents), minval=-tilt, maxval=tilt)
            quat = quat_mul(quat, quat_from_euler(roll, pitch, jnp.zeros_like(roll)))
        speed = jnp.sqrt(thrust / (4 * self.plant.thrust_coeff_n_s2))
        return quat, jnp.broadcast_to(speed[:, None], (self.num_agents, 4))

    def _perturbed_cables(self, q: jax.Array, key: jax.Array) -> jax.Array:
        """qpos with every cable hinge moved by U(+-spawn_perturbation_deg) (none when 0)."""
        tilt = math.radians(self.cfg.sampling.spawn_perturbation_deg)
        if tilt == 0:
            return q
        hinges = self.idx.cable_qpos.ravel()
        return q.at[hinges].add(jax.random.uniform(key, hinges.shape, minval=-tilt, maxval=tilt))

    def reset(self, rng: jax.Array) -> State:
        """Fresh spawn and goal, the team hovering: MAVs along their hover forces, rotors, filters
        and the external-force estimate at that equilibrium (perturbed only on request)."""
        k_spawn, k_goal, k_mass = jax.random.split(rng, 3)
        load_pos, load_quat = sample_spawn(k_spawn, self.cfg.sampling)
        goal = sample_goal(k_goal, self.cfg.sampling)
        lo, hi = self._mass_range or (self.cfg.team.load_mass_kg,) * 2
        load_mass = jax.random.uniform(k_mass, (), minval=lo, maxval=hi)
        k_mav, k_cable = jax.random.split(jax.random.fold_in(rng, 11))
        mav_quat, rotor_speed = self._hover_spawn(load_mass, k_mav)
        q = self._perturbed_cables(spawn_qpos(self.team_model, load_pos, load_quat, mav_quat),
                                   k_cable)
        data = self._pipeline.init(self._system(load_mass), q, jnp.zeros(self.sys.nv))
        k = read_kinematics(data, self.idx)
        n = self.num_agents
        thrust, _ = body_wrench(rotor_speed, self.plant)
        thrust_world = k.mav_rot[:, :, 2] * thrust[:, None]
        pert_key = jax.random.fold_in(rng, 7)  # keeps the spawn/goal draws of unperturbed envs
        ctrl = init_controller_state(self.mav, (n,), self._measure(k, k.mav_vel, rotor_speed))
        first = self._obs_fn(k, goal)
        history = jnp.broadcast_to(first, (self.cfg.history, n, self._obs_dim))
        obs_queue = jnp.broadcast_to(first, (self.pert.obs_latency_steps, n, self._obs_dim))
        obs, history, obs_queue = self._observe(k, goal, history, obs_queue, pert_key)
        info = {
            "goal": goal,
            "load_mass_kg": load_mass,
            "rotor_speed": rotor_speed,
            "ctrl": ctrl,
            "prev_mav_vel": k.mav_vel,
            "prev_thrust_world": thrust_world,
            "tension_n": self._cable_tension(k, k.mav_vel, thrust_world),
            "body_rate_cmd": jnp.zeros((n, 3)),
            "prev_action": jnp.zeros((n, self.action_size)),
            "history": history,
            "obs_queue": obs_queue,
            "cmd_queue": jnp.zeros((self.pert.cmd_latency_substeps, n, self.action_size)),
            "pert_key": pert_key,
            "gust": jnp.zeros(3),
            "time_s": jnp.zeros(()),
            "applied_actions": jnp.zeros((self._n_frames, n, self.action_size)),
            **{k: jnp.asarray(v) for k, v in self.task_data.items()},
        }
        metrics = {f"reward/{t}": jnp.zeros(()) for t in REWARD_TERMS}
        metrics.update({f"termination/{t}": jnp.zeros(()) for t in self.termination_causes})
        return State(data, obs, jnp.zeros(()), jnp.zeros(()), metrics, info)

    def _external_forces(self, k: Kinematics, thrust_axis, thrust, wind):
        """Aerodynamic forces [N, 3] on the MAVs and [3] on the load (zero when switched off)."""
        p = self.pert
        mav = quadratic_drag(k.mav_vel, wind, p.mav_drag_coeff)
        load = quadratic_drag(k.load_vel, wind, p.load_drag_coeff)
        load = load + downwash_force(k.mav_pos, thrust_axis, thrust, k.load_pos, p)
        return mav, load

    def _powered(self, time_s) -> jax.Array:
        """[N] bool: which MAVs have power at time_s (a failed MAV loses it at failure_time_s)."""
        return ((jnp.arange(self.num_agents) != self.pert.failed_mav)
                | (time_s < self.pert.failure_time_s))

    def _substep(self, sys, wind, carry, action):
        data, rotor_speed, ctrl, prev_vel, prev_thrust, cmd_queue, key, time_s = carry
        key, k_meas = jax.random.split(key)
        k = read_kinematics(data, self.idx)
        meas = self._measure(k, prev_vel, rotor_speed, k_meas)
        cmd_queue, applied = delay(cmd_queue, action)
        cmd, ctrl = self.adapter.command(applied, meas, ctrl)
        # A failed MAV has lost power: its rotors stop and it hangs from its cable.
        powered = self._powered(time_s).astype(rotor_speed.dtype)
        rotor_speed = rotor_speed_step(rotor_speed, cmd.speed_cmd, self.plant) * powered[:, None]
        thrust, torque_body = body_wrench(rotor_speed, self.plant)
        axis = k.mav_rot[:, :, 2]
        force = axis * thrust[:, None]
        torque = jnp.einsum("nij,nj->ni", k.mav_rot, torque_body)
        if self.pert.aerodynamics:
            drag, load_force = self._external_forces(k, axis, thrust, wind)
            xfrc = mav_wrench_xfrc(self.team_model, force + drag, torque)
            xfrc = xfrc.at[self.idx.load_body, :3].add(load_force)
        else:
            xfrc = mav_wrench_xfrc(self.team_model, force, torque)
        data = data.replace(xfrc_applied=xfrc)
        if self._physics_per_control == 1:
            data = self._pipeline.step(sys, data, jnp.zeros(self.sys.nu))
        else:
            data = jax.lax.fori_loop(
                0, self._physics_per_control,
                lambda _, d: self._pipeline.step(sys, d, jnp.zeros(self.sys.nu)), data,
            )
        carry = (data, rotor_speed, ctrl, k.mav_vel, force, cmd_queue, key,
                 time_s + self.mav.dt_s)
        return carry, (cmd.body_rate_cmd, prev_thrust, applied)

    def step(self, state: State, action: jax.Array) -> State:
        """Advance 1/100 s with action [N, A] in [-1, 1]."""
        info = state.info
        action = jnp.clip(action, -1.0, 1.0)
        sys = self._system(info["load_mass_kg"])
        key, k_sub, k_gust, k_obs = jax.random.split(info["pert_key"], 4)
        gust = gust_step(k_gust, info["gust"], self.pert, self.dt)
        wind = jnp.asarray(self.pert.wind_mean_m_s, jnp.float32) + gust
        carry = (state.pipeline_state, info["rotor_speed"], info["ctrl"], info["prev_mav_vel"],
                 info["prev_thrust_world"], info["cmd_queue"], k_sub, info["time_s"])
        with jax.default_matmul_precision("highest"):
            carry, (rate_cmds, thrust_hist, applied) = jax.lax.scan(
                lambda cr, _: self._substep(sys, wind, cr, action), carry, None,
                length=self._n_frames,
            )
        data, rotor_speed, ctrl, prev_vel, thrust_world, cmd_queue, _, time_s = carry
        k = read_kinematics(data, self.idx)
        # k and prev_vel are the last two sensed states; the step between them applied the force
        # that the last substep received as its previous thrust.
        tension = self._cable_tension(k, prev_vel, thrust_hist[-1])
        goal = info["goal"]
        terms = reward_terms(
            load_pos=k.load_pos, load_quat=k.load_quat, load_normal=k.load_rot[:, 2],
            goal_pos=goal["pos"], goal_quat=goal["quat"], mav_pos=k.mav_pos,
            thrust_axis=k.mav_rot[:, :, 2], action=action, prev_action=info["prev_action"],
            body_rate_cmd=self.adapter.commanded_rates(action),
            rotor_thrust=rotor_thrusts(rotor_speed, self.plant),
            thrust_max_n=self.mav.thrust_max_n, weights=info["reward_weights"], dt=self.dt,
        )
        causes = self._terminations(k, tension, self._powered(time_s))
        done = jnp.any(jnp.stack(list(causes.values()))).astype(jnp.float32)
        obs, history, obs_queue = self._observe(k, goal, info["history"], info["obs_queue"], k_obs)
        obs = jax.tree_util.tree_map(lambda x: jnp.where(jnp.isfinite(x), x, 0.0), obs)
        reward = jnp.where(done > 0, 0.0, sum(terms.values()))
        info = dict(info)
        info.update(
            rotor_speed=rotor_speed, ctrl=ctrl, prev_mav_vel=prev_vel,
            prev_thrust_world=thrust_world, tension_n=tension, body_rate_cmd=rate_cmds[-1],
            prev_action=action, history=history, obs_queue=obs_queue, cmd_queue=cmd_queue,
            pert_key=key, gust=gust, time_s=time_s, applied_actions=applied,
        )
        metrics = {f"reward/{t}": v for t, v in terms.items()}
        metrics.update({f"termination/{t}": v.astype(jnp.float32) for t, v in causes.items()})
        return state.replace(pipeline_state=data, obs=obs, reward=reward, done=done,
                             metrics=metrics, info=info)

