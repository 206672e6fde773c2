"""The one place a composed Hydra config becomes typed configs.

Importing this registers every typed default in Hydra (`register_schemas`), so that
`conf/config.yaml` and `conf/evaluate.yaml` compose with every key present. `configure` turns
the composed run config into a validated `RunSetup` (resolving `resume=`) before anything
compiles; a bad key raises ValueError naming it.
"""

import dataclasses
import json
from pathlib import Path
from typing import NamedTuple

import jax
from hydra.core.config_store import ConfigStore
from omegaconf import DictConfig, OmegaConf

from multilift.baselines.config import GeometricGains, NmpcConfig
from multilift.config_types import check_value, field_defaults, typed_config
from multilift.console import say
from multilift.control.adapters import ACTION_SPACES, default_scales
from multilift.envs import env_config
from multilift.envs.config import (
    DEFAULT_HISTORY,
    EVAL_TERMINATIONS,
    EnvConfig,
    Perturbations,
    RewardWeights,
    SamplingRanges,
    TerminationLimits,
)
from multilift.envs.observations import SHARED_INPUT_CRITICS
from multilift.envs.revision import check_same_revision
from multilift.eval.harness import Scenario
from multilift.pipeline.layout import CONFIG_FILE
from multilift.sim.team import TeamConfig
from multilift.train import determinism, run_folder
from multilift.train.config import (
    RUN_ONLY_FIELDS,
    TrainConfig,
    check_critic_samples,
    check_seed,
)


def _defaults(obj) -> dict:
    """A dataclass instance as a plain dict of its defaults (tuples as lists)."""
    return json.loads(json.dumps(dataclasses.asdict(obj)))


def register_schemas() -> None:
    """Put every typed default into Hydra, so each key can be overridden without '+'.

    The groups' shared bases are root configs named `schema_<group>` (a group option would be
    listed by `--help` as if a user could pick it); `conf/<group>/*.yaml` start from them.
    `schema_ablation` is the ablation layer's (multilift.ablation.cell registers it).
    """
    cs = ConfigStore.instance()
    cs.store(name="schema_run", node={"seed": TrainConfig.seed, "episode_s": EnvConfig.episode_s})
    for name in ACTION_SPACES:
        cs.store(name=f"schema_action_space_{name}", node={"scales": default_scales(name)})
    cs.store(name="schema_team", node=_defaults(TeamConfig()))
    cs.store(name="schema_train", node={**_defaults(TrainConfig()), "gpu_overrides": {}})
    cs.store(group="reward", name="default", node=_defaults(RewardWeights()))
    cs.store(group="termination", name="default", node=_defaults(TerminationLimits()))
    cs.store(group="sampling", name="default", node=_defaults(SamplingRanges()))
    pert = {k: v for k, v in _defaults(Perturbations()).items()
            if k not in ("failed_mav", "failure_time_s")}  # scenarios own the failure
    cs.store(name="schema_eval", node={**pert, "terminations": EVAL_TERMINATIONS})
    cs.store(name="schema_scenario", node=field_defaults(Scenario))
    cs.store(name="schema_geometric", node={"name": "geometric", **_defaults(GeometricGains())})
    cs.store(name="schema_nmpc", node={"name": "nmpc", **_defaults(NmpcConfig())})


register_schemas()
# `history: ${default_history:${observation.name}}`: the observation set's default, resolved in
# the composed (and saved) config; an unknown set gives null and is refused by name later.
OmegaConf.register_new_resolver("default_history", DEFAULT_HISTORY.get, replace=True)


def plain(node) -> dict:
    """A config node as a resolved plain dict ({} for a missing node)."""
    return OmegaConf.to_container(node, resolve=True) if node is not None else {}


def env_config_from(cfg: DictConfig) -> EnvConfig:
    """Typed EnvConfig of a composed (or saved) run config (raises ValueError naming a bad key:
    env_config checks every group's keys and types)."""
    return env_config(
        team=plain(cfg.team),
        action_space=cfg.action_space.name,
        observation=cfg.observation.name,
        history=cfg.history,
        critic=cfg.critic.name,
        reward=plain(cfg.reward),
        termination=plain(cfg.termination),
        sampling=plain(cfg.sampling),
        episode_s=cfg.episode_s,
        action_scales=plain(cfg.action_space.get("scales")),
    )


def train_config_from(cfg: DictConfig, on_gpu: bool) -> TrainConfig:
    """Typed TrainConfig; the preset's `gpu_overrides` apply on a GPU (and are announced)."""
    values = plain(cfg.train)
    gpu = values.pop("gpu_overrides", {}) or {}
    if on_gpu and gpu:
        say(f"[multilift] accelerator found: scaling the preset up with {gpu}")
        values.update(gpu)
    # The seed is the run's top-level key (`seed=`); the schema's train.seed only mirrors the
    # default. TrainConfig checks it (an integer in the uint32 range).
    if values.pop("seed", TrainConfig.seed) != TrainConfig.seed:
        raise ValueError("train.seed is set by the run's top-level key: use seed=<n>")
    return typed_config(TrainConfig, values, "train", fixed={"seed": cfg.seed})


# Keys a resumed run may change on the command line (budget, bookkeeping, evaluation).
RESUME_OVERRIDABLE = tuple(f"train.{k}" for k in RUN_ONLY_FIELDS) + ("evaluation.",)


def _resume_overrides(cfg: DictConfig, overrides: list[str]) -> dict:
    """{key: value} of the command-line overrides a resume may apply; others are refused."""
    keys = [o.split("=", 1)[0].lstrip("+~") for o in overrides]
    keys = [k for k in keys if k not in ("resume",) and not k.startswith("hydra.")]
    refused = [k for k in keys if not k.startswith(RESUME_OVERRIDABLE)]
    if refused:
        raise ValueError(f"resume: {refused} cannot change in a resumed run (its saved "
                         f"config.yaml holds them); allowed: {list(RESUME_OVERRIDABLE)}")
    return {k: OmegaConf.select(cfg, k) for k in keys}


def resumed_budget(run_dir: Path, cfg: DictConfig, overrides: list[str]) -> int:
    """The train.total_env_steps a resume of run_dir trains to: the command line's
    (`overrides`, refused as in `configure` where a resume may not change them), else the
    saved config.yaml's."""
    changes = _resume_overrides(cfg, list(overrides))
    saved = OmegaConf.load(Path(run_dir) / CONFIG_FILE).train.total_env_steps
    budget = changes.get("train.total_env_steps", saved)
    check_value("train.total_env_steps", budget, int)
    return int(budget)


class RunSetup(NamedTuple):
    """One validated run: its config (the saved one on resume), folder and typed configs."""

    cfg: DictConfig
    run_dir: Path
    env_cfg: EnvConfig
    train_cfg: TrainConfig

    @property
    def resumed(self) -> bool:
        """Whether the run continues a folder (`resume=`)."""
        return bool(self.cfg.get("resume"))


def _check_evaluation(ev: DictConfig) -> None:
    """The held-out evaluation keys (`evaluation.*`), by name."""
    for key in ("episodes", "every"):
        check_value(f"evaluation.{key}", ev.get(key, 0), int)
    if int(ev.episodes) < 1:
        raise ValueError(f"evaluation.episodes={ev.episodes} must be >= 1")
    check_seed("evaluation.seed", ev.seed)
    if int(ev.get("every", 0)) < 0:
        raise ValueError(f"evaluation.every={ev.every} must be >= 0 (iterations; "
                         "0 scores the final policy only)")


def configure(cfg: DictConfig, run_dir: Path, overrides: list[str] | None = None) -> RunSetup:
    """Resolve resume, build and validate the typed configs of one run.

    On resume the saved config.yaml is used; `overrides` (the command line's) may extend the
    budget or change bookkeeping keys (RESUME_OVERRIDABLE), nothing that changes the run, and
    the budget may not end before the newest checkpoint. A fresh run refuses a folder that
    already holds a run (multilift.train.run_folder): nothing is written until all checks pass.
    """
    resume = cfg.get("resume")
    if resume:
        run_dir = Path(resume)
        saved = run_dir / CONFIG_FILE
        if not saved.exists():
            raise ValueError(f"resume={resume!r} is not a run folder (no {CONFIG_FILE})")
        check_same_revision(run_dir)
        changes = _resume_overrides(cfg, list(overrides or []))
        cfg = OmegaConf.merge(OmegaConf.load(saved), {"resume": str(run_dir)})
        for key, value in changes.items():
            OmegaConf.update(cfg, key, value, force_add=True)
        say(f"[multilift] resuming {run_dir} with its saved config"
            + (f", changing {changes}" if changes else ""))
    env_cfg = env_config_from(cfg)
    try:  # before the first device call below: XLA reads its flags when the backend starts
        determinism.apply(bool(cfg.train.get("deterministic", False)))
    except RuntimeError as err:
        raise ValueError(str(err)) from None
    train_cfg = train_config_from(cfg, jax.devices()[0].platform != "cpu")
    _check_evaluation(cfg.evaluation)
    num_agents = env_cfg.team.num_mavs
    train_cfg.check_layout(num_agents, train_cfg.num_devices or jax.local_device_count())
    check_critic_samples(train_cfg.critic_samples, env_cfg.critic in SHARED_INPUT_CRITICS)
    if resume:
        run_folder.check_budget(run_dir, train_cfg)
    else:
        run_folder.check_fresh(run_dir)
    return RunSetup(cfg, Path(run_dir), env_cfg, train_cfg)
