"""Action spaces: policy action in [-1, 1] -> rotor-speed command through the low-level chain.

Every adapter low-passes the measurements, turns its action into a collective thrust and a
body-rate reference, and hands both to the INDI rate loop. ACCBR, ACC and VEL share one
disturbance-compensating acceleration controller; CTBR goes straight into INDI.
All arrays broadcast over leading batch axes, e.g. [num_agents, ...].
"""

import abc
import dataclasses
from typing import ClassVar, NamedTuple

import jax.numpy as jnp

from multilift.config_types import typed_config
from multilift.control.acceleration import acceleration_controller, external_force
from multilift.control.filters import lowpass, lowpass_coeff
from multilift.control.indi import indi_speed_command
from multilift.control.params import MavParams


class Measurement(NamedTuple):
    """What the MAV's sensors report each physics step."""

    rot: jnp.ndarray  # [..., 3, 3] world-from-body
    vel_world: jnp.ndarray  # [..., 3] m/s
    ang_vel_body: jnp.ndarray  # [..., 3] gyro, rad/s
    specific_force_body: jnp.ndarray  # [..., 3] accelerometer R^T (a_world - g_vec), m/s^2
    rotor_speed: jnp.ndarray  # [..., 4] measured rotor speeds, rad/s


class ControllerState(NamedTuple):
    """Low-pass filter memories (all filtered with MavParams.filter_cutoff_hz)."""

    speed_filt: jnp.ndarray  # [..., 4] rad/s
    gyro_filt: jnp.ndarray  # [..., 3] rad/s
    gyro_filt_prev: jnp.ndarray  # [..., 3] rad/s, one dt earlier (for alpha_filt)
    accel_filt: jnp.ndarray  # [..., 3] specific force, body frame, m/s^2


class Command(NamedTuple):
    """Low-level outputs of one step."""

    speed_cmd: jnp.ndarray  # [..., 4] rotor-speed command, rad/s
    body_rate_cmd: jnp.ndarray  # [..., 3] rate reference fed to INDI, body, rad/s
    thrust_cmd: jnp.ndarray  # [...] collective thrust, N


def init_controller_state(
    p: MavParams, batch_shape: tuple[int, ...], measurement: Measurement | None = None
) -> ControllerState:
    """Filter memories [*batch_shape, ...] at hover, or at `measurement` when given."""
    if measurement is None:
        speed = jnp.full(4, p.hover_speed_rad_s)
        gyro = jnp.zeros(3)
        accel = jnp.array([0.0, 0.0, p.gravity_m_s2])
    else:
        speed, gyro = measurement.rotor_speed, measurement.ang_vel_body
        accel = measurement.specific_force_body
    speed = jnp.broadcast_to(speed, (*batch_shape, 4))
    gyro = jnp.broadcast_to(gyro, (*batch_shape, 3))
    return ControllerState(speed, gyro, gyro, jnp.broadcast_to(accel, (*batch_shape, 3)))


def update_filters(state: ControllerState, meas: Measurement, p: MavParams) -> ControllerState:
    """Advance every filter by one step with the new measurement."""
    coeff = lowpass_coeff(p.filter_cutoff_hz, p.dt_s)
    return ControllerState(
        speed_filt=lowpass(state.speed_filt, meas.rotor_speed, coeff),
        gyro_filt=lowpass(state.gyro_filt, meas.ang_vel_body, coeff),
        gyro_filt_prev=state.gyro_filt,
        accel_filt=lowpass(state.accel_filt, meas.specific_force_body, coeff),
    )


@dataclasses.dataclass(frozen=True)
class ActionSpace(abc.ABC):
    """Base adapter: subclasses set `name`, `action_size` and implement `references`."""

    name: ClassVar[str]
    action_size: ClassVar[int]
    params: MavParams = dataclasses.field(default_factory=MavParams)

    def command(
        self, action: jnp.ndarray, meas: Measurement, state: ControllerState
    ) -> tuple[Command, ControllerState]:
        """One 300 Hz step: action [..., A] in [-1, 1] (clipped) -> (Command, new state)."""
        p = self.params
        state = update_filters(state, meas, p)
        thrust, rate_ref = self.references(jnp.clip(action, -1.0, 1.0), meas, state)
        speed_cmd = indi_speed_command(
            rate_ref,
            thrust,
            meas.ang_vel_body,
            state.gyro_filt,
            state.gyro_filt_prev,
            state.speed_filt,
            p,
        )
        return Command(speed_cmd, rate_ref, thrust), state

    @abc.abstractmethod
    def references(
        self, action: jnp.ndarray, meas: Measurement, state: ControllerState
    ) -> tuple[jnp.ndarray, jnp.ndarray]:
        """Collective thrust [...] (N) and body-rate reference [..., 3] (rad/s)."""

    @abc.abstractmethod
    def commanded_rates(self, action: jnp.ndarray) -> jnp.ndarray:
        """The body-rate part [..., 3] (rad/s) of the policy's command (the r_br penalty's
        omega); zero for spaces whose command has none."""


@dataclasses.dataclass(frozen=True)
class CtbrSpace(ActionSpace):
    """CTBR, 4-D: [thrust, p, q, r]; no disturbance compensation.

    thrust in [-1, 1] maps linearly to [0, 4 * thrust_max_n] N; p, q, r (body rates) are
    scaled by `rate_scale_rad_s`.
    """

    name: ClassVar[str] = "ctbr"
    action_size: ClassVar[int] = 4
    rate_scale_rad_s: float = 3.0

    def references(self, action, meas, state):
        """Thrust and body rates read straight off the action."""
        thrust = 2.0 * self.params.thrust_max_n * (action[..., 0] + 1.0)
        return thrust, self.commanded_rates(action)

    def commanded_rates(self, action):
        """p, q, r scaled to rad/s."""
        return self.rate_scale_rad_s * jnp.clip(action[..., 1:], -1.0, 1.0)


@dataclasses.dataclass(frozen=True)
class AccelerationChain(ActionSpace):
    """Adapters that end in the acceleration controller; subclasses give `acceleration_reference`.

    Their first three action entries are a world acceleration reference scaled by
    `acc_scale_m_s2` (a velocity one for VEL), so an outer position loop can fly them
    (`pd_action`). `compensate_disturbance=False` zeroes the f_ext estimate (ablation of the
    paper's estimator).
    """

    compensate_disturbance: bool = True

    def commanded_rates(self, action):
        """None in an acceleration or velocity command: zero (ACCBR adds its feed-forward)."""
        return jnp.zeros((*action.shape[:-1], 3), action.dtype)

    def pd_action(self, pos_error_m, vel_m_s, kp_1_s2: float, kd_1_s: float) -> jnp.ndarray:
        """The action [..., A] that asks for the PD acceleration kp * pos_error - kd * vel
        (world frame, inputs [..., 3]), no rate feed-forward, clipped to [-1, 1]."""
        return self._action_head((kp_1_s2 * pos_error_m - kd_1_s * vel_m_s) / self.acc_scale_m_s2)

    def _action_head(self, head):
        """Action [..., A]: the clipped reference `head` [..., 3], zeros after it."""
        action = jnp.zeros((*head.shape[:-1], self.action_size), head.dtype)
        return action.at[..., :3].set(jnp.clip(head, -1.0, 1.0))

    def references(self, action, meas, state):
        """Shared path: f_ext estimate + acceleration controller."""
        acc_ref, rate_ff = self.acceleration_reference(action, meas)
        f_ext = external_force(meas.rot, state.accel_filt, state.speed_filt, self.params)
        f_ext = f_ext * float(self.compensate_disturbance)
        return acceleration_controller(acc_ref, rate_ff, f_ext, meas.rot, self.params)

    @abc.abstractmethod
    def acceleration_reference(
        self, action: jnp.ndarray, meas: Measurement
    ) -> tuple[jnp.ndarray, jnp.ndarray]:
        """World acceleration reference [..., 3] (m/s^2) and body-rate feed-forward [..., 3]."""


@dataclasses.dataclass(frozen=True)
class AccbrSpace(AccelerationChain):
    """ACCBR, 5-D: [a_x, a_y, a_z, p, q] (the authors' layout).

    a (world acceleration reference, 0 = hover) is scaled by `acc_scale_m_s2`; p, q (roll/pitch
    body-rate feed-forward on top of the tilt loop) by `rate_scale_rad_s`; yaw-rate reference 0.
    """

    name: ClassVar[str] = "accbr"
    action_size: ClassVar[int] = 5
    acc_scale_m_s2: float = 5.0
    rate_scale_rad_s: float = 3.0

    def acceleration_reference(self, action, meas):
        """Scaled acceleration and roll/pitch feed-forward."""
        return self.acc_scale_m_s2 * action[..., :3], self.commanded_rates(action)

    def commanded_rates(self, action):
        """The roll/pitch feed-forward p, q scaled to rad/s, yaw rate 0."""
        rate_xy = self.rate_scale_rad_s * jnp.clip(action[..., 3:5], -1.0, 1.0)
        return jnp.concatenate([rate_xy, jnp.zeros_like(rate_xy[..., :1])], axis=-1)


@dataclasses.dataclass(frozen=True)
class AccSpace(AccelerationChain):
    """ACC, 3-D: world acceleration reference scaled by `acc_scale_m_s2` (0 = hover)."""

    name: ClassVar[str] = "acc"
    action_size: ClassVar[int] = 3
    acc_scale_m_s2: float = 5.0

    def acceleration_reference(self, action, meas):
        """Scaled acceleration, no feed-forward rates."""
        return self.acc_scale_m_s2 * action, jnp.zeros_like(action)


@dataclasses.dataclass(frozen=True)
class VelSpace(AccelerationChain):
    """VEL, 3-D: world velocity reference scaled by `vel_scale_m_s`.

    A proportional loop (MavParams.velocity_gain) turns the velocity error into the
    acceleration reference.
    """

    name: ClassVar[str] = "vel"
    action_size: ClassVar[int] = 3
    vel_scale_m_s: float = 2.0

    def acceleration_reference(self, action, meas):
        """velocity_gain * (v_ref - v), no feed-forward rates."""
        vel_error = self.vel_scale_m_s * action - meas.vel_world
        return self.params.velocity_gain * vel_error, jnp.zeros_like(action)

    def pd_action(self, pos_error_m, vel_m_s, kp_1_s2, kd_1_s):
        """The velocity reference kp / kd * pos_error: with the velocity loop's own damping it
        acts as the PD law (`vel_m_s` is the loop's to damp, not the reference's)."""
        return self._action_head(kp_1_s2 / kd_1_s * pos_error_m / self.vel_scale_m_s)


ACTION_SPACES: dict[str, type[ActionSpace]] = {
    cls.name: cls for cls in (AccbrSpace, CtbrSpace, AccSpace, VelSpace)
}


def default_scales(name: str) -> dict[str, float]:
    """{scale: default} of adapter `name`: its number fields, the keys of
    `action_space.scales` (switches such as `compensate_disturbance` and `params` are not)."""
    return {f.name: f.default for f in dataclasses.fields(ACTION_SPACES[name])
            if f.type is float}


def make_action_space(name: str, params: MavParams | None = None, **scales) -> ActionSpace:
    """Build the registered adapter `name` with `params` (default MavParams()) and scales."""
    if name not in ACTION_SPACES:
        raise ValueError(f"action_space={name!r} is not one of {sorted(ACTION_SPACES)}")
    return typed_config(ACTION_SPACES[name], scales, "action_space.scales",
                        fixed={"params": params or MavParams()})
