"""The training loop: iterate `training_step`, log, checkpoint, resume, export the policy."""

import json
import logging
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import jax
import numpy as np

from multilift.train import logger as names
from multilift.train.checkpoint import Checkpointer, save_policy
from multilift.train.config import RUN_ONLY_FIELDS, TrainConfig
from multilift.train.logger import MetricsLogger, WandbWriter
from multilift.train.mappo import MAPPO
from multilift.train.networks import make_policy_fn
from multilift.train.run_folder import (
    CHECKPOINT_DIR,
    POLICY_DIR,
    SUMMARY_FILE,
    TRAIN_CONFIG_FILE,
    RunFolderError,
)
from multilift.train.stop import StopRequest

if TYPE_CHECKING:
    from multilift.envs.wrappers import TrainingEnv

# summary.json's one throughput: env steps trained in this session / its training seconds
# (compile excluded; a resumed run counts only its own session).
SUMMARY_SPS = "sps"

# Checkpoint meta and summary.json (where not empty): the iterations at which a resume found no
# env states in its checkpoint and spawned the envs afresh (from there on the run is no longer
# bit for bit an uninterrupted one).
RESPAWNED = "envs_respawned_at"

# Averages over ended episodes: undefined in an iteration where none ended.
_PER_EPISODE_PREFIXES = ("episode/return", "episode/length", "termination/")

_log = logging.getLogger(__name__)


class TrainingDiverged(RuntimeError):
    """A loss, parameter, normaliser or reward became NaN/inf; the run was stopped."""


def check_resumable(saved: dict, cfg: TrainConfig) -> None:
    """Raise ValueError naming the train keys (not RUN_ONLY_FIELDS) that differ from `saved`.

    A key a checkpoint predates (added to TrainConfig since) counts as its default."""
    current, defaults = cfg.to_dict(), TrainConfig().to_dict()
    changed = sorted(k for k in current
                     if k not in RUN_ONLY_FIELDS and saved.get(k, defaults[k]) != current[k])
    if changed:
        detail = ", ".join(f"train.{k}: {saved.get(k)!r} -> {current[k]!r}" for k in changed)
        raise ValueError(f"cannot resume: config differs from the checkpoint's ({detail})")


def host_value(value) -> float:
    """A device metric as a Python float whose repr is the shortest decimal of the metric's own
    precision: a float32 0.005 prints as 0.005, not as its float64 widening
    0.004999999888241291. It converts back to the same float32 (or bfloat16) bit for bit, so
    metrics.csv loses nothing and carries no digits the value never had."""
    array = np.asarray(value)
    if array.dtype.kind == "f" and array.dtype.itemsize < 8:
        return float(str(array.astype(np.float32)[()]))
    return float(array)


def host_metrics(metrics: dict, iteration: int, env_steps: int, sps: float,
                 wall_s: float) -> dict[str, float | None]:
    """The metrics.csv row of one iteration (per-episode averages None where none ended).
    Throughput to 0.1 env steps/s and wall time to the millisecond; the device metrics as
    `host_value`."""
    row: dict[str, float | None] = {
        names.ITERATION: iteration, names.ENV_STEPS: env_steps, names.SPS: round(sps, 1),
        names.WALL_TIME: round(wall_s, 3),
    }
    ended = float(metrics["episode/count"]) > 0
    for name, value in metrics.items():
        undefined = not ended and name.startswith(_PER_EPISODE_PREFIXES)
        row[name] = None if undefined else host_value(value)
    return row


def divergence(health: dict, iteration: int, last_good: int | None) -> TrainingDiverged:
    """The error of a run whose health flags (name -> finite?) failed at `iteration`."""
    bad = ", ".join(k for k, ok in health.items() if not ok)
    kept = (f"last good checkpoint: iteration {last_good}" if last_good is not None
            else "no checkpoint was written")
    return TrainingDiverged(f"training diverged at iteration {iteration}: non-finite {bad} "
                            f"({kept})")


def completed(algo: MAPPO, state, meta: dict, seed: int, where: Path) -> tuple:
    """(restored `state` made whole, the iterations its envs were respawned at): a checkpoint
    without env states (`multilift.train.checkpoint`) resumes on envs spawned afresh."""
    respawned = list(meta.get(RESPAWNED, []))
    if state.env_state is None:
        state = algo.with_fresh_envs(state, seed)
        respawned.append(int(meta["iteration"]))
        print(f"[multilift] {where}: checkpoint {meta['iteration']} holds no env states; "
              "resuming on envs spawned afresh (no longer bit for bit an uninterrupted run)",
              flush=True)
    return state, respawned


class Runner:
    """One run folder: restores or starts the training state, iterates, checkpoints, exports."""

    def __init__(self, env: "TrainingEnv", cfg: TrainConfig, run_dir: Path, resume: bool):
        self.cfg = cfg
        self.run_dir = Path(run_dir)
        self.run_dir.mkdir(parents=True, exist_ok=True)
        self.algo = MAPPO(env, cfg)
        self.checkpoints = Checkpointer(self.run_dir / CHECKPOINT_DIR, cfg.checkpoint_keep)
        latest = self.checkpoints.latest()
        self.resumed = latest is not None
        self.wall_before = 0.0
        self.respawned: list[int] = []
        if self.resumed and not resume:
            self.checkpoints.close()
            raise FileExistsError(f"{self.run_dir} already holds checkpoints; pass resume=True "
                                  "or use a new run_dir")
        if self.resumed:
            _, state, meta = self.checkpoints.restore_newest(self.algo.abstract_state())
            check_resumable(meta["config"], cfg)
            self.state, self.respawned = completed(self.algo, state, meta, cfg.seed,
                                                   self.run_dir)
            self.wall_before = float(meta["wall_time_s"])
        else:
            self.state = self.algo.init_state(cfg.seed)
        self.start = int(jax.device_get(self.state.iteration))
        if self.start > cfg.num_iterations:
            self.checkpoints.close()
            raise RunFolderError(
                f"{self.run_dir}: train.total_env_steps={cfg.total_env_steps:,} is below the "
                f"{self.start * cfg.steps_per_iteration:,} env steps its checkpoint has done")
        (self.run_dir / TRAIN_CONFIG_FILE).write_text(json.dumps(cfg.to_dict(), indent=2) + "\n")

    def policy(self):
        """The current deterministic policy (a `Policy`)."""
        return make_policy_fn(self.algo.actor_spec, *self.algo.policy_arrays(self.state))

    def learn(self, progress: bool, eval_fn: Callable | None = None, eval_every: int = 0,
              on_log: Callable[[dict], None] | None = None) -> float:
        """Run the remaining iterations; returns this session's wall time in seconds.

        With eval_fn and eval_every > 0, every eval_every-th iteration (but the last, which
        export scores) also logs eval_fn(policy) in its metrics row; its time is excluded from
        the wall time, so time-to-target reads off `charts/wall_time_s` of training alone
        (the training step's compile included; the returned session time excludes it, and the
        progress bar starts after it, so its rate and ETA are those of training).
        `on_log(row)` is called with every logged metrics row (after it is written); an
        exception it raises (e.g. a pruned tuning trial) stops the run like any other.
        """
        cfg, last = self.cfg, self.cfg.num_iterations
        self.compile_s = self._compile() if self.start < last else 0.0
        wandb = (None if cfg.wandb == "off" else
                 WandbWriter(self.run_dir, cfg.wandb, cfg.wandb_project, cfg.to_dict()))
        log = MetricsLogger(self.run_dir, last * cfg.steps_per_iteration,
                            resume_from=self.start if self.resumed else None, progress=progress,
                            wandb=wandb)
        self.log = log
        begin = time.perf_counter() - self.compile_s
        try:
            with StopRequest() as stop:
                for iteration in range(self.start + 1, last + 1):
                    tick = time.perf_counter()
                    metrics = self._iterate(iteration)
                    now = time.perf_counter()
                    env_steps = iteration * cfg.steps_per_iteration
                    sps = cfg.steps_per_iteration / (now - tick)
                    wall = self.wall_before + now - begin
                    row = host_metrics(metrics, iteration, env_steps, sps, wall)
                    if eval_fn is not None and eval_every and iteration % eval_every == 0 \
                            and iteration != last:
                        paused = time.perf_counter()
                        row.update(eval_fn(self.policy()))
                        begin += time.perf_counter() - paused
                    if iteration % cfg.log_every == 0 or iteration == last:
                        log.log(row)
                        if on_log is not None:
                            on_log(row)
                    log.progress(env_steps, sps, row[names.EPISODE_RETURN])
                    stopping = stop.stops_after(iteration, last)
                    if iteration % cfg.checkpoint_every == 0 or iteration == last or stopping:
                        self.checkpoints.save(iteration, self.state, {
                            "config": cfg.to_dict(), "iteration": iteration,
                            "env_steps": env_steps, "wall_time_s": wall,
                            RESPAWNED: self.respawned})
                    if stopping:
                        stop.stopped_after(iteration)
        finally:
            log.close()
            self.checkpoints.close()
        return time.perf_counter() - begin - self.compile_s

    def _compile(self) -> float:
        """Compile training_step ahead of the loop (or load it from the persistent cache)."""
        _log.info("compiling the training step (%d env x %d steps per iteration) ...",
                 self.cfg.num_envs, self.cfg.rollout_steps)
        tick = time.perf_counter()
        self.step_fn = self.lower().compile()
        seconds = time.perf_counter() - tick
        _log.info("training step ready in %.0f s; training %d iterations", seconds,
                 self.cfg.num_iterations - self.start)
        return seconds

    def lower(self):
        """The training step lowered for the abstract state (one program whether the run
        starts or resumes, so a resume hits the persistent compilation cache)."""
        return self.algo.training_step.lower(self.algo.abstract_state())

    def _iterate(self, iteration: int) -> dict:
        """One training_step; the state advances only if everything stayed finite."""
        state, metrics, health = self.step_fn(self.state)
        metrics, health = jax.device_get((metrics, health))
        if not all(health.values()):
            raise divergence(health, iteration, self.checkpoints.latest())
        self.state = state
        return metrics

    def export(self, session_s: float, eval_fn: Callable | None) -> dict:
        """Write policy/ and summary.json; returns the summary (see `export_run`)."""
        return export_run(self.run_dir, self.cfg, self.algo.actor_spec,
                          self.algo.policy_arrays(self.state), self.log, self.start,
                          self.wall_before, session_s, self.compile_s, eval_fn,
                          respawned=self.respawned)


def export_run(run_dir: Path, cfg: TrainConfig, spec, arrays: tuple, log: MetricsLogger,
               start: int, wall_before: float, session_s: float, compile_s: float,
               eval_fn: Callable | None, *, respawned: list[int]) -> dict:
    """Write run_dir/policy/ and run_dir/summary.json of a finished run; returns the summary.

    Per-episode averages (`episode/return`, ...) are the last logged iteration's where an
    episode ended (null only if none ever ended); the timing columns of metrics.csv are
    replaced by one throughput, `sps` (SUMMARY_SPS), and `compile_s`.

    Args:
      arrays: (actor params, actor obs mean [Da], actor obs std [Da]) (`MAPPO.policy_arrays`).
      log: the run's (closed) metrics logger; start: the iteration this session started from;
      wall_before: training wall time of earlier sessions; session_s: this session's training
      seconds (compile excluded); compile_s: this session's compile of the training step;
      respawned: the iterations its envs were spawned afresh at (RESPAWNED; `completed`).
    """
    last = cfg.num_iterations
    params, obs_mean, obs_std = arrays
    save_policy(Path(run_dir) / POLICY_DIR, spec, params, obs_mean, obs_std)
    trained = (last - start) * cfg.steps_per_iteration
    summary = {k: v for k, v in log.last.items() if k not in names.TIMING_METRICS}
    summary.update({k: v for k, v in log.last_defined.items()
                    if k.startswith(_PER_EPISODE_PREFIXES) and summary.get(k) is None})
    summary.update({
        "env_steps": last * cfg.steps_per_iteration,
        "iterations": last,
        "wall_time_s": wall_before + session_s + compile_s,
        "compile_s": compile_s,
        SUMMARY_SPS: trained / session_s if trained else None,
    })
    if respawned:
        summary[RESPAWNED] = list(respawned)
    if eval_fn is not None:
        summary.update(eval_fn(make_policy_fn(spec, params, obs_mean, obs_std)))
    text = json.dumps(summary, indent=2, default=float) + "\n"
    (Path(run_dir) / SUMMARY_FILE).write_text(text)
    return summary


def train(env: "TrainingEnv", cfg: TrainConfig, run_dir: Path, resume: bool = False,
          progress: bool = True, eval_fn: Callable[[Callable], dict] | None = None,
          eval_every: int = 0, on_log: Callable[[dict], None] | None = None) -> dict:
    """Train MAPPO on a TrainingEnv; write metrics, checkpoints, policy and summary to run_dir.

    Args:
      env: a `multilift.envs.wrappers.TrainingEnv` (batched reset/step, obs dict).
      cfg: trainer configuration.
      run_dir: output folder (created).
      resume: continue from the newest checkpoint in run_dir/checkpoints (fresh if none).
        Without it, a run_dir that already holds checkpoints raises FileExistsError.
      progress: show a tqdm bar.
      eval_fn: optional callable(policy_fn) -> dict, run on the final policy; merged into the
        summary. policy_fn maps obs_actor [..., N, Da] to deterministic actions [..., N, A].
      eval_every: also score the policy with eval_fn every this many iterations (0: final
        only); the results land in metrics.csv as extra columns of those rows.
      on_log: optional callable(row) given each metrics row as it is logged (the metrics.csv
        names; None where undefined), e.g. to report intermediate values to a tuner.

    Returns:
      The summary dict (also written to run_dir/summary.json).

    Raises:
      TrainingDiverged: a NaN/inf appeared; the newest checkpoint is the last finite state.
    """
    runner = Runner(env, cfg, run_dir, resume)
    session_s = runner.learn(progress, eval_fn, eval_every, on_log)
    return runner.export(session_s, eval_fn)
