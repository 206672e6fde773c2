"""Search spaces: distributions from config, sampled values as Hydra overrides, named errors."""

import optuna
import pytest
from hydra.core.override_parser.overrides_parser import OverridesParser

from multilift.tune.space import SearchSpace

SPACE = {
    "reward.pos_scale": {"low": 0.5, "high": 4.5, "log": True},
    "train.clip_ratio": {"low": 0.05, "high": 0.3},
    "train.epochs": {"low": 2, "high": 8, "type": "int"},
    "train.activation": {"choices": ["elu", "tanh"]},
}


def test_samples_stay_in_range_and_parse_back_as_overrides():
    space = SearchSpace(SPACE)
    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=0))
    parser = OverridesParser.create()
    for _ in range(20):
        values = space.suggest(study.ask())
        assert 0.5 <= values["reward.pos_scale"] <= 4.5
        assert 0.05 <= values["train.clip_ratio"] <= 0.3
        assert isinstance(values["train.epochs"], int) and 2 <= values["train.epochs"] <= 8
        assert values["train.activation"] in ("elu", "tanh")
        parsed = {o.key_or_group: o.value() for o in
                  parser.parse_overrides(SearchSpace.overrides(values))}
        assert parsed == values  # floats survive the round trip digit for digit


def test_log_scale_samples_spread_over_decades():
    space = SearchSpace({"train.lr_actor": {"low": 1e-5, "high": 1e-3, "log": True}})
    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=1))
    lrs = [space.suggest(study.ask())["train.lr_actor"] for _ in range(200)]
    assert sum(lr < 1e-4 for lr in lrs) > 60  # uniform on [1e-5, 1e-3] would give ~18


@pytest.mark.parametrize("spec,message", [
    ({"low": 1.0}, "reward.pos_scale.high=None must be a finite number"),
    ({"low": 2.0, "high": 1.0}, "low=2.0 must be <= high=1.0"),
    ({"low": 0.0, "high": 1.0, "log": True}, "log=true needs low > 0"),
    ({"low": 0.1, "high": 1.0, "type": "double"}, "reward.pos_scale.type='double'"),
    ({"choices": []}, "reward.pos_scale.choices=[] must be a non-empty list"),
    ({"low": 0.1, "high": 1.0, "scale": 2}, "pos_scale key(s) ['scale']; allowed"),
    (1.5, "must be a mapping"),
])
def test_bad_entries_name_the_key(spec, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")
                       .replace("[", r"\[").replace("]", r"\]")):
        SearchSpace({"reward.pos_scale": spec})


def test_empty_space_is_refused():
    with pytest.raises(ValueError, match="hydra.sweeper.params"):
        SearchSpace({})
