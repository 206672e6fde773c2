"""The files of an ablation cell folder and the state they put it in (reads files only, no jax).

    <cell>/cell.json      who the cell is (ablation, cell value, seed, overrides, scenarios,
                          preset) and what the last invocation did with it (`outcome`)
    <cell>/failed.json    the error of the last failed attempt (stage, type, message, traceback)
    <cell>/config.yaml    ... the run folder of `multilift.run`; summary.json once trained,
                          policy/ (the exported actor, which evaluation loads)
    <cell>/eval/<preset>/<scenario>/summary.json (+ metrics.csv, timeseries.csv)
"""

import json
import traceback
from pathlib import Path

CELL_FILE = "cell.json"
FAILED_FILE = "failed.json"
CONFIG_FILE = "config.yaml"  # written by multilift.run before training starts
SUMMARY_FILE = "summary.json"  # = multilift.train.runner.SUMMARY_FILE (a test checks)
CHECKPOINT_DIR = "checkpoints"  # = multilift.train.runner.CHECKPOINT_DIR
POLICY_DIR = "policy"  # = multilift.train.runner.POLICY_DIR
HARDWARE_FILE = "hardware.txt"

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


def eval_dir(cell_dir: Path, preset: str, scenario: str) -> Path:
    """Where a cell's evaluation of one scenario under one preset lives."""
    return Path(cell_dir) / "eval" / preset / scenario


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


def latest_checkpoint(cell_dir: Path) -> int | None:
    """Iteration of the newest checkpoint folder, or None."""
    steps = [int(p.name) for p in (Path(cell_dir) / CHECKPOINT_DIR).glob("*") if p.name.isdigit()]
    return max(steps) if steps else None


def find_cells(folder: Path) -> list[Path]:
    """The cell folders of a sweep folder (or [folder] when it is one cell), sorted by name."""
    folder = Path(folder)
    if (folder / CELL_FILE).exists():
        return [folder]
    return sorted(p for p in folder.iterdir() if (p / CELL_FILE).exists()) if folder.is_dir() \
        else []
