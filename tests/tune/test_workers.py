"""Two workers starting one study at the same moment: distinct draws, the paper point once."""

import optuna
from hydra.utils import instantiate
from optuna.study import StudyDirection

from multilift.tune.study import open_storage, open_study, storage_url
from multilift.tune.workers import ENQUEUE_TOKEN, TrialSeededSampler, enqueue_once

TPE = {"_target_": "optuna.samplers.TPESampler", "seed": 0, "multivariate": True}
PAPER = {"x": 1.0, "y": 2.0}


def _worker(url: str) -> tuple[optuna.Study, optuna.storages.BaseStorage]:
    """A worker's view of the study, as the sweeper opens it (both see no trial yet)."""
    storage = open_storage(url)
    study = open_study("s", storage, ["minimize"])
    study.sampler = TrialSeededSampler(lambda seed: instantiate({**TPE, "seed": seed}), 0)
    return study, storage


def _ask(study: optuna.Study) -> dict:
    trial = study.ask()
    params = {"x": trial.suggest_float("x", 0.0, 10.0), "y": trial.suggest_float("y", 0.0, 10.0)}
    study.tell(trial, params["x"] + params["y"])
    return params


def test_concurrent_workers_draw_distinct_points(tmp_path):
    url = storage_url(None, tmp_path)
    (a, _), (b, _) = _worker(url), _worker(url)  # the same seed, the same empty study
    drawn = [_ask(a), _ask(b), _ask(a), _ask(b)]
    assert len({tuple(p.values()) for p in drawn}) == 4
    # Seeded by trial number: the same trial draws the same point in a fresh study.
    (tmp_path / "again").mkdir()
    (c, _) = _worker(storage_url(None, tmp_path / "again"))
    assert _ask(c) == drawn[0]


def test_the_paper_point_is_enqueued_once(tmp_path):
    url = storage_url(None, tmp_path)
    (a, storage_a), (b, storage_b) = _worker(url), _worker(url)
    assert enqueue_once(a, storage_a, [PAPER]) is True
    assert enqueue_once(b, storage_b, [PAPER]) is False  # sees a's trial
    # A worker whose check ran before a's enqueue landed still loses the token.
    other = open_study("t", storage_b, ["minimize"])
    storage_a.create_new_study([StudyDirection.MINIMIZE], ENQUEUE_TOKEN.format(study="t"))
    assert enqueue_once(other, storage_b, [PAPER]) is False and not other.trials
    assert [t.system_attrs["fixed_params"] for t in b.trials] == [PAPER]
