"""The ablation configs compose, sweep only existing options, and keep the budget in one key."""

from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from hydra.utils import get_class
from omegaconf import OmegaConf

from multilift.ablation import cell  # noqa: F401  (registers schema_ablation in Hydra)
from multilift.ablation.config import AblationConfig, ablation_config
from multilift.pipeline.config import configure
from multilift.pipeline.layout import CONF_DIR
from multilift.report.ablation import REPORTS
from multilift.tune import register_sweeper_plugin

ABLATIONS = sorted(p.stem for p in (Path(CONF_DIR) / "ablation").glob("*.yaml"))
SHRINK = ["train=tiny", "evaluation.episodes=1"]


def compose_config(overrides, hydra_config=False):
    """The config `python -m multilift.run` composes (its Optuna sweeper plugin registered)."""
    register_sweeper_plugin()
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        return compose(config_name="config", overrides=overrides,
                       return_hydra_config=hydra_config)


def swept(name: str, *overrides: str) -> tuple[str, list[str]]:
    """(axis, cell values) of an ablation's sweep, composed with the given overrides."""
    cfg = compose_config([f"+ablation={name}", *overrides], hydra_config=True)
    params = cfg.hydra.sweeper.params
    (axis,) = [k for k in params if k != "seed"]
    return axis, params[axis].split(",")


def test_the_five_ablations_sweep_the_paper_axes():
    assert ABLATIONS == ["action_space", "critic", "history", "observation", "team_size"]
    assert swept("action_space") == ("action_space", ["accbr", "ctbr", "acc", "vel"])
    assert swept("observation") == ("observation", ["full", "augmented", "partial"])
    assert swept("critic") == ("critic", ["centralized", "local"])
    assert swept("history") == ("history", ["1", "2", "3", "5", "10"])
    assert swept("team_size") == ("team", ["n3", "n4", "n5", "n6"])


@pytest.mark.parametrize("name", ABLATIONS)
def test_every_cell_composes_validates_and_names_itself(name, tmp_path):
    axis, values = swept(name)
    cells = []
    for v in values:
        cfg = compose_config([f"+ablation={name}", f"{axis}={v}", *SHRINK])
        spec = ablation_config(OmegaConf.to_container(cfg.ablation, resolve=True), CONF_DIR)
        cells.append(spec.cell)
        assert spec.name == name and spec.seeds == 3 and spec.eval == "gazebo_like"
        _, _, env_cfg, _ = configure(cfg, tmp_path)
        named = {"action_space": env_cfg.action_space, "observation": env_cfg.observation,
                 "critic": env_cfg.critic, "history": str(env_cfg.history),
                 "team_size": f"n{env_cfg.team.num_mavs}"}[name]
        assert named == v and spec.cell in (v, v.lstrip("n"))
    assert tuple(cells) == REPORTS[name].order  # the report lists every cell of the sweep
    hydra = compose_config([f"+ablation={name}"], hydra_config=True).hydra
    # Seeds are not swept: each job trains ablation.seeds seeds as one program.
    assert hydra.mode.name == "MULTIRUN" and "seed" not in hydra.sweeper.params
    assert hydra.sweep.dir == f"multirun/ablations/{name}"  # fixed: a rerun continues it


def test_budget_is_one_key_and_defaults_to_the_paper():
    cfg = compose_config(["+ablation=critic"])
    assert cfg.train.total_env_steps == 1_000_000_000 and cfg.train.num_envs == 4096
    small = compose_config(["+ablation=critic", "ablation.budget_env_steps=1234", "train=tiny"])
    assert small.train.total_env_steps == 1234 and small.train.num_envs == 4
    seeds = compose_config(["+ablation=critic", "ablation.seeds=2"], hydra_config=True)
    assert seeds.ablation.seeds == 2 and "seed" not in seeds.hydra.sweeper.params
    excluded = seeds.hydra.job.config.override_dirname.exclude_keys
    assert {"seed", "ablation", "ablation.seeds", "ablation.budget_env_steps",
            "train.checkpoint_every"} <= set(excluded)


def test_train_presets_and_sweep_switches_name_no_cell():
    cfg = compose_config(["+ablation=critic", "critic=local", "train=tiny", "ablation.video=false",
                          "ablation.compilation_cache=false", "train.num_envs=8"],
                         hydra_config=True)
    assert cfg.hydra.job.override_dirname == "critic=local,train.num_envs=8"
    assert cfg.ablation.video is False and cfg.ablation.compilation_cache is False


@pytest.mark.parametrize("change,message", [
    ({"scenarios": ["setpoint", "loop"]}, r"ablation.scenarios: 'loop' is not one of \["),
    ({"eval": "gazebo"}, "ablation.eval: 'gazebo' is not one of"),
    ({"seeds": 0}, "ablation.seeds=0 must be >= 1"),
    ({"seeds_per_program": -1}, r"ablation.seeds_per_program=-1 must be >= 0 \(0: all"),
    ({"seeds_per_program": 1.5}, "ablation.seeds_per_program=1.5 must be an integer"),
    ({"budget_env_steps": 2.5}, "ablation.budget_env_steps=2.5 must be an integer"),
    ({"scenarios": []}, "ablation.scenarios is empty"),
    ({"scenario_duration_s": 0}, "ablation.scenario_duration_s=0"),
    ({"repeats": 3}, r"unknown ablation key\(s\) \['repeats'\]"),
    ({"video": "no"}, "ablation.video='no' must be true or false"),
    ({"compilation_cache": 1}, "ablation.compilation_cache=1 must be true or false"),
])
def test_bad_ablation_settings_are_refused_by_name(change, message):
    node = {"name": "critic", "cell": "local", "scenarios": ["setpoint"], **change}
    with pytest.raises(ValueError, match=message):
        ablation_config(node, CONF_DIR)


@pytest.mark.parametrize("launcher,target", [
    ("basic", "hydra._internal.core_plugins.basic_launcher.BasicLauncher"),
    ("joblib", "hydra_plugins.hydra_joblib_launcher.joblib_launcher.JoblibLauncher"),
    ("submitit_slurm", "hydra_plugins.hydra_submitit_launcher.submitit_launcher.SlurmLauncher"),
    ("submitit_local", "hydra_plugins.hydra_submitit_launcher.submitit_launcher.LocalLauncher"),
    ("ray", "hydra_plugins.hydra_ray_launcher.ray_launcher.RayLauncher"),
])
def test_launcher_configs_compose_with_an_ablation(launcher, target):
    cfg = compose_config(["+ablation=team_size", f"hydra/launcher={launcher}"], hydra_config=True)
    assert cfg.hydra.launcher._target_ == target
    if launcher != "ray":  # the ray plugin is not in the dev extra (it brings Ray itself)
        assert get_class(target).__name__ == target.rsplit(".", 1)[1]


def test_ablation_defaults_match_the_dataclass():
    cfg = compose_config(["+ablation=history"])
    assert cfg.ablation.repetitions == AblationConfig.repetitions == 10
    assert cfg.ablation.cell == 3 and list(cfg.ablation.scenarios) == ["random_goals"]


def test_full_observation_defaults_to_no_history(tmp_path):
    """The paper stacks H = 3 only "for partially observable cases": the observation
    ablation's full cell has H = 1, the others 3, and an explicit `history=` still wins."""
    for observation, history in (("full", 1), ("augmented", 3), ("partial", 3)):
        cfg = compose_config(["+ablation=observation", f"observation={observation}", *SHRINK])
        assert cfg.history == history  # resolved in the composed (and saved) config
        assert configure(cfg, tmp_path)[2].history == history
    explicit = compose_config(["+ablation=observation", "observation=full", "history=5", *SHRINK])
    assert configure(explicit, tmp_path)[2].history == 5
    assert configure(compose_config(["observation=full", *SHRINK]), tmp_path)[2].history == 1
