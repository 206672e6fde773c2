"""An Optuna (current major) sweeper for Hydra's `-m`: one trial = one launched Hydra job.

Each trial samples the search space into override strings, launches one job through the
configured launcher (in-process by default, submitit on a cluster) with `hydra.job.num` equal
to the trial number, and turns the metrics the job returns into objective values. Optuna's
`study.optimize` does the bookkeeping: an exception or a non-finite objective marks the trial
FAILED and the study goes on, `optuna.TrialPruned` marks it PRUNED, the heartbeat fails trials
whose process died. `n_trials` counts every trial of the study, so rerunning the same command
continues an interrupted study up to it.
"""

import logging
from pathlib import Path

import optuna
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.core.plugins import Plugins
from hydra.plugins.sweeper import Sweeper
from hydra.types import HydraContext, TaskFunction
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from multilift.config_types import check_keys
from multilift.pipeline.layout import CONF_DIR
from multilift.tune.objective import Objective
from multilift.tune.secrets import mask, mask_files
from multilift.tune.space import SearchSpace
from multilift.tune.study import open_storage, open_study, storage_url, write_study_file
from multilift.tune.workers import TrialSeededSampler, enqueue_once

log = logging.getLogger(__name__)


def _plain(node) -> dict | None:
    return OmegaConf.to_container(node, resolve=True) if node is not None else None


def _check_evaluation(objective: Objective) -> None:
    """The objective's scenario and preset must exist (conf/scenario/, conf/eval/)."""
    if objective.scenario is None:
        return
    for group, name in (("scenario", objective.scenario), ("eval", objective.eval)):
        options = sorted(p.stem for p in (Path(CONF_DIR) / group).glob("*.yaml"))
        if name not in options:
            raise ValueError(f"hydra.sweeper.objective.{group}={name!r} is not one of {options}")


class OptunaSweeper(Sweeper):
    """Hydra sweeper that runs an Optuna study (config: conf/hydra/sweeper/optuna.yaml)."""

    def __init__(self, study_name: str, storage: str | None, n_trials: int,
                 timeout_s: float | None, heartbeat_s: int | None, sampler, pruner,
                 pruning: DictConfig, objective: DictConfig, params: DictConfig,
                 enqueue: list | None = None, compilation_cache: str | None = None):
        super().__init__()
        if int(n_trials) < 1:
            raise ValueError(f"hydra.sweeper.n_trials={n_trials} must be >= 1")
        self.study_name, self.storage, self.n_trials = study_name, storage, int(n_trials)
        self.timeout_s, self.heartbeat_s = timeout_s, heartbeat_s
        self.sampler_cfg, self.pruner_cfg = sampler, pruner
        self.space = SearchSpace(_plain(params))
        self.objective = Objective(**_plain(objective))
        _check_evaluation(self.objective)
        if pruner is not None and len(self.objective.directions) > 1:
            raise ValueError("hydra.sweeper.pruner needs a single objective (Optuna cannot prune "
                             "multi-objective studies): set objective.weights or pruner=null")
        self.pruning = _plain(pruning)  # pruning and compilation_cache act in the jobs (trial.py)
        self.enqueue = OmegaConf.to_container(enqueue, resolve=True) if enqueue else []
        for point in self.enqueue:
            check_keys("hydra.sweeper.enqueue", point, self.space.distributions)
        self.compilation_cache = compilation_cache
        self.arguments: list[str] = []

    def setup(self, *, hydra_context: HydraContext, task_function: TaskFunction,
              config: DictConfig) -> None:
        """Keep the context and build the launcher (Hydra's Sweeper interface)."""
        self.hydra_context, self.config = hydra_context, config
        self.launcher = Plugins.instance().instantiate_launcher(
            hydra_context=hydra_context, task_function=task_function, config=config)

    def _fixed_arguments(self, arguments: list[str]) -> list[str]:
        parser = OverridesParser.create(config_loader=self.hydra_context.config_loader)
        sweeps = [o.input_line for o in parser.parse_overrides(arguments)
                  if o.is_sweep_override()]
        if sweeps:
            raise ValueError(f"the Optuna sweeper samples hydra.sweeper.params; command-line "
                             f"sweeps are not supported: {sweeps}")
        return list(arguments)

    def _sampler(self):
        if self.sampler_cfg is None:
            return None
        cfg = _plain(self.sampler_cfg)
        if cfg.get("seed") is None:
            return instantiate(cfg)
        # Seeded by trial number: concurrent workers and a resumed study draw new points.
        return TrialSeededSampler(lambda seed: instantiate({**cfg, "seed": seed}), cfg["seed"])

    def sweep(self, arguments: list[str]) -> optuna.Study:
        """Run (or continue) the study until it holds n_trials trials; returns the study."""
        self.arguments = self._fixed_arguments(arguments)
        study_dir = Path(self.config.hydra.sweep.dir)
        study_dir.mkdir(parents=True, exist_ok=True)
        (study_dir / "multirun.yaml").write_text(mask(OmegaConf.to_yaml(self.config)))
        # Fail before the first trial if a sampled key does not exist in the config.
        self.validate_batch_is_legal([[*self.arguments,
                                       *SearchSpace.overrides(self.space.first())]])
        url = storage_url(self.storage, study_dir)
        storage = open_storage(url, self.heartbeat_s)
        pruner = instantiate(self.pruner_cfg) if self.pruner_cfg is not None else None
        study = open_study(self.study_name, storage, self.objective.directions, pruner=pruner)
        study.sampler = self._sampler() or study.sampler
        remaining = self.n_trials - len(study.trials)
        enqueue_once(study, storage, self.enqueue)  # e.g. the paper's values: trial 0
        write_study_file(study_dir, self.study_name, self.storage, self.objective.names,
                         self.objective.directions, self.arguments)
        log.info(f"Optuna study {self.study_name!r} at {mask(url)}: "
                 f"{self.n_trials - remaining} trial(s) so far, {max(remaining, 0)} to go "
                 f"(n_trials={self.n_trials})")
        if remaining > 0:
            counted = optuna.study.MaxTrialsCallback(self.n_trials, states=None)
            study.optimize(self._trial, n_trials=remaining, timeout=self.timeout_s,
                           catch=(Exception,), callbacks=[counted])
        return study

    def _trial(self, trial: optuna.Trial) -> list[float]:
        """Launch one job with the sampled values; its returned metrics -> objective values."""
        values = self.space.suggest(trial)
        overrides = [*self.arguments, *SearchSpace.overrides(values)]
        trial.set_user_attr("overrides", overrides)
        [job] = self.launcher.launch([overrides], initial_job_idx=trial.number)
        run_dir = Path(job.hydra_cfg.hydra.runtime.output_dir)
        trial.set_user_attr("run_dir", str(run_dir))
        if job.hydra_cfg.hydra.output_subdir is not None:  # Hydra's records of the job
            mask_files(run_dir / job.hydra_cfg.hydra.output_subdir)
        try:
            metrics = job.return_value  # re-raises the job's exception (diverged, pruned, ...)
            trial.set_user_attr("metrics", {k: float(v) for k, v in metrics.items()
                                            if isinstance(v, int | float)})
            return self.objective.values(metrics)
        except optuna.TrialPruned:
            raise
        except Exception as err:
            trial.set_user_attr("error", f"{type(err).__name__}: {err}")
            raise
