"""The revision of the task's definitions a run was trained under, kept in its folder.

A run's config.yaml holds every key it was trained with, but some definitions live in code.
Each change of those bumps TASK_REVISION; a run records the revision it trained under, a
resume under another revision is refused, and reports mark cells of an older revision, so
results of different definitions are never mixed.

1: until December 2026.
2: MAVs spawn at their hover equilibrium; r_br penalizes the policy's body-rate command
   (ACCBR, CTBR); full observations default to H = 1; the load-cable limit is the authors'
   135 deg; the MAV separation limit depends on the team size (0.6 m for 3, 0.7 m for more);
   3-MAV teams of `multilift.run` (conf/team/n3.yaml) train on the paper's asymmetric basket
   (`team.layout=hardware`), as the authors' code does.
"""

from pathlib import Path

TASK_REVISION = 2
REVISION_FILE = "task_revision.txt"  # one line per launch of the run


def recorded_revision(run_dir) -> int:
    """The revision a run folder was first trained under (1 for folders that predate the file)."""
    path = Path(str(run_dir)) / REVISION_FILE
    lines = path.read_text().split() if path.exists() else []
    return int(lines[0]) if lines else 1


def check_same_revision(run_dir: Path) -> None:
    """Refuse to continue a run trained under other definitions than this code's."""
    revision = recorded_revision(run_dir)
    if revision != TASK_REVISION:
        raise ValueError(
            f"resume={str(run_dir)!r} was trained under task revision {revision}; this code "
            f"defines revision {TASK_REVISION} (multilift/envs/revision.py says what changed): "
            "train a new run instead of mixing the two")


def record_revision(run_dir: Path) -> None:
    """Append this code's revision to the run folder's REVISION_FILE (one line per launch)."""
    with (Path(run_dir) / REVISION_FILE).open("a") as f:
        f.write(f"{TASK_REVISION}\n")
