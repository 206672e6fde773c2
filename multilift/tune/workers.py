"""Several workers on one study: each trial's sampler seeded by its trial number, the study's
first points enqueued by one worker only. No Hydra, no JAX.

Trial numbers are handed out by the storage (unique across workers), so seeding the sampler
with `seed + trial.number` gives two workers that start at the same moment different draws,
and a resumed study new ones; the enqueued points go in once because only the worker that
creates the study's enqueue token (a study name, unique in the storage) adds them.
"""

from collections.abc import Callable

import optuna
from optuna.samplers import BaseSampler
from optuna.study import StudyDirection

ENQUEUE_TOKEN = "{study}:enqueued"  # an empty study whose creation lets one worker enqueue


class TrialSeededSampler(BaseSampler):
    """Delegates each trial to a fresh `make(seed + trial.number)` sampler."""

    def __init__(self, make: Callable[[int], BaseSampler], seed: int):
        self._make, self._seed = make, int(seed)
        self._number: int | None = None
        self._inner: BaseSampler | None = None

    def _for(self, trial) -> BaseSampler:
        if trial.number != self._number:
            self._number, self._inner = trial.number, self._make(self._seed + trial.number)
        return self._inner

    def infer_relative_search_space(self, study, trial):
        return self._for(trial).infer_relative_search_space(study, trial)

    def sample_relative(self, study, trial, search_space):
        return self._for(trial).sample_relative(study, trial, search_space)

    def sample_independent(self, study, trial, param_name, param_distribution):
        return self._for(trial).sample_independent(study, trial, param_name, param_distribution)

    def before_trial(self, study, trial) -> None:
        self._for(trial).before_trial(study, trial)

    def after_trial(self, study, trial, state, values) -> None:
        self._for(trial).after_trial(study, trial, state, values)


def enqueue_once(study: optuna.Study, storage: optuna.storages.BaseStorage,
                 points: list[dict]) -> bool:
    """Enqueue points into a study without trials, unless another worker did; True if here."""
    if not points or study.trials:
        return False
    try:
        storage.create_new_study([StudyDirection.MINIMIZE],
                                 study_name=ENQUEUE_TOKEN.format(study=study.study_name))
    except optuna.exceptions.DuplicatedStudyError:
        return False
    for point in points:
        study.enqueue_trial(point)
    return True
