"""What a tuning study optimises: metric names and directions, or one weighted score.

A trial's metrics come either from the run's held-out goal evaluation (`summary.json`,
`scenario: null`) or from the evaluation harness on a named scenario and perturbation preset
(`multilift.eval`, e.g. `scenario: random_goals`, `eval: gazebo_like`). Config (in
`hydra.sweeper.objective`):

  metrics: {eval/pos_rmse_m: minimize, eval/att_rmse_deg: minimize}   # each one objective
  weights: null   # or {metric: weight}: one objective, sum(weight * metric) minimised,
                  #    with the maximised metrics entering negated

An RMSE is over the whole scenario, so only survivors have one: a trial whose repetitions all
crashed reports none, and takes `no_survivors` (the largest error a flight can have) for it, so
that the sampler learns the region is bad instead of losing the trial.
No Hydra, no JAX.
"""

import dataclasses
import math

from multilift.eval import metrics as m

DIRECTIONS = ("minimize", "maximize")
SCORE = "score"  # the name of a weighted objective
# The trainer's last metrics row is part of the held-out summary (multilift.train.logger names).
TRAINING_PREFIXES = ("episode/", "rollout/", "charts/", "reward/", "termination/", "losses/")


def evaluation_metrics() -> list[str]:
    """Evaluation metric names (multilift.eval.metrics) and their `_std` over repetitions."""
    base = sorted(v for v in vars(m).values() if isinstance(v, str) and v.startswith("eval/"))
    return base + [f"{n}_std" for n in base]


def _check_metric(name: str) -> None:
    if name not in evaluation_metrics() and not name.startswith(TRAINING_PREFIXES):
        raise ValueError(f"objective metric {name!r} is unknown; allowed: "
                         f"{evaluation_metrics()} or a training column "
                         f"({', '.join(p + '*' for p in TRAINING_PREFIXES)})")


@dataclasses.dataclass(frozen=True)
class Objective:
    """Objective names, directions and values of a trial's metrics dict."""

    metrics: dict[str, str]
    weights: dict[str, float] | None = None
    scenario: str | None = None  # None: the run's held-out goal evaluation
    eval: str = "gazebo_like"  # perturbation preset (conf/eval/) of the scenario evaluation
    repetitions: int = 8
    seed: int = 0
    # What a survivors-only metric counts when every repetition crashed: the worst flight, the
    # position error at the training bounds (5 m) and the largest attitude error (180 deg).
    no_survivors: dict[str, float] = dataclasses.field(
        default_factory=lambda: {m.POS_RMSE: 5.0, m.ATT_RMSE: 180.0})

    def __post_init__(self):
        if not self.metrics:
            raise ValueError("objective.metrics is empty; give {metric: minimize|maximize}")
        for name, direction in self.metrics.items():
            _check_metric(name)
            if direction not in DIRECTIONS:
                raise ValueError(f"objective.metrics.{name}={direction!r} is not one of "
                                 f"{list(DIRECTIONS)}")
        if self.weights is not None:
            missing = sorted(set(self.weights) ^ set(self.metrics))
            if missing:
                raise ValueError(f"objective.weights and objective.metrics must name the same "
                                 f"metrics; not in both: {missing}")
        for name, value in self.no_survivors.items():
            _check_metric(name)
            if isinstance(value, bool) or not isinstance(value, int | float) \
                    or not math.isfinite(value):
                raise ValueError(f"objective.no_survivors.{name}={value!r} must be a finite "
                                 "number")
        if int(self.repetitions) < 1:
            raise ValueError(f"objective.repetitions={self.repetitions} must be >= 1")

    @property
    def names(self) -> list[str]:
        """One name per study objective."""
        return [SCORE] if self.weights is not None else list(self.metrics)

    @property
    def directions(self) -> list[str]:
        """One direction per study objective (a weighted score is minimised)."""
        return ["minimize"] if self.weights is not None else list(self.metrics.values())

    def values(self, metrics: dict) -> list[float]:
        """Objective values of one trial; ValueError if a metric is missing or not finite."""
        missing = sorted(set(self.metrics) - set(metrics))
        if missing:
            raise ValueError(f"the trial reported no {missing}; it has {sorted(metrics)}")
        values = {name: self._value(name, metrics) for name in self.metrics}
        if self.weights is None:
            return list(values.values())
        sign = {"minimize": 1.0, "maximize": -1.0}
        return [sum(float(w) * sign[self.metrics[n]] * values[n]
                    for n, w in self.weights.items())]

    def _value(self, name: str, metrics: dict) -> float:
        value = float(metrics[name])
        if math.isnan(value) and name in self.no_survivors \
                and float(metrics.get(m.CRASHED, math.nan)) == 1.0:
            return float(self.no_survivors[name])
        if not math.isfinite(value):
            raise ValueError(f"objective metric {name}={metrics[name]} is not finite")
        return value
