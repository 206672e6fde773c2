"""A storage password is recorded nowhere in clear: study.json, multirun.yaml, command.txt,
Hydra's job records, the console; a masked study.json reopens with the URL from the env."""

import subprocess
import sys

import pytest
from omegaconf import OmegaConf

from multilift.pipeline.training import record_run
from multilift.run import launch_command
from multilift.tune.secrets import STORAGE_ENV, mask, mask_files
from multilift.tune.study import read_study_file, write_study_file

PASSWORD = "s3cr3t-pw"
URL = f"postgresql://optuna:{PASSWORD}@127.0.0.1:9/studies"
MASKED = "postgresql://optuna:***@127.0.0.1:9/studies"


def _files_holding(folder, text):
    return [p for p in folder.rglob("*") if p.is_file() and text.encode() in p.read_bytes()]


def test_urls_are_masked_and_other_text_kept():
    assert mask(f"hydra.sweeper.storage={URL} x") == f"hydra.sweeper.storage={MASKED} x"
    assert mask("storage: 'mysql+pymysql://root:a:b%40c@db/optuna'") == (
        "storage: 'mysql+pymysql://root:***@db/optuna'")
    for kept in ("sqlite:////a/study.db", "https://example.com/a@b", "user@host"):
        assert mask(kept) == kept


def test_study_file_records_the_url_masked_and_reopens_from_the_env(tmp_path, monkeypatch):
    write_study_file(tmp_path, "s", URL, ["score"], ["minimize"], [])
    assert not _files_holding(tmp_path, PASSWORD)
    monkeypatch.delenv(STORAGE_ENV, raising=False)
    with pytest.raises(ValueError, match=rf"storage as {MASKED.replace('*', '[*]')} .*"
                       rf"set {STORAGE_ENV}"):
        read_study_file(tmp_path)
    monkeypatch.setenv(STORAGE_ENV, URL)
    assert read_study_file(tmp_path)["storage"] == URL


def test_command_and_hydra_records_are_masked(tmp_path, monkeypatch):
    monkeypatch.setattr(sys, "argv", ["multilift/run.py", "-m", "+tune=ppo",
                                      f"hydra.sweeper.storage={URL}"])
    record_run(tmp_path, OmegaConf.create({"seed": 0}), launch_command())
    assert MASKED in (tmp_path / "command.txt").read_text()
    hydra = tmp_path / ".hydra"
    hydra.mkdir()
    (hydra / "hydra.yaml").write_text(f"sweeper:\n  storage: {URL}\noverrides:\n  hydra:\n"
                                      f"  - hydra.sweeper.storage={URL}\n")
    mask_files(hydra)
    assert not _files_holding(tmp_path, PASSWORD)
    assert (hydra / "hydra.yaml").read_text().count(MASKED) == 2


def test_a_study_on_a_password_storage_writes_and_prints_no_password(tmp_path):
    """Through the real entry point: the sweep records its config, then cannot reach the
    server (no server, no driver here); nothing it wrote or printed holds the password."""
    proc = subprocess.run(
        [sys.executable, "-m", "multilift.run", "-m", "+tune=ppo", "train=tiny", "team=n2",
         f"hydra.sweeper.storage={URL}", f"hydra.sweep.dir={tmp_path}"],
        capture_output=True, text=True, timeout=300)
    assert proc.returncode != 0
    assert MASKED in (tmp_path / "multirun.yaml").read_text()
    assert not _files_holding(tmp_path, PASSWORD)
    assert PASSWORD not in proc.stdout + proc.stderr
