"""What makes a folder a run folder, and the checks made before anything is written into one.

A fresh run refuses a folder that already holds a run's records (its config, command, revision,
untrained score, metrics, checkpoints or policy would be overwritten and no longer match each
other); a resume refuses a budget below the iterations its checkpoints already hold. Both
checks read file names only, so they run before anything compiles.
"""

from pathlib import Path

from multilift.train.config import TrainConfig

# Everything `multilift.run` and the trainer write into a run folder (Hydra's own `.hydra/` and
# log are not records of the run: a new folder already holds them when these checks run).
RECORD_FILES = ("config.yaml", "command.txt", "git_revision.txt", "hardware.txt",
                "untrained_eval.json", "train_config.json", "metrics.csv", "summary.json",
                "checkpoints", "policy")
CHECKPOINT_DIR = "checkpoints"  # orbax checkpoints, one folder per iteration


class RunFolderError(ValueError):
    """A run folder cannot be used as asked (named in the message); nothing was written."""


def check_fresh(run_dir: Path) -> None:
    """Raise RunFolderError when run_dir already holds the records of a run."""
    run_dir = Path(run_dir)
    found = [name for name in RECORD_FILES if (run_dir / name).exists()]
    if found:
        raise RunFolderError(
            f"{run_dir} already holds a run ({', '.join(found)}); a fresh run would overwrite "
            f"its records. Continue it with resume={run_dir}, or choose a new hydra.run.dir")


def checkpoint_iterations(run_dir: Path) -> list[int]:
    """Iterations of the checkpoint folders in run_dir/checkpoints, newest first."""
    folder = Path(run_dir) / CHECKPOINT_DIR
    return sorted((int(p.name) for p in folder.glob("*") if p.name.isdigit()), reverse=True)


def check_budget(run_dir: Path, cfg: TrainConfig) -> None:
    """Raise RunFolderError when a resume's budget ends before the newest checkpoint."""
    done = checkpoint_iterations(run_dir)
    if done and done[0] > cfg.num_iterations:
        raise RunFolderError(
            f"resume={run_dir}: train.total_env_steps={cfg.total_env_steps:,} "
            f"({cfg.num_iterations} iterations) is below what the run has done (iteration "
            f"{done[0]}, {done[0] * cfg.steps_per_iteration:,} env steps); give at least "
            f"train.total_env_steps={done[0] * cfg.steps_per_iteration}")
