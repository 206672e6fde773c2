"""What the harness can score, selected by `controller=<name>`: the saved policy of a run, or a
model-based baseline. Each entry says how the controller must observe the task and builds
`policy(obs_actor [N, Da]) -> action [N, A]` for the evaluation env (jittable, or host-side:
`eval.episodes`); the plant, scenario and perturbations are the same for all.
"""

import dataclasses
from collections.abc import Callable
from pathlib import Path

from multilift.baselines.config import GeometricGains, NmpcConfig
from multilift.baselines.geometric import full_team_env_config, make_geometric_controller
from multilift.config_types import typed_config
from multilift.envs.config import EnvConfig
from multilift.train.checkpoint import load_policy


@dataclasses.dataclass(frozen=True)
class Controller:
    """A controller the harness runs: its observation needs and its constructor."""

    name: str
    observe: Callable[[EnvConfig], EnvConfig]  # the task as this controller observes it
    build: Callable[..., Callable]  # (env, nominal EnvConfig) -> policy
    needs_run: bool  # a saved policy folder is required (not only a task)


def _policy(options: dict, policy_dir: Path | None) -> Controller:
    def build(env, nominal):
        return load_policy(policy_dir, env)

    return Controller("policy", lambda cfg: cfg, build, needs_run=True)


def _geometric(options: dict, policy_dir: Path | None) -> Controller:
    gains = typed_config(GeometricGains, options, "controller")

    def build(env, nominal):  # the model is the nominal team, not the scenario's plant
        return make_geometric_controller(env, nominal.team, gains)

    return Controller("geometric", full_team_env_config, build, needs_run=False)


def _nmpc(options: dict, policy_dir: Path | None) -> Controller:
    cfg = typed_config(NmpcConfig, options, "controller")

    def build(env, nominal):  # host side (IPOPT): the harness steps the env around it
        from multilift.baselines.nmpc import NmpcController  # CasADi: only this controller

        return NmpcController(env, nominal.team, cfg)

    return Controller("nmpc", full_team_env_config, build, needs_run=False)


CONTROLLERS = {"policy": _policy, "geometric": _geometric, "nmpc": _nmpc}


def make_controller(options: dict, policy_dir: Path | None) -> Controller:
    """Controller from the `controller` config group ({"name": ..., **options})."""
    options = dict(options)
    name = options.pop("name", None)
    if name not in CONTROLLERS:
        raise ValueError(f"controller={name!r} is not one of {sorted(CONTROLLERS)}")
    return CONTROLLERS[name](options, policy_dir)
