"""Typed gains of the model-based baselines, validated early by name (no jax here)."""

import dataclasses
import math


def _check_positive(cfg) -> None:
    """Every field of a gains dataclass must be a positive finite number (named if not)."""
    for f in dataclasses.fields(cfg):
        value = getattr(cfg, f.name)
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise ValueError(f"controller.{f.name}={value!r} must be positive and finite")
    if cfg.min_tension_n >= cfg.max_tension_n:
        raise ValueError(f"controller.min_tension_n={cfg.min_tension_n!r} must be below "
                         f"max_tension_n={cfg.max_tension_n!r}")


@dataclasses.dataclass(frozen=True)
class GeometricGains:
    """Gains and limits of the cascade (config group `controller`, keys as named here)."""

    pos_kp_1_s2: float = 2.0  # load position loop: natural frequency 1.4 rad/s ...
    pos_kd_1_s: float = 2.4  # ... damping 0.85
    att_kp_1_s2: float = 2.25  # load attitude loop: 1.5 rad/s ...
    att_kd_1_s: float = 2.4  # ... damping 0.8
    cable_kp_1_s2: float = 9.0  # MAV onto its cable point: 3 rad/s, critically damped,
    cable_kd_1_s: float = 6.0  # ~3x the load loops and below the MAV tilt loop (6 1/s)
    max_pos_error_m: float = 1.0  # position error saturation (approach speed ~ kp/kd * this)
    lead_att_rad: float = 0.5  # the cable points lead the load's rotation by at most this
    max_acc_m_s2: float = 2.0  # desired load acceleration bound
    max_ang_acc_rad_s2: float = 4.0  # desired load angular acceleration bound
    min_tension_n: float = 1.0  # keeps every cable taut
    max_tension_n: float = 15.0  # 4 rotors give 25 N; a MAV weighs 5.9 N
    max_ff_speed_m_s: float = 2.0  # a faster goal motion is a jump, not a trajectory
    max_ff_acc_m_s2: float = 2.0

    def __post_init__(self):
        _check_positive(self)


@dataclasses.dataclass(frozen=True)
class NmpcConfig:
    """Model, horizon, weights and solver settings of the NMPC (`controller=nmpc`, keys as here).

    Weights multiply squared errors summed over the horizon nodes (each node's cost times the
    node spacing, so they do not change with `nodes`); see `multilift/baselines/nmpc.py`.
    """

    horizon_s: float = 2.0  # prediction horizon
    nodes: int = 20  # shooting intervals (0.1 s each by default), one RK4 step each
    w_pos: float = 10.0  # load position error (1/m^2)
    w_att: float = 20.0  # 1 - <q, q_goal>^2 ~ theta^2 / 4: 1 rad costs as much as 0.7 m
    w_vel: float = 3.0  # load velocity minus the goal's
    w_rate: float = 3.0  # load body rate
    w_cable_rate: float = 1.0  # cable angular velocities
    w_tension: float = 0.01  # tensions minus the nominal hover tensions (sets the squeeze)
    w_ang_acc: float = 1.0  # input: cable angular accelerations (L gamma: MAV acceleration)
    w_tension_rate: float = 0.001  # input: tension rates
    w_initial_tension: float = 1.0  # node-0 tensions minus the previous plan's
    terminal_scale: float = 5.0  # the last node's pose, velocity and rate weights times this
    w_separation: float = 200.0  # soft MAV-MAV separation (hinge on squared distance)
    w_cable_angle: float = 200.0  # soft cable-to-load-normal angle (hinge on the cosine)
    min_separation_m: float = 0.8  # termination at 0.6 m
    max_cable_angle_deg: float = 70.0  # termination at 85 deg
    min_tension_n: float = 1.0  # hard bounds on every node: taut ...
    max_tension_n: float = 15.0  # ... and within the MAVs' reach
    max_thrust_n: float = 20.0  # per MAV, hard (4 rotors give 25 N)
    max_speed_m_s: float = 1.5  # load velocity components, hard (nodes 1..K)
    max_rate_rad_s: float = 2.0  # load body-rate components, hard
    max_cable_rate_rad_s: float = 3.0  # cable angular-velocity components, hard
    max_ang_acc_rad_s2: float = 8.0  # input bounds
    max_tension_rate_n_s: float = 60.0
    max_iter: int = 30  # IPOPT iterations per solve ...
    max_cpu_time_s: float = 0.5  # ... and CPU seconds; past either, a plan that violates the
    feasibility_tol: float = 1e-3  # model by more than this is refused (fallback: last plan)
    tol: float = 1e-4  # IPOPT convergence tolerance
    max_ff_speed_m_s: float = 2.0  # goal extrapolation: as the geometric feed-forward
    max_ff_acc_m_s2: float = 2.0
    lookahead_s: float = 0.05  # MAVs are sent the plan's accelerations this far ahead (lag)

    def __post_init__(self):
        _check_positive(self)
        for key in ("nodes", "max_iter"):
            if not isinstance(getattr(self, key), int):
                raise ValueError(f"controller.{key}={getattr(self, key)!r} must be an integer")
        if not self.max_cable_angle_deg < 90.0:
            raise ValueError(f"controller.max_cable_angle_deg={self.max_cable_angle_deg!r} "
                             f"must be below 90")

    @property
    def node_dt_s(self) -> float:
        """Spacing of the shooting nodes."""
        return self.horizon_s / self.nodes
