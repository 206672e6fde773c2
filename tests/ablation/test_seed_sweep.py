"""A sweep is seeded with the committed cells of this code's task revision only (and of its
budget, where it names one)."""

import logging

import pytest

from multilift.ablation.seed_sweep import main, seed_sweep
from multilift.envs.revision import REVISION_FILE, TASK_REVISION
from multilift.pipeline import layout


def _cell(root, name, revision, budget=None):
    cell = root / name
    cell.mkdir(parents=True)
    (cell / layout.CELL_FILE).write_text("{}\n")
    if budget is not None:
        (cell / layout.CONFIG_FILE).write_text(
            f"seed: 0\nablation:\n  budget_env_steps: {budget}\n")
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

    copied, old, other = seed_sweep(committed, sweep)
    assert copied == ["critic=local,seed=0"]
    assert old == ["critic=centralized,seed=0", "critic=centralized,seed=1"]
    assert other == []  # no budget named: every budget seeds
    assert sorted(p.name for p in sweep.iterdir()) == ["critic=local,seed=0",
                                                       "critic=local,seed=1"]
    assert (live / layout.SUMMARY_FILE).read_text() == '{"live": true}\n'
    assert not (live / layout.CELL_FILE).exists()  # nothing merged into the live cell

    with caplog.at_level(logging.INFO):
        main([str(committed), str(tmp_path / "fresh")])
    assert (f"fresh: 2 committed cell(s) of task revision {TASK_REVISION} from "
            f"{committed}; left out 2 of an older task revision") in caplog.text
    assert seed_sweep(tmp_path / "absent", tmp_path / "empty") == ([], [], [])


def test_a_sweep_at_another_budget_leaves_the_committed_cells_behind(tmp_path, caplog, capsys):
    committed = tmp_path / "cells"
    _cell(committed, "critic=local,seed=0", TASK_REVISION, budget=201326592)
    _cell(committed, "critic=local,seed=1", TASK_REVISION, budget=301989888)
    _cell(committed, "critic=local,seed=2", TASK_REVISION)  # no config.yaml: budget unknown
    _cell(committed, "critic=centralized,seed=0", TASK_REVISION - 1, budget=301989888)
    copied, old, other = seed_sweep(committed, tmp_path / "sweep", budget=301989888)
    assert copied == ["critic=local,seed=1"]
    assert old == ["critic=centralized,seed=0"]  # the revision is checked first
    assert other == ["critic=local,seed=0", "critic=local,seed=2"]
    with caplog.at_level(logging.INFO):
        main([str(committed), str(tmp_path / "fresh"), "--budget", "201326592"])
    assert (f"fresh: 1 committed cell(s) of task revision {TASK_REVISION} from {committed}; "
            "left out 1 of an older task revision (retrained, not mixed); left out 2 of "
            "another budget (retrained at ablation.budget_env_steps=201326592, not mixed)"
            ) in caplog.text
    assert sorted(p.name for p in (tmp_path / "fresh").iterdir()) == ["critic=local,seed=0"]
    with pytest.raises(SystemExit):
        main([str(committed), str(tmp_path / "refused"), "--budget", "0"])
    assert "--budget=0: must be a positive number of env steps" in capsys.readouterr().err
    assert not (tmp_path / "refused").exists()
