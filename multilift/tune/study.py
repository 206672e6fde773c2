"""Where a study lives and how it is opened: storage URL, heartbeat, the study folder's index.

A study folder (Hydra's sweep folder) holds `study.json` (study name, storage, objective names,
the fixed command-line overrides), by default the SQLite database `study.db`, and one run
folder per trial. No Hydra, no JAX.
"""

import json
import warnings
from pathlib import Path

import optuna

from multilift.tune.secrets import mask, unmask

STUDY_DB = "study.db"
STUDY_FILE = "study.json"


def storage_url(storage: str | None, study_dir: Path) -> str:
    """`storage` (an SQLAlchemy URL), or SQLite in the study folder when it is None."""
    if storage is None:
        return f"sqlite:///{(Path(study_dir) / STUDY_DB).resolve()}"
    if "://" not in str(storage):
        raise ValueError(f"hydra.sweeper.storage={storage!r} is not an SQLAlchemy URL (e.g. "
                         "sqlite:///study.db, postgresql://user:password@host/db) or null")
    return str(storage)


def open_storage(url: str, heartbeat_s: int | None = None) -> optuna.storages.RDBStorage:
    """The RDB storage at `url`; with a heartbeat, a trial whose process died is failed later.

    A trial that misses its heartbeat for 2 x heartbeat_s is marked FAILED when the next trial
    of the study starts (in any worker), so an interrupted study resumes cleanly.
    """
    if heartbeat_s is None:
        return optuna.storages.RDBStorage(url)
    with warnings.catch_warnings():  # heartbeats are "experimental" in Optuna 5 (since 2.9)
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        return optuna.storages.RDBStorage(url, heartbeat_interval=int(heartbeat_s),
                                          grace_period=2 * int(heartbeat_s))


def open_study(name: str, storage, directions: list[str], sampler=None,
               pruner=None) -> optuna.Study:
    """Create the study, or load it if it exists; its directions must match."""
    study = optuna.create_study(storage=storage, study_name=name, directions=directions,
                                sampler=sampler, pruner=pruner, load_if_exists=True)
    stored = [d.name.lower() for d in study.directions]
    if stored != list(directions):
        raise ValueError(f"study {name!r} already exists with directions {stored}; the "
                         f"objective now has {list(directions)}: use another "
                         "hydra.sweeper.study_name")
    return study


def write_study_file(study_dir: Path, name: str, storage: str | None, objective: list[str],
                     directions: list[str], overrides: list[str]) -> Path:
    """study.json: what `multilift.report` needs to reopen the study (None: study.db here).

    A password in the storage URL is recorded masked (multilift.tune.secrets)."""
    path = Path(study_dir) / STUDY_FILE
    path.write_text(json.dumps({
        "study_name": name, "storage": mask(storage) if storage else storage,
        "objective": objective,
        "directions": directions, "overrides": overrides,
    }, indent=2) + "\n")
    return path


def read_study_file(study_dir: Path) -> dict:
    """The study.json of a study folder, with `storage` resolved to a URL."""
    path = Path(study_dir) / STUDY_FILE
    if not path.exists():
        raise FileNotFoundError(f"{study_dir} is not a study folder (no {STUDY_FILE})")
    info = json.loads(path.read_text())
    info["storage"] = storage_url(unmask(info["storage"], path), study_dir)
    return info
