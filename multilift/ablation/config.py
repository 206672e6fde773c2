"""The `ablation` config node: the sweep's seeds and budget, and how each cell is evaluated.

`conf/ablation/<name>.yaml` picks the swept axis (`hydra.sweeper.params`), the value that names a
cell in reports (`ablation.cell`) and the paper's scenarios for that ablation; everything they
share is the `schema_ablation` node below, registered in Hydra by `multilift.ablation.cell`.
"""

import dataclasses
from pathlib import Path

from multilift.config_types import typed_config
from multilift.train.config import RUN_ONLY_FIELDS

# Sweep-level knobs: left out of the cell folder names (one sweep folder holds one setting),
# like the train keys that change neither the update nor the trajectory (checkpoint_every...).
SWEEP_KEYS = ("seeds", "seeds_per_program", "budget_env_steps", "repetitions", "eval_seed",
              "scenario_duration_s", "retry_failed", "video", "compilation_cache", "reuse_from",
              "extra_scenarios")
# The sweep keys that change a finished cell's numbers: one sweep folder holds one setting of
# them (seeds and scenarios may grow, retry_failed is bookkeeping, each preset has its folder).
RESULT_KEYS = ("budget_env_steps", "repetitions", "eval_seed", "scenario_duration_s")
# Config groups whose option is a sweep-level setting too (`train=tiny` on a CPU): it names no
# cell folder; a sweep folder holds one training setting (`sweep_settings`).
SWEEP_GROUPS = ("train",)


@dataclasses.dataclass(frozen=True)
class AblationConfig:
    """One ablation sweep; validated on construction (names the bad `ablation.<key>`)."""

    name: str  # the report folder: reports/<name>/
    cell: str | int  # this cell's value of the swept axis (e.g. "vel", 5), kept as a string
    seeds: int = 3  # seeds 0 .. seeds-1 per configuration, trained as one program
    # 0: all of them in one program; k: k at a time, one program after the other (the same
    # updates to rounding; for a card where S seeds together are slower than one by one).
    seeds_per_program: int = 0
    budget_env_steps: int = 1_000_000_000  # training budget of every cell (paper: 1e9)
    scenarios: tuple[str, ...] = ()  # conf/scenario options evaluated after training
    # Scenarios evaluated besides them while the policy is at hand, for another ablation that
    # copies the cell (multilift.ablation.shared); not in this ablation's table or state.
    extra_scenarios: tuple[str, ...] = ()
    eval: str = "gazebo_like"  # conf/eval preset of those evaluations
    repetitions: int = 10  # per scenario (the paper's Gazebo runs: 10)
    eval_seed: int = 0  # the same noise seeds for every cell
    scenario_duration_s: float | None = None  # None: each scenario's own duration
    retry_failed: bool = False  # rerun cells recorded as failed (else they are skipped)
    video: bool = True  # rep0.mp4 of each evaluation (where an OpenGL backend exists)
    # XLA's persistent cache in <sweep folder>/jax_cache: cells of one shape (and reruns)
    # load the programs an earlier cell compiled instead of compiling them again.
    compilation_cache: bool = True
    # A reports folder (relative to the working directory) whose other ablations' committed
    # cells of the same training and evaluation are copied instead of trained again
    # (multilift.ablation.shared); null: train every cell. A missing folder holds none.
    reuse_from: str | None = "reports"

    def __post_init__(self):
        object.__setattr__(self, "cell", str(self.cell))
        object.__setattr__(self, "scenarios", tuple(self.scenarios))
        object.__setattr__(self, "extra_scenarios", tuple(self.extra_scenarios))
        for key in ("seeds", "seeds_per_program", "budget_env_steps", "repetitions", "eval_seed"):
            value = getattr(self, key)
            if isinstance(value, bool) or float(value) != int(value):
                raise ValueError(f"ablation.{key}={value!r} must be an integer")
            object.__setattr__(self, key, int(value))
        for key in ("seeds", "budget_env_steps", "repetitions"):
            if getattr(self, key) < 1:
                raise ValueError(f"ablation.{key}={getattr(self, key)} must be >= 1")
        if self.seeds_per_program < 0:
            raise ValueError(f"ablation.seeds_per_program={self.seeds_per_program} must be >= 0 "
                             "(0: all seeds in one program)")
        if not self.scenarios:
            raise ValueError("ablation.scenarios is empty: name at least one conf/scenario option")
        duration = self.scenario_duration_s
        if duration is not None and not float(duration) > 0:
            raise ValueError(f"ablation.scenario_duration_s={duration!r} must be > 0 or null")

    @property
    def evaluated(self) -> tuple[str, ...]:
        """The scenarios a freshly trained cell is evaluated on: its own, then the extra ones."""
        return tuple(dict.fromkeys((*self.scenarios, *self.extra_scenarios)))

    def check_options(self, conf_dir: Path) -> None:
        """Raise ValueError unless the scenarios and the preset exist under conf_dir."""
        for key, group, chosen in (("scenarios", "scenario", self.scenarios),
                                   ("extra_scenarios", "scenario", self.extra_scenarios),
                                   ("eval", "eval", (self.eval,))):
            options = sorted(p.stem for p in (Path(conf_dir) / group).glob("*.yaml"))
            for name in chosen:
                if name not in options:
                    raise ValueError(f"ablation.{key}: {name!r} is not one of {options}")


def sweep_settings(config: dict) -> dict:
    """The settings of a resolved config that one sweep folder holds one value of, by dotted
    key: RESULT_KEYS and the train keys that change the update (not RUN_ONLY_FIELDS)."""
    ablation, train = config.get("ablation") or {}, config.get("train") or {}
    return {**{f"ablation.{k}": ablation[k] for k in RESULT_KEYS if k in ablation},
            **{f"train.{k}": v for k, v in train.items() if k not in RUN_ONLY_FIELDS}}


def ablation_config(node: dict, conf_dir: Path) -> AblationConfig:
    """Typed, checked AblationConfig of a resolved `ablation` node."""
    spec = typed_config(AblationConfig, node, "ablation")
    spec.check_options(conf_dir)
    return spec


def base_node() -> dict:
    """`schema_ablation` (package _global_): the typed defaults plus the sweep's Hydra settings."""
    defaults = {f.name: f.default for f in dataclasses.fields(AblationConfig)
                if f.default is not dataclasses.MISSING}
    return {
        "ablation": {"name": "???", "cell": "???", **defaults, "scenarios": [],
                     "extra_scenarios": []},
        "train": {"total_env_steps": "${ablation.budget_env_steps}"},  # the budget: one key
        "hydra": {
            "mode": "MULTIRUN",  # no `-m` needed
            # A fixed folder (no time stamp): rerunning the same command continues the sweep.
            "sweep": {"dir": "multirun/ablations/${ablation.name}"},
            # Not a seed sweep: each job trains seeds 0 .. ablation.seeds-1 as one program,
            # into one cell folder per seed (multilift.ablation.cell).
            "sweeper": {"params": {}},
            "callbacks": {"ablation_status": {
                "_target_": "multilift.ablation.status.SweepStatus"}},
            "job": {"config": {"override_dirname": {"exclude_keys": [
                "seed", "resume", "ablation", *SWEEP_GROUPS,
                *(f"ablation.{k}" for k in SWEEP_KEYS),
                *(f"train.{k}" for k in RUN_ONLY_FIELDS)]}}},
        },
    }
