"""Typed gains of the model-based baselines, validated early by name (no jax here)."""

import dataclasses
import math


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
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"controller.{f.name}={value!r} must be positive and finite")
        if self.min_tension_n >= self.max_tension_n:
            raise ValueError(f"controller.min_tension_n={self.min_tension_n!r} must be below "
                             f"max_tension_n={self.max_tension_n!r}")
