"""What a refused command leaves behind: nothing.

Hydra creates the run folder (its `.hydra/` record and the job's `.log`) before the entry point
sees the configuration; when the entry point then refuses it, that folder holds no result and
would only clutter `runs/`.
"""

import shutil
from pathlib import Path


def _only_hydra_records(folder: Path) -> bool:
    return all(p.name == ".hydra" or (p.is_file() and p.suffix == ".log")
               for p in folder.iterdir())


def discard_refused_run_dir(folder: Path, stop_at: Path | None = None) -> bool:
    """Remove `folder` if it holds only Hydra's records, then its parents that became empty,
    up to (not including) `stop_at` (default: the working directory); True if removed."""
    folder = Path(folder).absolute()
    if not folder.is_dir() or not _only_hydra_records(folder):
        return False
    shutil.rmtree(folder)
    stop = Path(stop_at or Path.cwd()).absolute()
    parent = folder.parent
    while parent != stop and stop in parent.parents and not any(parent.iterdir()):
        parent.rmdir()
        parent = parent.parent
    return True
