"""Shared closed-loop plant for the control tests: one native-MuJoCo MAV, jitted controllers."""

from collections.abc import Callable

import jax
import mujoco
import numpy as np
import pytest

from multilift.control import (
    ActionSpace,
    Command,
    ControllerState,
    MavParams,
    Measurement,
    init_controller_state,
)
from multilift.control.rotor import body_wrench, rotor_speed_step

CommandFn = Callable[[np.ndarray, Measurement, ControllerState], tuple[Command, ControllerState]]

_MJCF = """
<mujoco model="single_mav">
  <option timestep="{dt}" gravity="0 0 -{g}" integrator="RK4">
    <flag contact="disable"/>
  </option>
  <worldbody>
    <body name="mav" pos="0 0 1">
      <freejoint/>
      <inertial pos="0 0 0" mass="{mass}" diaginertia="{ixx} {iyy} {izz}"/>
    </body>
  </worldbody>
</mujoco>
"""


class ClosedLoopSim:
    """Single free-flying MAV in MuJoCo driven by a low-level controller at 300 Hz."""

    def __init__(self, p: MavParams):
        self.params = p
        ixx, iyy, izz = p.inertia_kg_m2
        xml = _MJCF.format(dt=p.dt_s, g=p.gravity_m_s2, mass=p.mass_kg, ixx=ixx, iyy=iyy, izz=izz)
        self.model = mujoco.MjModel.from_xml_string(xml)
        self._steps: dict[object, Callable] = {}

    def _plant_step(self, command_fn: CommandFn) -> Callable:
        """Jitted controller + rotor step, compiled once per command function."""
        if command_fn not in self._steps:
            p = self.params

            def control_step(action, meas, state, speed):
                command, state = command_fn(action, meas, state)
                speed = rotor_speed_step(speed, command.speed_cmd, p)
                thrust, torque = body_wrench(speed, p)
                return command, state, speed, thrust, torque

            self._steps[command_fn] = jax.jit(control_step)
        return self._steps[command_fn]

    def run(
        self,
        command_fn: CommandFn | ActionSpace,
        action: np.ndarray | Callable[[float], np.ndarray],
        duration_s: float,
        force_world: tuple[float, float, float] = (0.0, 0.0, 0.0),
        torque_body: tuple[float, float, float] = (0.0, 0.0, 0.0),
        disturbance_from_s: float = 0.0,
        yaw_rad: float = 0.0,
    ) -> dict[str, np.ndarray]:
        """Fly from hover at heading `yaw_rad`; returns per-step arrays [T, ...] (world frame)."""
        if isinstance(command_fn, ActionSpace):
            command_fn = command_fn.command
        step = self._plant_step(command_fn)
        action_at = action if callable(action) else (lambda t: action)
        p, model = self.params, self.model
        data = mujoco.MjData(model)
        data.qpos[3:7] = (np.cos(yaw_rad / 2), 0.0, 0.0, np.sin(yaw_rad / 2))
        mujoco.mj_forward(model, data)
        gravity = np.array([0.0, 0.0, -p.gravity_m_s2])
        speed = np.full(4, p.hover_speed_rad_s, np.float32)
        state = init_controller_state(p, ())
        vel_prev = data.qvel[:3].copy()
        log = {k: [] for k in ("t", "pos", "vel", "acc", "rot", "omega", "rate_cmd", "thrust")}
        for i in range(round(duration_s / p.dt_s)):
            t = i * p.dt_s
            rot = data.xmat[1].reshape(3, 3).copy()
            vel, omega = data.qvel[:3].copy(), data.qvel[3:6].copy()
            acc = (vel - vel_prev) / p.dt_s
            meas = Measurement(rot, vel, omega, rot.T @ (acc - gravity), speed)
            command, state, speed, thrust, torque = step(
                np.asarray(action_at(t), np.float32), meas, state, speed
            )
            on = float(t >= disturbance_from_s)
            torque_total = np.asarray(torque) + on * np.asarray(torque_body)
            data.xfrc_applied[1, :3] = rot[:, 2] * float(thrust) + on * np.asarray(force_world)
            data.xfrc_applied[1, 3:] = rot @ torque_total
            for key, value in zip(
                log,
                (
                    t,
                    data.xpos[1].copy(),
                    vel,
                    acc,
                    rot,
                    omega,
                    command.body_rate_cmd,
                    command.thrust_cmd,
                ),
                strict=True,
            ):
                log[key].append(np.asarray(value))
            vel_prev = vel
            mujoco.mj_step(model, data)
        return {k: np.stack(v) for k, v in log.items()}


@pytest.fixture(scope="session")
def params() -> MavParams:
    """Default MAV parameters."""
    return MavParams()


@pytest.fixture(scope="session")
def sim(params) -> ClosedLoopSim:
    """Session-wide closed-loop simulator (jitted controllers are cached inside)."""
    return ClosedLoopSim(params)
