"""The seed cells of one ablation job: the job's folder and its siblings."""

from pathlib import Path

import pytest

from multilift.ablation.cell import seed_cells


def test_seed_cells_are_the_job_folder_and_its_siblings():
    job = Path("/sweep/history=3,seed=0")
    assert seed_cells(job, 0, 3) == {0: job, 1: Path("/sweep/history=3,seed=1"),
                                     2: Path("/sweep/history=3,seed=2")}
    assert seed_cells(Path("/sweep/history=3,seed=4"), 4, 1) == {
        0: Path("/sweep/history=3,seed=0")}
    with pytest.raises(ValueError, match=r"does not end in 'seed=0'.*hydra.sweep.subdir"):
        seed_cells(Path("/sweep/history=3"), 0, 2)
