"""Hydra entry point: `python -m multilift.run [group=option ...]` trains, evaluates, summarises.

The only module that sees Hydra objects: it turns the composed DictConfig into the typed
EnvConfig / TrainConfig, validates both before anything compiles, and records the run folder
(resolved config, command line, git revision) before training starts.
"""

import dataclasses
import json
import logging
import subprocess
import sys
from pathlib import Path

import hydra
from hydra.core.config_store import ConfigStore
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

import multilift.quiet  # noqa: F401  (third-party start-up noise off, before jax loads)
from multilift import seed_set
from multilift.ablation.config import base_node as ablation_base_node
from multilift.baselines.config import GeometricGains, NmpcConfig
from multilift.config_types import check_fields, check_value
from multilift.console import next_steps, say
from multilift.control.adapters import ACTION_SPACES, default_scales
from multilift.envs.config import (
    DEFAULT_HISTORY,
    EVAL_TERMINATIONS,
    EnvConfig,
    Perturbations,
    RewardWeights,
    SamplingRanges,
    TerminationLimits,
)
from multilift.envs.revision import check_same_revision, record_revision
from multilift.eval.harness import Scenario
from multilift.refusal import discard_refused_run_dir
from multilift.sim.team import TeamConfig
from multilift.train import determinism, run_folder
from multilift.train.config import RUN_ONLY_FIELDS, TrainConfig, check_seed
from multilift.tune import register_sweeper_plugin
from multilift.tune.secrets import mask

CONF_DIR = str(Path(__file__).resolve().parent.parent / "conf")


def _defaults(obj) -> dict:
    """A dataclass instance as a plain dict of its defaults (tuples as lists)."""
    return json.loads(json.dumps(dataclasses.asdict(obj)))


def _field_defaults(cls) -> dict:
    """A dataclass's fields and defaults as a plain dict; "???" (Hydra: must be set) where a
    field has none."""
    def default(f):
        if f.default_factory is not dataclasses.MISSING:
            return f.default_factory()
        return "???" if f.default is dataclasses.MISSING else f.default

    return json.loads(json.dumps({f.name: default(f) for f in dataclasses.fields(cls)}))


def register_schemas() -> None:
    """Put every typed default into Hydra, so each key can be overridden without '+'.

    The groups' shared bases are root configs named `schema_<group>` (a group option would be
    listed by `--help` as if a user could pick it); `conf/<group>/*.yaml` start from them.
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
    cs.store(name="schema_scenario", node=_field_defaults(Scenario))
    cs.store(name="schema_geometric", node={"name": "geometric", **_defaults(GeometricGains())})
    cs.store(name="schema_ablation", node=ablation_base_node(), package="_global_")
    cs.store(name="schema_nmpc", node={"name": "nmpc", **_defaults(NmpcConfig())})


register_schemas()
# `history: ${default_history:${observation.name}}`: the observation set's default, resolved in
# the composed (and saved) config; an unknown set gives null and is refused by name later.
OmegaConf.register_new_resolver("default_history", DEFAULT_HISTORY.get, replace=True)
register_sweeper_plugin()  # `-m +tune=<study>`: Optuna (conf/hydra/sweeper/optuna.yaml)


def _plain(node) -> dict:
    return OmegaConf.to_container(node, resolve=True) if node is not None else {}


# The env groups of a run config and the dataclasses that type their keys.
TYPED_GROUPS = {"team": TeamConfig, "reward": RewardWeights, "termination": TerminationLimits,
                "sampling": SamplingRanges}


def env_config_from(cfg: DictConfig):
    """Typed EnvConfig of a composed config (raises ValueError naming a bad key)."""
    from multilift.envs import env_config

    for group, cls in TYPED_GROUPS.items():
        check_fields(f"{group}.", cls, _plain(cfg[group]))
    check_value("episode_s", cfg.episode_s, float)
    check_value("history", cfg.history, int)

    return env_config(
        team=_plain(cfg.team),
        action_space=cfg.action_space.name,
        observation=cfg.observation.name,
        history=cfg.history,
        critic=cfg.critic.name,
        reward=_plain(cfg.reward),
        termination=_plain(cfg.termination),
        sampling=_plain(cfg.sampling),
        episode_s=cfg.episode_s,
        action_scales=_plain(cfg.action_space.get("scales")),
    )


def train_config_from(cfg: DictConfig, on_gpu: bool):
    """Typed TrainConfig; the preset's `gpu_overrides` apply on a GPU (and are announced)."""
    values = _plain(cfg.train)
    gpu = values.pop("gpu_overrides", {}) or {}
    if on_gpu and gpu:
        say(f"[multilift] accelerator found: scaling the preset up with {gpu}")
        values.update(gpu)
    allowed = {f.name for f in dataclasses.fields(TrainConfig)}
    unknown = sorted(set(values) - allowed)
    if unknown:
        raise ValueError(f"unknown train key(s) {unknown}; allowed: {sorted(allowed)}")
    check_fields("train.", TrainConfig, values)
    values["seed"] = cfg.seed  # TrainConfig checks it (an integer in the uint32 range)
    return TrainConfig(**values)


def _git_revision() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                              check=True, cwd=Path(__file__).parent).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def _record_run(run_dir: Path, cfg: DictConfig, resumed: bool = False) -> None:
    """config.yaml, command.txt and git_revision.txt; a resume appends its command and revision."""
    run_dir.mkdir(parents=True, exist_ok=True)
    saved = OmegaConf.to_container(cfg, resolve=True)
    saved.pop("resume", None)
    (run_dir / "config.yaml").write_text(OmegaConf.to_yaml(OmegaConf.create(saved)))
    mode = "a" if resumed else "w"
    command = mask(" ".join(["python -m multilift.run", *sys.argv[1:]]))  # storage passwords
    with (run_dir / "command.txt").open(mode) as f:
        f.write(command + "\n")
    with (run_dir / "git_revision.txt").open(mode) as f:
        f.write(_git_revision() + "\n")
    record_revision(run_dir)


def _note_hardware(run_dir: Path) -> None:
    """Add this machine to hardware.txt (a resumed run may have trained on several)."""
    from multilift.hardware import hardware

    path, line = run_dir / "hardware.txt", hardware()
    lines = path.read_text().splitlines() if path.exists() else []
    if line not in lines:
        path.write_text("\n".join([*lines, line]) + "\n")


def _summary_line(summary: dict, untrained: dict) -> str:
    from multilift.eval import metrics as m

    return (
        f"[multilift] {summary.get('env_steps', 0):,} env steps, {summary.get('sps') or 0:,.0f}/s "
        f"after a {summary.get('compile_s', 0):.0f} s compile ({summary.get('wall_time_s', 0):.0f}"
        f" s in all) | held-out "
        f"return {untrained[m.RETURN]:.2f} untrained -> {summary[m.RETURN]:.2f} trained | final "
        f"error {summary[m.FINAL_POS_ERR]:.2f} m, {summary[m.FINAL_ATT_ERR]:.1f} deg | "
        f"survival {100 * summary[m.SURVIVAL]:.0f} %"
    )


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


def configure(cfg: DictConfig, run_dir: Path, overrides: list[str] | None = None):
    """Resolve resume, build and validate the typed configs: (cfg, run_dir, env_cfg, train_cfg).

    On resume the saved config.yaml is used; `overrides` (the command line's) may extend the
    budget or change bookkeeping keys (RESUME_OVERRIDABLE), nothing that changes the run, and
    the budget may not end before the newest checkpoint. A fresh run refuses a folder that
    already holds a run (multilift.train.run_folder): nothing is written until all checks pass.
    """
    import jax

    resume = cfg.get("resume")
    if resume:
        run_dir = Path(resume)
        saved = run_dir / "config.yaml"
        if not saved.exists():
            raise ValueError(f"resume={resume!r} is not a run folder (no config.yaml)")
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
    for key in ("episodes", "every"):
        check_value(f"evaluation.{key}", cfg.evaluation.get(key, 0), int)
    if int(cfg.evaluation.episodes) < 1:
        raise ValueError(f"evaluation.episodes={cfg.evaluation.episodes} must be >= 1")
    check_seed("evaluation.seed", cfg.evaluation.seed)
    if int(cfg.evaluation.get("every", 0)) < 0:
        raise ValueError(f"evaluation.every={cfg.evaluation.every} must be >= 0 (iterations; "
                         "0 scores the final policy only)")
    num_agents = env_cfg.team.num_mavs
    train_cfg.check_layout(num_agents, train_cfg.num_devices or jax.local_device_count())
    if resume:
        run_folder.check_budget(run_dir, train_cfg)
    else:
        run_folder.check_fresh(run_dir)
    return cfg, run_dir, env_cfg, train_cfg


def prepare_folder(cfg: DictConfig, run_dir: Path, env, algo, seed: int) -> dict:
    """Record the run folder (config, command, revision, hardware) and score the untrained
    policy of `seed` on the held-out goals (untrained_eval.json); returns that score."""
    import jax

    from multilift.eval.episodes import evaluate_policy
    from multilift.train.networks import make_policy_fn

    _record_run(run_dir, cfg, resumed=bool(cfg.get("resume")))
    _note_hardware(run_dir)
    ev = cfg.evaluation
    blank = make_policy_fn(algo.actor_spec, algo.actor.init(jax.random.PRNGKey(seed)), 0.0, 1.0)
    untrained = evaluate_policy(env, blank, ev.episodes, ev.seed)
    (run_dir / "untrained_eval.json").write_text(json.dumps(untrained, indent=2) + "\n")
    return untrained


@run_folder.holding_lock  # a second process on run_dir is refused, naming this one
def run(cfg: DictConfig, run_dir: Path, env_cfg, train_cfg, on_log=None) -> dict:
    """Train and evaluate one validated configuration into run_dir; return the summary.

    `on_log(row)` sees every logged metrics row (multilift.train.runner.train).
    """
    from multilift.envs.env import MultiLiftEnv
    from multilift.envs.wrappers import TrainingEnv
    from multilift.eval.episodes import evaluate_policy
    from multilift.train.mappo import MAPPO
    from multilift.train.runner import train

    env = MultiLiftEnv(env_cfg)
    algo = MAPPO(TrainingEnv(env, env_cfg.episode_steps), train_cfg)
    say("[multilift] compiling 2 programs (the held-out evaluation, then the training step); "
        "on a CPU this takes minutes")
    untrained = prepare_folder(cfg, run_dir, env, algo, train_cfg.seed)
    ev = cfg.evaluation
    summary = train(
        TrainingEnv(env, env_cfg.episode_steps), train_cfg, run_dir, resume=bool(cfg.get("resume")),
        eval_fn=lambda policy: evaluate_policy(env, policy, ev.episodes, ev.seed),
        eval_every=int(ev.get("every", 0)),
        on_log=on_log,
    )
    say(_summary_line(summary, untrained))
    say(next_steps(run_dir))
    return summary


@hydra.main(version_base="1.3", config_path=CONF_DIR, config_name="config")
def main(cfg: DictConfig) -> dict | None:
    """Hydra entry; configuration errors exit with the message, not a traceback.

    `+ablation=<name>` jobs run as ablation cells (multilift.ablation). In an Optuna trial
    (multilift.tune) a bad sampled configuration raises instead, so the study records the trial
    as failed and goes on; the trial reports training rows for pruning and returns its
    objective's metrics.
    """
    from multilift.tune.trial import tuning_trial

    logging.getLogger("absl").setLevel(logging.WARNING)
    hydra_cfg = HydraConfig.get()
    output_dir = Path(hydra_cfg.runtime.output_dir)
    if cfg.get("ablation") is not None:  # `+ablation=<name>`: a cell of an ablation sweep
        from multilift.ablation.cell import run_cell

        return run_cell(cfg, output_dir)
    if seed_set.wanted(cfg):  # `seed=[0,1,2]`: one program, a run folder per seed
        return seed_set.main(cfg, output_dir, list(hydra_cfg.overrides.task))
    trial = tuning_trial()
    try:
        configured = configure(cfg, output_dir, list(hydra_cfg.overrides.task))
    except ValueError as err:
        if trial is not None:
            raise
        if not cfg.get("resume"):
            discard_refused_run_dir(output_dir)
        sys.exit(f"[multilift] configuration error: {err}")
    summary = run(*configured, on_log=trial.report if trial else None)
    return trial.metrics(configured[1], summary) if trial else summary


if __name__ == "__main__":
    main()
