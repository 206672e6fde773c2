"""The job side of a tuning trial: pruning reports during training, the objective's metrics.

A job launched by multilift's Optuna sweeper finds its trial from Hydra's job config (the
sweeper settings and `hydra.job.num` = trial number), so it works in-process and in launchers
that run jobs elsewhere (they reach the study through its storage URL). Each finished trial
writes `compilation.json` into its run folder: its XLA programs and which of them came from the
study's persistent compilation cache (in a reward-weight study every program of every trial
after the first: the weights are data of the programs, not constants).
"""

import math
from pathlib import Path

import optuna
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from hydra.utils import instantiate
from omegaconf import OmegaConf

from multilift.console import say
from multilift.pipeline.compiles import compile_log, enable_compilation_cache, record_compiles
from multilift.pipeline.evaluation import evaluate_run
from multilift.train.logger import ITERATION
from multilift.tune import SWEEPER_TARGET
from multilift.tune.objective import Objective
from multilift.tune.study import open_storage, storage_url


class TuningTrial:
    """One running Optuna trial as seen from its Hydra job."""

    def __init__(self, sweeper: dict, study_dir: Path, number: int):
        self.objective = Objective(**sweeper["objective"])
        self.number = number
        self.pruning = sweeper["pruning"]
        if sweeper.get("compilation_cache"):
            enable_compilation_cache(sweeper["compilation_cache"])
        self._compiles = compile_log()
        self._first_compile = len(self._compiles.compiles)
        self._trial = None
        if sweeper.get("pruner") is not None:
            storage = open_storage(storage_url(sweeper["storage"], study_dir))
            study = optuna.load_study(study_name=sweeper["study_name"], storage=storage,
                                      pruner=instantiate(sweeper["pruner"]))
            study_id = storage.get_study_id_from_name(sweeper["study_name"])
            trial_id = storage.get_trial_id_from_study_id_trial_number(study_id, number)
            self._trial = optuna.trial.Trial(study, trial_id)
            self._sign = 1.0 if self.pruning["direction"] == study.direction.name.lower() else -1.0

    def report(self, row: dict) -> None:
        """Report the pruning metric of a logged training row; raise TrialPruned if told to."""
        value = row.get(self.pruning["metric"]) if self._trial is not None else None
        if value is None or not math.isfinite(value):
            return
        step = int(row[ITERATION])
        self._trial.report(self._sign * value, step)
        if self._trial.should_prune():
            raise optuna.TrialPruned(f"trial {self.number} pruned at iteration {step}: "
                                     f"{self.pruning['metric']}={value:.4g}")

    def metrics(self, run_dir: Path, summary: dict) -> dict:
        """The objective's metrics: the run's summary, or the evaluation of its scenario.

        Also writes the trial's compilation.json (record_compiles)."""
        o = self.objective
        if o.scenario is not None:  # a bad key raises ValueError: the trial fails, not the study
            # Metrics and plots only: MCAP logs and the video cost time in every trial.
            summary = evaluate_run(run_dir, o.scenario, o.eval, repetitions=o.repetitions,
                                   seed=o.seed, mcap=False, video=False)
        self.record_compiles(run_dir)
        return summary

    def record_compiles(self, run_dir: Path) -> None:
        """Write the trial's compiles so far to run_dir/compilation.json and print a line."""
        record = record_compiles([run_dir], self._compiles.compiles[self._first_compile:])
        compiled = record["compiled"]
        shown = ", ".join(compiled) if len(compiled) <= 4 else f"{len(compiled)} programs"
        say(f"[multilift] trial {self.number}: {record['cache_hits']} of {record['programs']} "
            f"XLA programs from the persistent compilation cache; compiled afresh in "
            f"{record['compile_s']:.1f} s: {shown or 'none'}")


def tuning_trial() -> TuningTrial | None:
    """The trial this Hydra job runs for, or None outside a multilift Optuna sweep."""
    hydra = HydraConfig.get()
    if hydra.mode != RunMode.MULTIRUN or hydra.sweeper.get("_target_") != SWEEPER_TARGET:
        return None
    sweeper = OmegaConf.to_container(hydra.sweeper, resolve=True)
    return TuningTrial(sweeper, Path(hydra.sweep.dir), int(hydra.job.num))
