"""Several seeds of one configuration as one compiled program, each into its own run folder.

`SeedsMAPPO` puts a leading seed axis [S, ...] on every leaf of the `TrainState` (parameters,
optimiser and normaliser states, env states, keys) and `jax.vmap`s MAPPO's `init` and
`training_step` over it inside the same `shard_map` over devices (env states: [S, num_envs, ...],
split over devices on their second axis). One compile serves all S seeds, and each seed's update
is the single-seed update of that seed (to rounding: vmap batches the matmuls).

A seed whose step turns non-finite keeps its last finite state (the program masks its update)
and is recorded failed; the others go on. `train_seeds` is the loop: every seed writes the files
a single run writes (metrics.csv, tb/, checkpoints/, policy/, summary.json, train_config.json),
with single-seed checkpoints, so a seed folder resumes, reports and evaluates like any run.
"""

import functools
import json
import logging
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import jax
import jax.numpy as jnp
import numpy as np
from jax.sharding import NamedSharding
from jax.sharding import PartitionSpec as P

from multilift.train.checkpoint import Checkpointer
from multilift.train.config import TrainConfig
from multilift.train.logger import MetricsLogger
from multilift.train.mappo import MAPPO, TrainState, abstract_of, leaf_shardings
from multilift.train.networks import make_policy_fn
from multilift.train.run_folder import CHECKPOINT_DIR, TRAIN_CONFIG_FILE
from multilift.train.runner import (
    RESPAWNED,
    TrainingDiverged,
    check_resumable,
    completed,
    divergence,
    export_run,
    host_metrics,
)
from multilift.train.stop import StopRequest

if TYPE_CHECKING:
    from multilift.envs.wrappers import TrainingEnv

_log = logging.getLogger(__name__)


def _seeded(spec: P) -> P:
    return P(None, *spec)


def seed_slice(state: TrainState, index: int) -> TrainState:
    """The single-seed state of seed `index` of a seeded state (leaves [S, ...] -> [...])."""
    return jax.tree_util.tree_map(lambda x: x[index], state)


class SeedsMAPPO:
    """The jitted `init` and `training_step` of MAPPO for `num_seeds` seeds at once.

    `algo` is the single-seed MAPPO of the same env and config (its specs, networks, policy
    export and checkpoint layout are the seeds' too).
    """

    def __init__(self, env: Any, cfg: TrainConfig, num_seeds: int):
        if num_seeds < 1:
            raise ValueError(f"num_seeds={num_seeds} must be >= 1")
        self.algo = MAPPO(env, cfg)
        self.num_seeds = num_seeds
        self.cfg = cfg
        mesh = self.algo.mesh
        self.state_specs = jax.tree_util.tree_map(_seeded, self.algo.state_specs,
                                                  is_leaf=lambda x: isinstance(x, P))
        self.state_shardings = jax.tree_util.tree_map(
            lambda spec: NamedSharding(mesh, spec), self.state_specs,
            is_leaf=lambda x: isinstance(x, P))
        shard = functools.partial(jax.shard_map, mesh=mesh, check_vma=False)
        init = jax.vmap(self.algo._init, in_axes=(0, None, None))
        self.init = jax.jit(shard(init, in_specs=(P(), P(), P()), out_specs=self.state_specs))
        donate = (0,) if jax.local_devices()[0].platform != "cpu" else ()
        self.training_step = jax.jit(
            shard(self._training_step, in_specs=(self.state_specs, P()),
                  out_specs=(self.state_specs, P(), P(), P())),
            donate_argnums=donate)

    def _training_step(self, state: TrainState, active: jax.Array):
        """One iteration of every seed; a seed not `active` [S] or not finite keeps its state.

        Returns (state, metrics {name: [S]}, health {name: bool [S]}, advanced bool [S]).
        """
        new, metrics, health = jax.vmap(self.algo._training_step)(state)
        advanced = active & jnp.all(jnp.stack(list(health.values())), axis=0)

        def keep(fresh, old):
            mask = advanced.reshape(advanced.shape + (1,) * (fresh.ndim - 1))
            return jnp.where(mask, fresh, old)

        return jax.tree_util.tree_map(keep, new, state), metrics, health, advanced

    def init_state(self, seeds: list[int]) -> TrainState:
        """Fresh seeded state [S, ...] from integer seeds (seed i: `MAPPO.init_state(seeds[i])`)."""
        self._check_count(seeds)
        keys = jnp.stack([jax.random.PRNGKey(int(s)) for s in seeds])
        return self.init(keys, self.algo.task_data, self.algo.hyper_data)

    def stack(self, states: list[TrainState]) -> TrainState:
        """Single-seed states (e.g. restored checkpoints) as one seeded state [S, ...]."""
        self._check_count(states)
        stacked = jax.tree_util.tree_map(lambda *xs: jnp.stack(xs), *states)
        return jax.device_put(stacked, leaf_shardings(stacked, self.state_shardings))

    def abstract_state(self) -> TrainState:
        """Shapes, dtypes and shardings of the seeded state [S, ...]: what the training step
        is compiled for, fresh or resumed alike (`multilift.train.mappo.abstract_of`)."""
        keys = jnp.stack([jax.random.PRNGKey(0)] * self.num_seeds)
        shapes = jax.eval_shape(self.init, keys, self.algo.task_data, self.algo.hyper_data)
        return abstract_of(shapes, self.state_shardings)

    def _check_count(self, items: list) -> None:
        if len(items) != self.num_seeds:
            raise ValueError(f"{len(items)} seeds given to a program of {self.num_seeds}")


def check_no_wandb(cfg: TrainConfig) -> None:
    """W&B logs one run per process (`train.wandb`): seeds trained together are refused it."""
    if cfg.wandb != "off":
        raise ValueError(f"train.wandb={cfg.wandb!r} logs a single-seed run; seeds trained "
                         "together (seed=[...], ablation cells) need train.wandb=off")


def _check_same_run(cfgs: list[TrainConfig]) -> None:
    """Seeds train in lock step: their configs may differ in the seed only (no W&B)."""
    check_no_wandb(cfgs[0])
    first = {k: v for k, v in cfgs[0].to_dict().items() if k != "seed"}
    for cfg in cfgs[1:]:
        other = {k: v for k, v in cfg.to_dict().items() if k != "seed"}
        changed = sorted(k for k in first if first[k] != other[k])
        if changed:
            raise ValueError(f"seeds trained together must share every train key but seed; "
                             f"seed {cfg.seed} differs in {[f'train.{k}' for k in changed]}")
    seeds = [c.seed for c in cfgs]
    if len(set(seeds)) != len(seeds):
        raise ValueError(f"seeds {seeds} repeat a seed")


class _SeedFolder:
    """The outputs of one seed: its run folder, checkpoints, metrics logger and outcome."""

    def __init__(self, cfg: TrainConfig, run_dir: Path, resume: bool):
        self.cfg, self.run_dir = cfg, Path(run_dir)
        self.run_dir.mkdir(parents=True, exist_ok=True)
        self.checkpoints = Checkpointer(self.run_dir / CHECKPOINT_DIR, cfg.checkpoint_keep)
        self.latest = self.checkpoints.latest()
        if self.latest is not None and not resume:
            self.checkpoints.close()
            raise FileExistsError(f"{self.run_dir} already holds checkpoints; pass resume=True "
                                  "or use a new run_dir")
        self.failure: TrainingDiverged | None = None
        self.wall_before = 0.0
        self.respawned: list[int] = []
        self.log: MetricsLogger | None = None

    def restore(self, algo: MAPPO) -> TrainState:
        state, meta = self.checkpoints.restore(self.latest, algo.abstract_state())
        check_resumable(meta["config"], self.cfg)
        self.wall_before = float(meta["wall_time_s"])
        state, self.respawned = completed(algo, state, meta, self.cfg.seed, self.run_dir)
        return state


def _start(folders: list[_SeedFolder]) -> int | None:
    """The common checkpoint iteration of the seeds (None: all fresh); refuses a mix."""
    starts = {f.latest for f in folders}
    if len(starts) > 1:
        detail = ", ".join(f"{f.run_dir}: {f.latest}" for f in folders)
        raise ValueError(f"seeds trained together must resume from the same iteration ({detail}"
                         "); train them in groups of equal checkpoint iteration")
    return starts.pop()


class SeedsRunner:
    """S run folders trained by one `SeedsMAPPO`: restore or start, iterate, checkpoint, export."""

    def __init__(self, env: "TrainingEnv", cfgs: list[TrainConfig], run_dirs: list[Path],
                 resume: bool):
        if not cfgs or len(cfgs) != len(run_dirs):
            raise ValueError(f"{len(cfgs)} configs for {len(run_dirs)} run folders")
        _check_same_run(cfgs)
        self.cfg = cfgs[0]
        self.program = SeedsMAPPO(env, self.cfg, len(cfgs))
        self.folders = [_SeedFolder(c, d, resume) for c, d in zip(cfgs, run_dirs, strict=True)]
        start = _start(self.folders)
        self.resumed = start is not None
        if self.resumed:
            self.state = self.program.stack([f.restore(self.program.algo) for f in self.folders])
        else:
            self.state = self.program.init_state([c.seed for c in cfgs])
        self.start = start or 0
        for folder in self.folders:
            text = json.dumps(folder.cfg.to_dict(), indent=2) + "\n"
            (folder.run_dir / TRAIN_CONFIG_FILE).write_text(text)

    def learn(self, progress: bool, eval_fn: Callable | None = None,
              eval_every: int = 0) -> float:
        """Run the remaining iterations of every seed; returns this session's wall time (s).

        eval_fn / eval_every as in `multilift.train.runner.Runner.learn`, but eval_fn takes
        the list of the seeds' policies and returns a metrics dict per policy (one program
        for all of them: `multilift.eval.episodes.evaluate_policies`). The progress bar
        follows the first seed; every seed logs its own rows (sps: its own env steps/s).
        """
        cfg, last = self.cfg, self.cfg.num_iterations
        active = np.ones(len(self.folders), bool)
        # Before the loggers: the progress bar's rate and ETA are those of training.
        self.compile_s = self._compile(active) if self.start < last else 0.0
        for i, folder in enumerate(self.folders):
            folder.log = MetricsLogger(folder.run_dir, last * cfg.steps_per_iteration,
                                       resume_from=self.start if self.resumed else None,
                                       progress=progress and i == 0)
        begin = time.perf_counter() - self.compile_s
        try:
            with StopRequest() as stop:
                for iteration in range(self.start + 1, last + 1):
                    tick = time.perf_counter()
                    self.state, metrics, health, advanced = self.step_fn(
                        self.state, jnp.asarray(active))
                    metrics, health, advanced = jax.device_get((metrics, health, advanced))
                    now = time.perf_counter()
                    for i, folder in enumerate(self.folders):
                        if active[i] and not advanced[i]:
                            folder.failure = divergence({k: v[i] for k, v in health.items()},
                                                        iteration, folder.checkpoints.latest())
                            active[i] = False
                    evaluated, paused = {}, 0.0
                    if eval_fn is not None and eval_every and iteration % eval_every == 0 \
                            and iteration != last and active.any():
                        indices = list(np.flatnonzero(active))
                        tick_eval = time.perf_counter()
                        results = eval_fn([self._policy(i) for i in indices])
                        evaluated = dict(zip(indices, results, strict=True))
                        paused = time.perf_counter() - tick_eval
                    stopping = stop.stops_after(iteration, last)  # one reading for all seeds
                    for i, folder in enumerate(self.folders):
                        if active[i]:
                            self._log(folder, i, iteration, metrics, now - tick, now - begin,
                                      evaluated.get(i, {}), checkpoint=stopping)
                    begin += paused
                    if not active.any():
                        break
                    if stopping:
                        stop.stopped_after(iteration)
        finally:
            for folder in self.folders:
                folder.log.close()
                folder.checkpoints.close()
        return time.perf_counter() - begin - self.compile_s

    def _compile(self, active: np.ndarray) -> float:
        """Compile the seeds' training_step ahead of the loop (as `Runner._compile` does), so
        that steps/s and the progress bar's rate exclude it; returns its seconds."""
        _log.info("compiling the training step (%d seeds x %d env x %d steps per iteration) ...",
                  len(self.folders), self.cfg.num_envs, self.cfg.rollout_steps)
        tick = time.perf_counter()
        self.step_fn = self.lower(active).compile()
        seconds = time.perf_counter() - tick
        _log.info("training step ready in %.0f s; training %d iterations", seconds,
                  self.cfg.num_iterations - self.start)
        return seconds

    def lower(self, active: np.ndarray):
        """The seeds' training step lowered for their abstract state (one program whether the
        seeds start or resume, so a resume hits the persistent compilation cache)."""
        return self.program.training_step.lower(self.program.abstract_state(),
                                                jnp.asarray(active))

    def _log(self, folder: _SeedFolder, index: int, iteration: int, metrics: dict,
             step_s: float, session_s: float, evaluation: dict, checkpoint: bool) -> None:
        """Log (with `evaluation`, the held-out metrics of this iteration, if any) and
        checkpoint seed `index` after `iteration` (when due, or if `checkpoint`)."""
        cfg, last = self.cfg, self.cfg.num_iterations
        env_steps = iteration * cfg.steps_per_iteration
        sps = cfg.steps_per_iteration / step_s
        wall = folder.wall_before + session_s
        row = host_metrics({k: v[index] for k, v in metrics.items()}, iteration, env_steps,
                           sps, wall)
        row.update(evaluation)
        if iteration % cfg.log_every == 0 or iteration == last:
            folder.log.log(row)
        folder.log.progress(env_steps, sps, row["episode/return"])
        if iteration % cfg.checkpoint_every == 0 or iteration == last or checkpoint:
            folder.checkpoints.save(iteration, seed_slice(self.state, index), {
                "config": folder.cfg.to_dict(), "iteration": iteration,
                "env_steps": env_steps, "wall_time_s": wall, RESPAWNED: folder.respawned})

    def _policy(self, index: int):
        algo = self.program.algo
        return make_policy_fn(algo.actor_spec,
                              *algo.policy_arrays(seed_slice(self.state, index)))

    def export(self, session_s: float, eval_fn: Callable | None) -> list:
        """Write policy/ and summary.json of every seed that finished (their final held-out
        evaluation one program for all, eval_fn as in `learn`); returns, per seed, its
        summary or its `TrainingDiverged`."""
        algo = self.program.algo
        finished = [i for i, f in enumerate(self.folders) if f.failure is None]
        finals = dict(zip(finished, eval_fn([self._policy(i) for i in finished]), strict=True)) \
            if eval_fn is not None and finished else {}
        outcomes = []
        for i, folder in enumerate(self.folders):
            if folder.failure is not None:
                outcomes.append(folder.failure)
                continue
            arrays = algo.policy_arrays(seed_slice(self.state, i))
            scored = (lambda _policy, i=i: finals[i]) if i in finals else None
            outcomes.append(export_run(folder.run_dir, folder.cfg, algo.actor_spec, arrays,
                                       folder.log, self.start, folder.wall_before, session_s,
                                       self.compile_s, scored, respawned=folder.respawned))
        return outcomes


def train_seeds(env: "TrainingEnv", cfgs: list[TrainConfig], run_dirs: list[Path],
                resume: bool = False, progress: bool = True,
                eval_fn: Callable[[list], list[dict]] | None = None,
                eval_every: int = 0) -> list:
    """Train one config at several seeds as one program, seed i into run_dirs[i].

    Args:
      cfgs: one TrainConfig per seed, equal but for `seed` (ValueError otherwise).
      run_dirs: one output folder per seed (each gets what `multilift.train.runner.train`
        writes). With resume, all continue from their newest checkpoint, which must be of the
        same iteration for all (or none has one).
      eval_fn, eval_every, progress: as in `multilift.train.runner.train`, but eval_fn
        scores a list of policies (the seeds') and returns a metrics dict per policy.

    Returns:
      Per seed, its summary dict, or the `TrainingDiverged` that stopped it (its checkpoints
      end at its last finite state and it has no summary); the other seeds are unaffected.
    """
    runner = SeedsRunner(env, cfgs, run_dirs, resume)
    session_s = runner.learn(progress, eval_fn, eval_every)
    return runner.export(session_s, eval_fn)

