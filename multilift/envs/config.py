"""Typed environment configuration with early, named validation.

Importing it loads no JAX. The names of the variants (action spaces, observation sets, critics,
termination sets) are checked against their registries by `multilift.envs.variants`, which
`env_config` and the env call.
"""

import dataclasses
import math
import numbers

from multilift import constants as c
from multilift.sim.statics import hover_tensions_n
from multilift.sim.team import TeamConfig

# Stacked observations per set when `history` is not given: the paper stacks H = 3 "for
# partially observable cases" and none (H = 1) for the fully observable global state.
DEFAULT_HISTORY = {"full": 1, "augmented": 3, "partial": 3}
EVAL_TERMINATIONS = "physical"  # default of `eval.terminations`: a scenario ends on a crash only

# Slack-cable termination threshold per team size (code: 2.0 N for 4 MAVs, 1.6 N for 5). Both
# are 0.46 of the team's nominal hover tension (4.33 N and 3.49 N per cable); a larger team,
# which the paper gives no threshold for, keeps that fraction (6 MAVs: 1.35 N of 2.94 N).
SLACK_TENSION_N = {4: 2.0, 5: 1.6}
SLACK_FRACTION_OF_HOVER = 0.46
# MAV-MAV separation limit (the authors' code: 0.6 m for 3 MAVs, 0.7 m for 4 and 5); larger
# teams keep 0.7 m, two MAVs 0.6 m.
MAV_DISTANCE_M = {3: 0.6, 4: 0.7, 5: 0.7}
MAX_SPAWN_PERTURBATION_DEG = 45.0


def _choice(key: str, value: str, allowed: tuple[str, ...]) -> None:
    if value not in allowed:
        raise ValueError(f"{key}={value!r} is not one of {sorted(allowed)}")


def _finite(obj, group: str, skip: tuple[str, ...] = ()) -> None:
    """Raise naming `group.field` for the first field (or tuple element) of a dataclass that is
    not a finite number (NaN, inf, a string, a bool); None stays allowed where a field has it."""
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if f.name in skip or value is None:
            continue
        for item in value if isinstance(value, tuple) else (value,):
            if isinstance(item, bool) or not isinstance(item, numbers.Real) \
                    or not math.isfinite(item):
                raise ValueError(f"{group}.{f.name}={value!r} must be a finite number")


def _non_negative(obj, group: str, skip: tuple[str, ...] = ()) -> None:
    """Raise naming `group.field` for the first field of a dataclass that is not a finite
    number >= 0 (None stays allowed where a field has it)."""
    _finite(obj, group, skip)
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if f.name not in skip and value is not None and value < 0:
            raise ValueError(f"{group}.{f.name}={value!r} must be >= 0")


@dataclasses.dataclass(frozen=True)
class RewardWeights:
    """lambda_1..lambda_9 of docs/task.md "Reward" (scale and sharpness of each term)."""

    pos_scale: float = 1.5  # l1
    pos_sharpness: float = 1.5  # l2, 1/m
    ori_scale: float = 1.5  # l3
    ori_sharpness: float = 1.5  # l4, 1/rad
    down_scale: float = 0.5  # l5
    down_sharpness: float = 3.0  # l6, 1/m
    act_scale: float = 0.5  # l7
    br_scale: float = 0.5  # l8
    thrust_scale: float = 0.5  # l9

    def __post_init__(self):
        _non_negative(self, "reward")


# The reward terms, named by their `<term>_scale` weights (each logged as `reward/<term>`).
REWARD_TERMS = tuple(f.name.removesuffix("_scale") for f in dataclasses.fields(RewardWeights)
                     if f.name.endswith("_scale"))


@dataclasses.dataclass(frozen=True)
class TerminationLimits:
    """Early-termination thresholds (code values where known)."""

    min_height_m: float = 0.1
    # The authors' code ends an episode when the cosine of a cable's tilt from the load's z
    # axis falls below -sqrt(2)/2 (`cable_angle_limits_payload`): 135 deg.
    max_load_cable_angle_deg: float = 135.0
    max_cable_mav_angle_deg: float = 90.0  # their `cable_angle_limits_drone = 0.0`
    min_cable_distance_m: float = 0.2
    min_mav_distance_m: float | None = None  # None: per-team default (MAV_DISTANCE_M)
    bounds_m: float = 5.0
    slack_tension_n: float | None = None  # None: per-team default (SLACK_TENSION_N), off for <= 3

    def __post_init__(self):
        _non_negative(self, "termination")
        for key in ("max_load_cable_angle_deg", "max_cable_mav_angle_deg"):
            if not 0 < getattr(self, key) <= 180:
                raise ValueError(f"termination.{key}={getattr(self, key)!r} must be in (0, 180]")
        if not self.bounds_m > self.min_height_m:
            raise ValueError(f"termination.bounds_m={self.bounds_m!r} must be > "
                             f"termination.min_height_m={self.min_height_m!r} (every step "
                             "would end the episode)")


@dataclasses.dataclass(frozen=True)
class SamplingRanges:
    """Spawn and goal distributions (uniform)."""

    spawn_xy_m: float = 1.0
    spawn_z_m: tuple[float, float] = (0.5, 1.5)
    goal_xy_m: float = 1.0
    goal_z_m: tuple[float, float] = (0.5, 1.5)
    goal_tilt_deg: float = 45.0
    goal_yaw_deg: float = 180.0
    spawn_yaw_deg: float = 180.0
    load_mass_kg: tuple[float, float] | None = None  # None: U(1.0, 1.8) above 3 MAVs, fixed else
    # Perturbed starts: every cable hinge and each MAV's roll and pitch drawn in +- this angle
    # around the hover spawn (rotor speeds and filters keep their hover values); 0: the hover.
    spawn_perturbation_deg: float = 0.0

    def __post_init__(self):
        _finite(self, "sampling")
        if not 0 <= self.spawn_perturbation_deg <= MAX_SPAWN_PERTURBATION_DEG:
            raise ValueError(f"sampling.spawn_perturbation_deg={self.spawn_perturbation_deg!r} "
                             f"must be in [0, {MAX_SPAWN_PERTURBATION_DEG}]")
        for key in ("spawn_z_m", "goal_z_m"):
            lo, hi = getattr(self, key)
            if not 0 <= lo <= hi:
                raise ValueError(f"sampling.{key}={(lo, hi)!r} must satisfy 0 <= low <= high")
        if self.load_mass_kg is not None and not 0 < self.load_mass_kg[0] <= self.load_mass_kg[1]:
            raise ValueError(f"sampling.load_mass_kg={self.load_mass_kg!r} must be 0 < low <= high")


@dataclasses.dataclass(frozen=True)
class Perturbations:
    """Evaluation perturbations of plant and sensing (0, scale 1.0 or -1 = off)."""

    # Pose-measurement noise on load and MAVs (policy observations), standard deviations.
    pos_noise_m: float = 0.0
    att_noise_rad: float = 0.0  # small random rotation, per axis
    vel_noise_m_s: float = 0.0
    # Low-level sensor noise (accelerometer specific force, measured rotor speeds), std.
    accel_noise_m_s2: float = 0.0
    rotor_speed_noise_rad_s: float = 0.0
    # Latencies: observations by whole policy steps, commands by physics substeps (1/300 s;
    # 3 substeps = one policy step), so fractions of a policy step are expressible.
    obs_latency_steps: int = 0
    cmd_latency_substeps: int = 0
    # Rotor model mismatch: plant value = controller's value * scale.
    rotor_tau_scale: float = 1.0
    thrust_coeff_scale: float = 1.0
    # Quadratic aerodynamic drag F = -c |v - w| (v - w), N s^2 / m^2.
    mav_drag_coeff: float = 0.0
    load_drag_coeff: float = 0.0
    # Wind: mean (m/s, world) plus an Ornstein-Uhlenbeck gust of std `gust_std_m_s`.
    wind_mean_m_s: tuple[float, float, float] = (0.0, 0.0, 0.0)
    gust_std_m_s: float = 0.0
    gust_time_constant_s: float = 1.0
    # Rotor downwash on the load: a thrust axis passing within `downwash_radius_m` of the load
    # centre pushes it along -thrust axis with `downwash_fraction` of that MAV's thrust.
    downwash_fraction: float = 0.0
    downwash_radius_m: float = 0.3
    # Physics steps per 300 Hz control step (1 = training; 3 = 900 Hz integration).
    physics_substeps: int = 1
    # In-flight failure: MAV `failed_mav` (-1: none) produces no thrust from `failure_time_s`.
    failed_mav: int = -1
    failure_time_s: float = math.inf

    def __post_init__(self):
        _finite(self, "perturbations", skip=("failure_time_s",))  # inf: no failure
        _non_negative(self, "perturbations", skip=("wind_mean_m_s", "failed_mav", "failure_time_s"))
        if not self.failure_time_s >= 0:
            raise ValueError(
                f"perturbations.failure_time_s={self.failure_time_s!r} must be >= 0 (inf: none)")
        if not (isinstance(self.physics_substeps, int) and self.physics_substeps >= 1):
            raise ValueError(
                f"perturbations.physics_substeps={self.physics_substeps!r} must be an integer >= 1"
            )
        for name in ("obs_latency_steps", "cmd_latency_substeps"):
            if int(getattr(self, name)) != getattr(self, name):
                raise ValueError(f"perturbations.{name}={getattr(self, name)!r} must be an integer")
        if not (self.rotor_tau_scale > 0 and self.thrust_coeff_scale > 0):
            raise ValueError("perturbations.rotor_tau_scale and thrust_coeff_scale must be > 0")
        if self.gust_time_constant_s <= 0:
            raise ValueError(
                f"perturbations.gust_time_constant_s={self.gust_time_constant_s!r} must be > 0"
            )

    @property
    def sensing_noise(self) -> bool:
        """Whether observations carry pose noise."""
        return self.pos_noise_m > 0 or self.att_noise_rad > 0 or self.vel_noise_m_s > 0

    @property
    def aerodynamics(self) -> bool:
        """Whether drag, wind or downwash forces act."""
        return (self.mav_drag_coeff > 0 or self.load_drag_coeff > 0
                or self.downwash_fraction > 0)


@dataclasses.dataclass(frozen=True)
class EnvConfig:
    """Everything that defines one multi-MAV task."""

    team: TeamConfig = TeamConfig()
    action_space: str = "accbr"
    observation: str = "partial"
    history: int | None = None  # None: DEFAULT_HISTORY of the observation set
    critic: str = "centralized"
    reward: RewardWeights = RewardWeights()
    termination: TerminationLimits = TerminationLimits()
    # What ends an episode: "training" (the limits above) or "physical" (an evaluation crash).
    terminations: str = "training"
    sampling: SamplingRanges = SamplingRanges()
    episode_s: float = c.EPISODE_DURATION_S
    action_scales: dict = dataclasses.field(default_factory=dict)  # adapter scale overrides
    perturbations: Perturbations = Perturbations()  # evaluation only; all off by default

    def __post_init__(self):
        _choice("observation", self.observation, tuple(DEFAULT_HISTORY))  # for its default H
        if self.history is None:
            object.__setattr__(self, "history", DEFAULT_HISTORY[self.observation])
        if not isinstance(self.history, int) or self.history < 1:
            raise ValueError(f"history={self.history!r} must be an integer >= 1")
        if not -1 <= self.perturbations.failed_mav < self.team.num_mavs:
            raise ValueError(
                f"perturbations.failed_mav={self.perturbations.failed_mav} must be -1 or a MAV "
                f"index below team.num_mavs={self.team.num_mavs}"
            )
        if isinstance(self.episode_s, bool) or not isinstance(self.episode_s, numbers.Real) \
                or not math.isfinite(self.episode_s) or self.episode_steps < 1:
            raise ValueError(f"episode_s={self.episode_s!r} must be a finite number of seconds "
                             f"of at least one policy step ({c.POLICY_DT_S:g} s)")

    @property
    def episode_steps(self) -> int:
        """Policy steps per episode."""
        return int(round(self.episode_s / c.POLICY_DT_S))

    @property
    def limits(self) -> TerminationLimits:
        """The termination limits in force for this team (per-team defaults filled in)."""
        n = self.team.num_mavs
        distance = self.termination.min_mav_distance_m
        if distance is None:
            distance = MAV_DISTANCE_M.get(n, MAV_DISTANCE_M[3] if n < 3 else MAV_DISTANCE_M[5])
        return dataclasses.replace(self.termination, min_mav_distance_m=distance)

    @property
    def slack_tension_n(self) -> float | None:
        """Slack threshold in force for this team (None: check off)."""
        if self.termination.slack_tension_n is not None:
            return self.termination.slack_tension_n
        n = self.team.num_mavs
        if n <= 3:
            return None
        if n in SLACK_TENSION_N:
            return SLACK_TENSION_N[n]
        return round(SLACK_FRACTION_OF_HOVER * float(min(hover_tensions_n(self.team))), 2)

    @property
    def load_mass_range_kg(self) -> tuple[float, float] | None:
        """Load-mass randomisation range (None: the team's fixed mass)."""
        if self.sampling.load_mass_kg is not None:
            return self.sampling.load_mass_kg
        return (1.0, 1.8) if self.team.num_mavs > 3 else None
