"""Storage URLs carry passwords: mask them wherever a URL is recorded (study.json, multirun.yaml,
command.txt, a trial's .hydra/, the console), and let the URL come from the environment.

`scheme://user:password@host/db` is recorded as `scheme://user:***@host/db` (as SQLAlchemy
renders it with hide_password). No Hydra, no JAX.
"""

import os
import re
from pathlib import Path

STORAGE_ENV = "MULTILIFT_STUDY_STORAGE"  # conf/hydra/sweeper/optuna.yaml reads it (storage)
MASK = "***"
_PASSWORD = re.compile(r"(?P<head>\b[A-Za-z][A-Za-z0-9+.-]*://[^:/@\s'\"]*:)[^@\s'\"]+(?=@)")


def mask(text: str) -> str:
    """text with the password of every `scheme://user:password@...` URL replaced by ***."""
    return _PASSWORD.sub(lambda match: match["head"] + MASK, text)


def mask_files(folder: Path) -> None:
    """Rewrite every text file under folder that holds a URL password, masked."""
    for path in (p for p in Path(folder).rglob("*") if p.is_file()):
        try:
            text = path.read_text()
        except (UnicodeDecodeError, OSError):
            continue
        if mask(text) != text:
            path.write_text(mask(text))


def unmask(recorded: str | None, where: Path) -> str | None:
    """The full URL of a recorded (maybe masked) storage: a masked one is taken from the
    environment's STORAGE_ENV, which must mask to it; ValueError naming both otherwise."""
    if recorded is None or MASK not in recorded or mask(recorded) != recorded:
        return recorded
    full = os.environ.get(STORAGE_ENV)
    if full is None or mask(full) != recorded:
        raise ValueError(f"{where} records the study storage as {recorded} (password masked): "
                         f"set {STORAGE_ENV} to that URL with its password"
                         + (f" (it is set to {mask(full)})" if full is not None else ""))
    return full
