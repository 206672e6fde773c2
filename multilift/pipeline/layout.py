"""Every folder multilift writes and the names of its files, in one place; reads files only and
imports no JAX (the report reads folders through it).

Names a lower layer writes are defined there and imported here (the trainer's in
`multilift.train.run_folder`, the task revision in `multilift.envs.revision`, policy/ and its
files in `multilift.export.numpy_policy`, the time series in `multilift.eval.timeseries`; the
plot, MCAP logs and video, which nothing reads back, in `multilift.eval.harness`); the others
are defined here. An evaluation folder names its tables as a run folder does.

    <run>/config.yaml, command.txt, git_revision.txt, hardware.txt, task_revision.txt,
          untrained_eval.json                       recorded before training starts
    <run>/train_config.json, metrics.csv, tb/, checkpoints/<iteration>/, policy/
          (network.json, weights.npz), summary.json  written by the trainer
    <run>/eval/<preset>/<scenario>/                 an evaluation folder: metrics.csv (one row
          per repetition), summary.json, timeseries.csv, timeseries.png, repetition_<rr>.mcap
    <set>/seed=<s>/                                 a seed set's run folders (`seed=[0,1,2]`)
    <run>/failed.json                               the error of the last failed attempt (a
                                                    seed of a set, an ablation cell)
    <cell>/cell.json                                who the ablation cell is (ablation, cell
          value, seed, overrides, scenarios, preset) and the last invocation's `outcome`
    <trial>/compilation.json                        a tuning trial's (an ablation job's) XLA
                                                    programs, which came from the cache
    <cell>/timing.json                              an ablation cell's seconds per invocation
                                                    that worked on it (multilift.pipeline.timing)
    <sweep>/jax_cache/                              XLA's persistent cache of an ablation's
                                                    cells (ablation.compilation_cache)
    <sweep>/drain                                   made by hand or a recipe: the sweep's
                                                    processes start no new training program
                                                    (multilift.ablation.drain)
"""

import json
import traceback
from pathlib import Path

from multilift.envs.revision import REVISION_FILE
from multilift.eval.timeseries import TIMESERIES_FILE
from multilift.export.numpy_policy import NETWORK_FILE, POLICY_DIR, WEIGHTS_FILE
from multilift.train.run_folder import (
    CHECKPOINT_DIR,
    COMMAND_FILE,
    CONFIG_FILE,
    GIT_REVISION_FILE,
    HARDWARE_FILE,
    LOCK_FILE,
    METRICS_FILE,
    SUMMARY_FILE,
    TB_DIR,
    TRAIN_CONFIG_FILE,
    UNTRAINED_EVAL_FILE,
)

__all__ = [  # the names imported from lower layers, with those defined here
    "CHECKPOINT_DIR", "COMMAND_FILE", "CONFIG_FILE", "GIT_REVISION_FILE", "HARDWARE_FILE",
    "LOCK_FILE", "METRICS_FILE", "NETWORK_FILE", "POLICY_DIR", "REVISION_FILE", "SUMMARY_FILE",
    "TB_DIR", "TIMESERIES_FILE", "TRAIN_CONFIG_FILE", "UNTRAINED_EVAL_FILE", "WEIGHTS_FILE",
    "CONF_DIR", "EVAL_DIR", "SEED_FOLDER",
    "FAILED_FILE", "CELL_FILE", "COMPILATION_FILE", "COMPILATION_CACHE_DIR", "TIMING_FILE",
    "DRAIN_FILE", "NEW", "INTERRUPTED", "TRAINED", "DONE", "FAILED", "read_json", "write_json",
    "write_failure",
    "eval_dir", "seed_folders", "missing_scenarios", "cell_state", "latest_checkpoint",
    "find_cells", "named_keys", "renamed_cells",
]

CONF_DIR = str(Path(__file__).resolve().parents[2] / "conf")  # the Hydra configs (as Hydra: str)
EVAL_DIR = "eval"  # <run>/eval/<preset>/<scenario>/: a scenario evaluation without `out=`
SEED_FOLDER = "seed={}"  # a seed set's run folder of one seed
FAILED_FILE = "failed.json"
CELL_FILE = "cell.json"
COMPILATION_FILE = "compilation.json"
COMPILATION_CACHE_DIR = "jax_cache"
TIMING_FILE = "timing.json"
DRAIN_FILE = "drain"

NEW, INTERRUPTED, TRAINED, DONE, FAILED = "new", "interrupted", "trained", "done", "failed"


def read_json(path: Path) -> dict | None:
    """The JSON object in path, or None when the file is absent."""
    path = Path(path)
    return json.loads(path.read_text()) if path.exists() else None


def write_json(path: Path, obj: dict) -> None:
    """Write obj as indented JSON (NaN allowed, as in the run summaries)."""
    Path(path).write_text(json.dumps(obj, indent=2, default=str) + "\n")


def write_failure(folder: Path, stage: str, err: BaseException) -> None:
    """Record err as the failure of `folder` at `stage` (FAILED_FILE: stage, type, error, the
    traceback's last lines)."""
    tb = traceback.format_exception(type(err), err, err.__traceback__)
    write_json(Path(folder) / FAILED_FILE, {
        "stage": stage, "type": type(err).__name__, "error": str(err),
        "traceback": "".join(tb[-8:])})


def eval_dir(run_dir: Path, preset: str, scenario: str) -> Path:
    """Where a run's (or cell's) evaluation of one scenario under one preset lives."""
    return Path(run_dir) / EVAL_DIR / preset / scenario


def seed_folders(folder: Path) -> list[Path]:
    """The seed folders of a seed set's output folder (those holding a config.yaml)."""
    return sorted(p.parent for p in Path(folder).glob(f"{SEED_FOLDER.format('*')}/{CONFIG_FILE}"))


def missing_scenarios(cell_dir: Path, preset: str, scenarios) -> list[str]:
    """The scenarios without an evaluation summary yet, in the given order."""
    return [s for s in scenarios if not (eval_dir(cell_dir, preset, s) / SUMMARY_FILE).exists()]


def cell_state(cell_dir: Path, preset: str, scenarios) -> str:
    """NEW, INTERRUPTED (recorded, not finished training), TRAINED (evaluations missing),
    DONE, or FAILED (the last attempt failed).

    A trained cell with evaluations missing and no policy/ to evaluate (a cell copied from
    reports/, which keeps no weights) is INTERRUPTED: it trains again rather than failing
    every evaluation."""
    cell_dir = Path(cell_dir)
    if (cell_dir / FAILED_FILE).exists():
        return FAILED
    if not (cell_dir / SUMMARY_FILE).exists():
        return INTERRUPTED if (cell_dir / CONFIG_FILE).exists() else NEW
    if not missing_scenarios(cell_dir, preset, scenarios):
        return DONE
    return TRAINED if (cell_dir / POLICY_DIR).is_dir() else INTERRUPTED


def latest_checkpoint(run_dir: Path) -> int | None:
    """Iteration of the newest checkpoint folder, or None."""
    steps = [int(p.name) for p in (Path(run_dir) / CHECKPOINT_DIR).glob("*") if p.name.isdigit()]
    return max(steps) if steps else None


def find_cells(folder: Path) -> list[Path]:
    """The cell folders of a sweep folder (or [folder] when it is one cell), sorted by name."""
    folder = Path(folder)
    if (folder / CELL_FILE).exists():
        return [folder]
    return sorted(p for p in folder.iterdir() if (p / CELL_FILE).exists()) if folder.is_dir() \
        else []


def named_keys(folder_name: str) -> set[str]:
    """The override keys a cell folder's name holds (`critic=local,train.lr_actor=0.001,seed=0`
    -> critic, train.lr_actor, seed)."""
    return {item.split("=", 1)[0].lstrip("+~") for item in folder_name.split(",") if "=" in item}


def renamed_cells(sweep_dir: Path, keys) -> dict[Path, Path]:
    """{folder: its name today} of the cell folders of sweep_dir named with a `<key>=<value>` of
    `keys` (Hydra's `override_dirname` from before those keys stopped naming cells)."""
    renames = {}
    for cell in (c for c in find_cells(sweep_dir) if c != Path(sweep_dir)):
        # Hydra joins `key=value` items with ','; a list value keeps its own commas, which the
        # split and join below leave as they were.
        items = cell.name.split(",")
        kept = [i for i in items if i.split("=", 1)[0] not in keys]
        if len(kept) < len(items):
            renames[cell] = cell.with_name(",".join(kept))
    return renames
