"""A sweep is seeded with the committed cells of this code's task revision only."""

import logging

from multilift.ablation.seed_sweep import main, seed_sweep
from multilift.envs.revision import REVISION_FILE, TASK_REVISION
from multilift.pipeline import layout


def _cell(root, name, revision):
    cell = root / name
    cell.mkdir(parents=True)
    (cell / layout.CELL_FILE).write_text("{}\n")
    (cell / layout.SUMMARY_FILE).write_text('{"committed": true}\n')
    if revision is not None:
        (cell / REVISION_FILE).write_text(f"{revision}\n{TASK_REVISION}\n")
    return cell


def test_only_cells_of_this_revision_seed_the_sweep_and_live_cells_stay(tmp_path, caplog):
    committed, sweep = tmp_path / "cells", tmp_path / "sweep"
    _cell(committed, "critic=local,seed=0", TASK_REVISION)
    _cell(committed, "critic=local,seed=1", TASK_REVISION)
    _cell(committed, "critic=centralized,seed=0", None)  # predates the file: revision 1
    _cell(committed, "critic=centralized,seed=1", TASK_REVISION - 1)  # resumed under 2
    (committed / "notes.md").write_text("not a cell\n")
    live = sweep / "critic=local,seed=1"
    live.mkdir(parents=True)
    (live / layout.SUMMARY_FILE).write_text('{"live": true}\n')

    copied, old = seed_sweep(committed, sweep)
    assert copied == ["critic=local,seed=0"]
    assert old == ["critic=centralized,seed=0", "critic=centralized,seed=1"]
    assert sorted(p.name for p in sweep.iterdir()) == ["critic=local,seed=0",
                                                       "critic=local,seed=1"]
    assert (live / layout.SUMMARY_FILE).read_text() == '{"live": true}\n'
    assert not (live / layout.CELL_FILE).exists()  # nothing merged into the live cell

    with caplog.at_level(logging.INFO):
        main([str(committed), str(tmp_path / "fresh")])
    assert (f"fresh: 2 committed cell(s) of task revision {TASK_REVISION} from "
            f"{committed}; left out 2 of an older task revision") in caplog.text
    assert seed_sweep(tmp_path / "absent", tmp_path / "empty") == ([], [])
