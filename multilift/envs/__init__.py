"""Multi-agent environments: `make_env` is the one constructor (scripts and Hydra alike)."""

from multilift.config_types import typed_config
from multilift.envs.config import (
    EnvConfig,
    Perturbations,
    RewardWeights,
    SamplingRanges,
    TerminationLimits,
)
from multilift.sim.team import TeamConfig

_GROUPS = {
    "team": TeamConfig,
    "reward": RewardWeights,
    "termination": TerminationLimits,
    "sampling": SamplingRanges,
    "perturbations": Perturbations,
}


def env_config(
    team: int | TeamConfig | dict = 3,
    action_space: str = "accbr",
    observation: str = "partial",
    history: int | None = None,
    critic: str = "centralized",
    **overrides,
) -> EnvConfig:
    """Typed, validated EnvConfig; `overrides` may hold nested dicts for team/reward/... .

    `history=None` takes the observation set's default (`DEFAULT_HISTORY`: full 1, else 3).
    """
    groups = {}
    team_kwargs = {"num_mavs": team} if isinstance(team, int) else team
    for name, cls in _GROUPS.items():
        value = team_kwargs if name == "team" else overrides.pop(name, {})
        if isinstance(value, cls):
            groups[name] = value
            continue
        groups[name] = typed_config(cls, value, name)
    cfg = typed_config(EnvConfig, {**overrides, **groups}, "env", prefix="", fixed=dict(
        action_space=action_space, observation=observation, history=history, critic=critic))
    from multilift.envs.variants import check_variants  # the registries load JAX: after the

    check_variants(cfg)  # JAX-free checks, so that a bad number is named without that wait
    return cfg


def make_env(
    team: int | TeamConfig | dict = 3,
    action_space: str = "accbr",
    observation: str = "partial",
    history: int | None = None,
    critic: str = "centralized",
    **overrides,
):
    """Build a `MultiLiftEnv` (validated before any model is compiled).

    Example: make_env(team=3, action_space="accbr", observation="partial", history=3,
    reward={"pos_scale": 2.0}). The env exposes `num_agents`, per-agent `action_size` and
    `observation_size` ({"actor": Da, "critic": Dc}).
    """
    cfg = env_config(team, action_space, observation, history, critic, **overrides)
    from multilift.envs.env import MultiLiftEnv  # heavy (brax, MJX): only once the config is valid

    return MultiLiftEnv(cfg)
