"""One run trained into its folder: record the folder, score the untrained policy, train, score
the held-out goals; `train_run` returns the summary.

The env and its batched `TrainingEnv` are built once per run and shared by the untrained score,
the trainer and its evaluations.
"""

import json
import subprocess
from collections.abc import Callable
from pathlib import Path

import jax
from omegaconf import DictConfig, OmegaConf

from multilift.console import next_steps, say
from multilift.envs.env import MultiLiftEnv
from multilift.envs.revision import record_revision
from multilift.envs.wrappers import TrainingEnv
from multilift.eval import metrics as m
from multilift.eval.episodes import evaluate_policies, evaluate_policy
from multilift.hardware import hardware
from multilift.pipeline.config import RunSetup
from multilift.pipeline.layout import (
    COMMAND_FILE,
    CONFIG_FILE,
    GIT_REVISION_FILE,
    HARDWARE_FILE,
    UNTRAINED_EVAL_FILE,
)
from multilift.train import run_folder
from multilift.train.config import TrainConfig
from multilift.train.mappo import actor_spec
from multilift.train.networks import make_actor, make_policy_fn
from multilift.train.runner import train


def git_revision() -> str:
    """The code's git revision, or "unknown" outside a git checkout."""
    try:
        return subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                              check=True, cwd=Path(__file__).parent).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def record_run(run_dir: Path, cfg: DictConfig, command: str, resumed: bool = False) -> None:
    """config.yaml, command.txt and git_revision.txt; a resume appends its command and revision.

    `command` is the command line that launched this process (passwords masked)."""
    run_dir.mkdir(parents=True, exist_ok=True)
    saved = OmegaConf.to_container(cfg, resolve=True)
    saved.pop("resume", None)
    (run_dir / CONFIG_FILE).write_text(OmegaConf.to_yaml(OmegaConf.create(saved)))
    mode = "a" if resumed else "w"
    with (run_dir / COMMAND_FILE).open(mode) as f:
        f.write(command + "\n")
    with (run_dir / GIT_REVISION_FILE).open(mode) as f:
        f.write(git_revision() + "\n")
    record_revision(run_dir)


def note_hardware(run_dir: Path) -> None:
    """Add this machine to hardware.txt (a resumed run may have trained on several)."""
    path, line = run_dir / HARDWARE_FILE, hardware()
    lines = path.read_text().splitlines() if path.exists() else []
    if line not in lines:
        path.write_text("\n".join([*lines, line]) + "\n")


def summary_line(summary: dict, untrained: dict) -> str:
    """The console line of a finished run: budget, throughput, untrained -> trained scores."""
    return (
        f"[multilift] {summary.get('env_steps', 0):,} env steps, {summary.get('sps') or 0:,.0f}/s "
        f"after a {summary.get('compile_s', 0):.0f} s compile ({summary.get('wall_time_s', 0):.0f}"
        f" s in all) | held-out "
        f"return {untrained[m.RETURN]:.2f} untrained -> {summary[m.RETURN]:.2f} trained | final "
        f"error {summary[m.FINAL_POS_ERR]:.2f} m, {summary[m.FINAL_ATT_ERR]:.1f} deg | "
        f"survival {100 * summary[m.SURVIVAL]:.0f} %"
    )


def untrained_policy(env: TrainingEnv, train_cfg: TrainConfig, seed: int) -> Callable:
    """The deterministic policy of a freshly initialised actor (PRNG key `seed`)."""
    spec = actor_spec(env, train_cfg)
    return make_policy_fn(spec, make_actor(spec).init(jax.random.PRNGKey(seed)), 0.0, 1.0)


def held_out_eval(env: MultiLiftEnv, ev: DictConfig) -> Callable[[Callable], dict]:
    """policy -> its held-out goal metrics (`evaluation.episodes` at `evaluation.seed`)."""
    return lambda policy: evaluate_policy(env, policy, ev.episodes, ev.seed)


def held_out_evals(env: MultiLiftEnv, ev: DictConfig) -> Callable[[list], list[dict]]:
    """held_out_eval of a seed set's policies as one program: policies -> a dict each."""
    return lambda policies: evaluate_policies(env, policies, ev.episodes, ev.seed)


def prepare_folder(setup: RunSetup, env: MultiLiftEnv, training_env: TrainingEnv,
                   command: str) -> dict:
    """Record the run folder (config, command, revision, hardware) and score the untrained
    policy of the run's seed on the held-out goals (untrained_eval.json, or its `kept_untrained`
    score on a resume); returns that score."""
    kept = kept_untrained(setup)
    record_folder(setup, command)
    if kept is not None:
        return kept
    blank = untrained_policy(training_env, setup.train_cfg, setup.train_cfg.seed)
    return write_untrained(setup, held_out_eval(env, setup.cfg.evaluation)(blank))


def kept_untrained(setup: RunSetup) -> dict | None:
    """A resumed run's untrained_eval.json, where it still holds: the run resumes with the
    saved config that score was taken under, and this command's `evaluation` keys (which a
    resume may change) equal the saved ones. Else None (score it again). Call it before
    `record_folder` rewrites config.yaml. It spares a resume the evaluation program's
    compile and run, most of a minute on a CPU."""
    path, saved = setup.run_dir / UNTRAINED_EVAL_FILE, setup.run_dir / CONFIG_FILE
    if not (setup.resumed and path.exists() and saved.exists()):
        return None
    before = OmegaConf.to_container(OmegaConf.load(saved).get("evaluation", {}), resolve=True)
    if before != OmegaConf.to_container(setup.cfg.evaluation, resolve=True):
        return None
    try:
        return json.loads(path.read_text())
    except ValueError:  # a cut file: score it again
        return None


def record_folder(setup: RunSetup, command: str) -> None:
    """The run folder's records: config, command, revision, hardware."""
    record_run(setup.run_dir, setup.cfg, command, resumed=setup.resumed)
    note_hardware(setup.run_dir)


def write_untrained(setup: RunSetup, score: dict) -> dict:
    """The untrained policy's held-out score into untrained_eval.json; returns it."""
    (setup.run_dir / UNTRAINED_EVAL_FILE).write_text(json.dumps(score, indent=2) + "\n")
    return score


def build_envs(setup: RunSetup) -> tuple[MultiLiftEnv, TrainingEnv]:
    """The run's env and its batched, auto-resetting training view (built once per run)."""
    env = MultiLiftEnv(setup.env_cfg)
    return env, TrainingEnv(env, setup.env_cfg.episode_steps)


def train_run(setup: RunSetup, command: str,
              on_log: Callable[[dict], None] | None = None) -> dict:
    """Train and evaluate one validated run into its folder; returns the summary.

    `command` is recorded in command.txt; `on_log(row)` sees every logged metrics row
    (multilift.train.runner.train). A second process on the folder is refused, naming the one
    that holds it (run_folder.RunFolderError)."""
    with run_folder.locked(setup.run_dir):
        env, training_env = build_envs(setup)
        say("[multilift] compiling the training step and the held-out evaluation; on a CPU "
            "this takes minutes")
        untrained = prepare_folder(setup, env, training_env, command)
        ev = setup.cfg.evaluation
        summary = train(training_env, setup.train_cfg, setup.run_dir, resume=setup.resumed,
                        eval_fn=held_out_eval(env, ev), eval_every=int(ev.get("every", 0)),
                        on_log=on_log)
    say(summary_line(summary, untrained))
    say(next_steps(setup.run_dir))
    return summary
