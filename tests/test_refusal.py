"""A refused command removes the run folder Hydra made for it, and nothing else."""

from multilift.refusal import discard_refused_run_dir


def _hydra_folder(path):
    (path / ".hydra").mkdir(parents=True)
    (path / ".hydra" / "config.yaml").write_text("x: 1\n")
    (path / "run.log").write_text("")
    return path


def test_a_folder_of_hydra_records_goes_with_its_empty_parents(tmp_path):
    folder = _hydra_folder(tmp_path / "runs" / "2026-12-16" / "10-00-00")
    assert discard_refused_run_dir(folder, stop_at=tmp_path)
    assert list(tmp_path.iterdir()) == []


def test_parents_with_other_runs_stay(tmp_path):
    folder = _hydra_folder(tmp_path / "runs" / "day" / "b")
    (tmp_path / "runs" / "day" / "a").mkdir()
    assert discard_refused_run_dir(folder, stop_at=tmp_path)
    assert [p.name for p in (tmp_path / "runs" / "day").iterdir()] == ["a"]


def test_a_folder_with_results_is_kept(tmp_path):
    folder = _hydra_folder(tmp_path / "run")
    (folder / "config.yaml").write_text("x: 1\n")
    assert not discard_refused_run_dir(folder, stop_at=tmp_path)
    assert (folder / "config.yaml").exists() and (folder / ".hydra").exists()
