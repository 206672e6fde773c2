"""Search spaces: config key -> Optuna distribution, sampled into Hydra override strings.

A space is a mapping from a config key (as on the command line, e.g. `reward.pos_scale`) to
one of
  {low: 0.5, high: 3.0}                    float, uniform
  {low: 1e-5, high: 1e-3, log: true}       float, log-uniform
  {low: 2, high: 8, type: int}             integer (optionally `step`, `log`)
  {choices: [2, 4, 8]}                     categorical
No Hydra, no JAX: plain dicts in, Optuna distributions and strings out.
"""

import math

import optuna
from optuna.distributions import (
    BaseDistribution,
    CategoricalDistribution,
    FloatDistribution,
    IntDistribution,
)

from multilift.config_types import check_keys

TYPES = ("float", "int", "categorical")
_KEYS = {"type", "low", "high", "log", "step", "choices"}


def _number(key: str, spec: dict, name: str) -> float:
    value = spec.get(name)
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ValueError(f"search space {key}.{name}={value!r} must be a finite number")
    return value


def distribution(key: str, spec: dict) -> BaseDistribution:
    """The Optuna distribution of one search-space entry (ValueError names the bad key)."""
    if not isinstance(spec, dict):
        raise ValueError(f"search space {key}={spec!r} must be a mapping with low/high or choices")
    check_keys(f"search space {key}", spec, _KEYS)
    kind = spec.get("type", "categorical" if "choices" in spec else "float")
    if kind not in TYPES:
        raise ValueError(f"search space {key}.type={kind!r} is not one of {list(TYPES)}")
    if kind == "categorical":
        choices = spec.get("choices")
        if not isinstance(choices, list | tuple) or not choices:
            raise ValueError(f"search space {key}.choices={choices!r} must be a non-empty list")
        return CategoricalDistribution(list(choices))
    low, high = _number(key, spec, "low"), _number(key, spec, "high")
    if not low <= high:
        raise ValueError(f"search space {key}: low={low} must be <= high={high}")
    log = bool(spec.get("log", False))
    if log and low <= 0:
        raise ValueError(f"search space {key}: log=true needs low > 0 (got {low})")
    step = spec.get("step")
    if step is not None and log:
        raise ValueError(f"search space {key}: step and log=true cannot be combined")
    try:
        if kind == "int":
            return IntDistribution(int(low), int(high), log=log, step=int(step or 1))
        return FloatDistribution(float(low), float(high), log=log, step=step)
    except ValueError as err:  # optuna's own checks (e.g. int bounds, step sizes)
        raise ValueError(f"search space {key}: {err}") from None


def _suggest(trial: optuna.Trial, key: str, d: BaseDistribution):
    if isinstance(d, CategoricalDistribution):
        return trial.suggest_categorical(key, d.choices)
    if isinstance(d, IntDistribution):
        return trial.suggest_int(key, d.low, d.high, step=d.step, log=d.log)
    return trial.suggest_float(key, d.low, d.high, step=d.step, log=d.log)


class SearchSpace:
    """Named distributions, sampled per trial into `key=value` override strings."""

    def __init__(self, params: dict[str, dict]):
        if not params:
            raise ValueError("the search space (hydra.sweeper.params) is empty")
        self.distributions = {key: distribution(key, spec) for key, spec in params.items()}

    def suggest(self, trial: optuna.Trial) -> dict:
        """Sample every parameter on `trial`: {key: value}."""
        return {key: _suggest(trial, key, dist) for key, dist in self.distributions.items()}

    def first(self) -> dict:
        """One valid point (the low end / first choice), to check the space composes."""
        return {key: d.choices[0] if isinstance(d, CategoricalDistribution) else d.low
                for key, d in self.distributions.items()}

    @staticmethod
    def overrides(values: dict) -> list[str]:
        """Hydra override strings `key=value`; floats keep every digit (repr)."""
        return [f"{key}={value!r}" if isinstance(value, float) else f"{key}={value}"
                for key, value in values.items()]
