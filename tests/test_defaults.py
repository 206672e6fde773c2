"""One default per key: a YAML file sets only values that differ from the code's default.

The rule. Every option of every config group (and the primary configs `config.yaml` and
`evaluate.yaml`) is composed with Hydra. Each key that the file itself sets (its own lines, not
what its `defaults` list pulls in) is looked up, composed and resolved, against the default the
code defines for it:
- a run's keys: `team` TeamConfig, `train` TrainConfig, `reward` / `termination` / `sampling`
  their dataclasses, `action_space.scales` the adapter's fields, `episode_s` EnvConfig, `seed`
  TrainConfig, `ablation` AblationConfig;
- an evaluation's keys: `eval` Perturbations (and EVAL_TERMINATIONS), `controller` its gains
  dataclass, `scenario` Scenario;
- `train.gpu_overrides.<key>` against the preset's own `train.<key>`.
A value equal to that default defines it a second time and fails: delete it from the YAML (the
schema that the file's `defaults` list names already holds it). Keys no dataclass types (`name`
picking a variant, `evaluation.*`, `scenario.team` — changes to the run's own team — and
`hydra.*`, Hydra's and its plugins' settings) have their one definition in the YAML.
"""

import dataclasses
import json
import shutil
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from multilift.ablation.config import AblationConfig
from multilift.baselines.config import GeometricGains, NmpcConfig
from multilift.control.adapters import default_scales
from multilift.envs import config as env
from multilift.eval.harness import Scenario
from multilift.run import CONF_DIR
from multilift.sim.team import TeamConfig
from multilift.train.config import TrainConfig

CONF = Path(CONF_DIR)
EVALUATE_GROUPS = ("controller", "eval", "scenario")  # conf/evaluate.yaml's; the rest: a run's
NOT_TYPED = ("hydra",)  # Hydra's and the sweeper plugin's own settings


def _plain(value):
    """JSON-like: tuples as lists, so YAML and dataclass values compare."""
    return json.loads(json.dumps(value))


def _fields(cls) -> dict:
    """{field: default} of a dataclass (fields without a default left out)."""
    out = {}
    for f in dataclasses.fields(cls):
        if f.default_factory is not dataclasses.MISSING:
            out[f.name] = f.default_factory()
        elif f.default is not dataclasses.MISSING:
            out[f.name] = f.default
    return _plain(out)


def _code_defaults(cfg) -> dict:
    """The code's default of every typed key of a composed run or evaluation config."""
    if "controller" in cfg:
        gains = {"geometric": GeometricGains, "nmpc": NmpcConfig}.get(cfg.controller.name)
        return {"eval": {**_fields(env.Perturbations), "terminations": env.EVAL_TERMINATIONS},
                "controller": _fields(gains) if gains else {}, "scenario": _fields(Scenario)}
    return {"team": _fields(TeamConfig), "train": {**_fields(TrainConfig), "gpu_overrides": {}},
            "reward": _fields(env.RewardWeights), "termination": _fields(env.TerminationLimits),
            "sampling": _fields(env.SamplingRanges), "ablation": _fields(AblationConfig),
            "action_space": {"scales": default_scales(cfg.action_space.name)},
            "episode_s": env.EnvConfig.episode_s, "seed": TrainConfig.seed}


def _leaves(node, path=()):
    """(dotted path, value) of every leaf of a plain YAML mapping (an empty mapping is one)."""
    if isinstance(node, dict) and node:
        for key, value in node.items():
            yield from _leaves(value, (*path, str(key)))
    else:
        yield ".".join(path), node


def _lookup(tree: dict, path: str):
    """The value at `path` of a nested dict, or KeyError."""
    for key in path.split("."):
        if not isinstance(tree, dict):
            raise KeyError(path)
        tree = tree[key]
    return tree


def _files():
    """(YAML file, config name, overrides, key prefix) of every config file but Hydra's own."""
    yield CONF / "config.yaml", "config", [], ""
    yield CONF / "evaluate.yaml", "evaluate", ["run=x"], ""
    defaults = OmegaConf.to_container(OmegaConf.load(CONF / "config.yaml").defaults)
    primary = {next(iter(d)) for d in defaults if isinstance(d, dict)}
    for path in sorted(CONF.glob("*/*.yaml")):
        group, option = path.parent.name, path.stem
        if group in NOT_TYPED:
            continue
        name, extra = ("evaluate", ["run=x"]) if group in EVALUATE_GROUPS else ("config", [])
        add = "" if group in primary or name == "evaluate" else "+"
        glob = path.read_text().startswith("# @package _global_")
        yield path, name, [f"{add}{group}={option}", *extra], "" if glob else f"{group}."


def repeated_defaults(path: Path, config_name: str, overrides: list[str], prefix: str,
                      conf: Path = CONF) -> list:
    """The keys `path` sets to the code's default: [(key, value)]."""
    with initialize_config_dir(config_dir=str(conf), version_base="1.3"):
        cfg = compose(config_name=config_name, overrides=overrides)
    defaults = _code_defaults(cfg)
    own = OmegaConf.to_container(OmegaConf.load(path))
    own.pop("defaults", None)
    repeated = []
    for key, _ in _leaves(own):
        key = prefix + key
        if key.split(".")[0] in NOT_TYPED:
            continue
        value = _plain(OmegaConf.to_container(OmegaConf.create(
            {"v": OmegaConf.select(cfg, key)}), resolve=True)["v"])
        gpu = key.removeprefix("train.gpu_overrides.")
        try:
            default = OmegaConf.select(cfg, f"train.{gpu}") if gpu != key else _lookup(defaults,
                                                                                        key)
        except KeyError:
            continue  # no dataclass types this key: the YAML is its one definition
        if value == _plain(default if not OmegaConf.is_config(default)
                           else OmegaConf.to_container(default)):
            repeated.append((key, value))
    return repeated


@pytest.mark.parametrize("path,config_name,overrides,prefix",
                         [pytest.param(*f, id=str(f[0].relative_to(CONF))) for f in _files()])
def test_a_yaml_file_sets_no_default_of_the_code(path, config_name, overrides, prefix):
    assert repeated_defaults(path, config_name, overrides, prefix) == [], (
        f"{path.relative_to(CONF)} repeats the code's default of these keys (delete them there)")


def test_a_repeated_default_is_found(tmp_path):
    """The check itself: a preset that repeats TrainConfig's lr_critic, and its own num_envs in
    gpu_overrides, is caught; values that differ are not."""
    conf = tmp_path / "conf"
    shutil.copytree(CONF, conf)
    (conf / "train" / "check.yaml").write_text(
        "defaults:\n  - /schema_train@_here_\n  - _self_\n\n"
        "lr_critic: 1.0e-4\nnum_envs: 128\nepochs: 4\ngpu_overrides: {num_envs: 128, epochs: 5}\n")
    found = repeated_defaults(conf / "train" / "check.yaml", "config", ["train=check"], "train.",
                              conf)
    assert found == [("train.lr_critic", 1.0e-4), ("train.gpu_overrides.num_envs", 128)]
