"""Plant and controller parameters of one MAV (plant numbers from `multilift.constants`)."""

import dataclasses
import math

from multilift import constants as c


@dataclasses.dataclass(frozen=True)
class MavParams:
    """One quadrotor's plant model and low-level controller gains (hashable: a jit static)."""

    mass_kg: float = c.MAV_MASS_KG
    inertia_kg_m2: tuple[float, float, float] = c.MAV_INERTIA_KG_M2
    arm_m: float = c.ROTOR_ARM_M
    torque_coeff_m: float = c.ROTOR_TORQUE_COEFF_M
    thrust_coeff_n_s2: float = c.ROTOR_THRUST_COEFF_N_S2
    tau_s: float = c.ROTOR_TAU_S
    speed_min_rad_s: float = c.ROTOR_SPEED_MIN_RAD_S
    speed_max_rad_s: float = c.ROTOR_SPEED_MAX_RAD_S
    thrust_max_n: float = c.ROTOR_THRUST_MAX_N
    gravity_m_s2: float = c.GRAVITY_M_S2
    dt_s: float = c.PHYSICS_DT_S
    filter_cutoff_hz: float = c.FILTER_CUTOFF_HZ
    # Tilt error (rad) -> body-rate reference (rad/s), 1/s. Kept a factor ~3 below the rate-loop
    # bandwidth so the two loops do not interact.
    attitude_gain: float = 6.0
    # Body-rate error (rad/s) -> angular-acceleration reference (rad/s^2), 1/s, per body axis.
    # With the 33 ms rotor lag the rate loop is tau*s^2 + s + K: K = 16 gives damping ~0.7.
    rate_gain: tuple[float, float, float] = (16.0, 16.0, 8.0)
    # Velocity error (m/s) -> acceleration reference (m/s^2), 1/s (VEL action space).
    velocity_gain: float = 2.5

    def __post_init__(self):
        scalars = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        for name, value in scalars.items():
            values = value if isinstance(value, tuple) else (value,)
            if not all(math.isfinite(v) and v > 0 for v in values):
                raise ValueError(f"MavParams.{name} must be positive and finite, got {value!r}")
        if self.speed_min_rad_s >= self.speed_max_rad_s:
            raise ValueError(
                f"MavParams.speed_min_rad_s={self.speed_min_rad_s!r} must be below "
                f"speed_max_rad_s={self.speed_max_rad_s!r}"
            )
        if 2 * self.filter_cutoff_hz * self.dt_s >= 1:
            raise ValueError(
                f"MavParams.filter_cutoff_hz={self.filter_cutoff_hz!r} is above the Nyquist "
                f"frequency of dt_s={self.dt_s!r}"
            )

    @property
    def thrust_min_n(self) -> float:
        """Per-rotor thrust at the minimum rotor speed, N."""
        return self.thrust_coeff_n_s2 * self.speed_min_rad_s**2

    @property
    def hover_speed_rad_s(self) -> float:
        """Rotor speed at which four rotors carry the MAV's weight, rad/s."""
        return math.sqrt(self.mass_kg * self.gravity_m_s2 / (4 * self.thrust_coeff_n_s2))
