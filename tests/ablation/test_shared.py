"""Cells one ablation copies from another's: the same training and evaluation, nothing else."""

import pandas as pd
import pytest
from omegaconf import OmegaConf

from multilift.ablation import shared
from multilift.ablation.cell import run_cell
from multilift.ablation.config import ablation_config
from multilift.envs.revision import REVISION_FILE, record_revision
from multilift.pipeline import layout
from multilift.report.ablation import _reused_lines
from tests.ablation.test_cell import _one_seed_programs
from tests.ablation.test_config import compose_config
from tests.test_run import COMMAND

TINY = ["train=tiny", "ablation.repetitions=1", "evaluation.episodes=1", "episode_s=0.1",
        "ablation.budget_env_steps=64"]
ACCBR = ["+ablation=action_space", "action_space=accbr", *TINY]  # the paper's cell of each
TEAM3 = ["+ablation=team_size", "team=n3", *TINY]
SOURCE = "action_space=accbr,seed={}"


def _resolved(overrides, seed=0):
    return OmegaConf.to_container(compose_config([*overrides, f"seed={seed}"]), resolve=True)


def _committed(reports, overrides, seed=0, scenarios=("setpoint",), name=SOURCE):
    """A finished cell of reports/<ablation>/cells as a report keeps it (no policy)."""
    config = _resolved(overrides, seed)
    cell = reports / config["ablation"]["name"] / "cells" / name.format(seed)
    cell.mkdir(parents=True)
    (cell / layout.CONFIG_FILE).write_text(OmegaConf.to_yaml(config))
    record_revision(cell)
    layout.write_json(cell / layout.SUMMARY_FILE, {"env_steps": 64})
    layout.write_json(cell / layout.CELL_FILE, {"ablation": config["ablation"]["name"]})
    (cell / layout.COMMAND_FILE).write_text("python -m multilift.run +ablation=action_space\n")
    for scenario in scenarios:
        folder = layout.eval_dir(cell, "gazebo_like", scenario)
        folder.mkdir(parents=True)
        layout.write_json(folder / layout.SUMMARY_FILE, {"eval/crashed": 0.0})
    return cell


def _find(reports, overrides, seed=0):
    config = _resolved(overrides, seed)
    return shared.find_source(shared.candidates(reports, None),
                              ablation_config(config["ablation"], layout.CONF_DIR), config)


def test_the_paper_cell_of_the_team_sizes_is_the_action_spaces_accbr(tmp_path):
    """3 MAVs and ACCBR compose the same training; a run-only train key (microbatches)
    differs without changing it."""
    source = _committed(tmp_path, ACCBR)
    assert _find(tmp_path, TEAM3) == source
    assert _find(tmp_path, [*TEAM3, "train.microbatches=2"]) == source


def test_the_four_paper_cells_are_one_training():
    """ACCBR, partial observations, H = 3 and 3 MAVs: the cell every ablation shares."""
    identities = [shared.training_identity(_resolved([f"+ablation={name}", cell, *TINY]))
                  for name, cell in (("action_space", "action_space=accbr"),
                                     ("observation", "observation=partial"),
                                     ("history", "history=3"), ("team_size", "team=n3"))]
    assert all(identity == identities[0] for identity in identities[1:])
    other = shared.training_identity(_resolved(["+ablation=history", "history=1", *TINY]))
    assert other != identities[0]


@pytest.mark.parametrize("change", [
    ["team=n4"],                        # another training
    ["train.lr_actor=0.0001"],          # a train key that changes the update
    ["ablation.budget_env_steps=128"],  # another budget
    ["ablation.repetitions=2"],         # evaluated otherwise
    ["ablation.eval=harsh"],            # under another preset
])
def test_another_training_or_evaluation_is_not_reused(tmp_path, change):
    _committed(tmp_path, ACCBR)
    assert _find(tmp_path, [*TEAM3, *change]) is None


def test_another_seed_revision_scenario_or_a_failure_is_not_reused(tmp_path):
    source = _committed(tmp_path, ACCBR)
    assert _find(tmp_path, TEAM3, seed=1) is None  # only seed 0 is committed
    assert _find(tmp_path, [*TEAM3, "ablation.scenarios=[setpoint,figure_eight]"]) is None
    (source / REVISION_FILE).write_text("1\n")
    assert _find(tmp_path, TEAM3) is None  # an older task revision's
    (source / REVISION_FILE).write_text("")
    record_revision(source)
    layout.write_json(source / layout.FAILED_FILE, {"type": "ValueError", "error": "x"})
    assert _find(tmp_path, TEAM3) is None


def test_an_ablation_does_not_reuse_its_own_cells(tmp_path):
    _committed(tmp_path, TEAM3, name="team=n3,seed={}")
    assert _find(tmp_path, TEAM3) is None


def test_a_job_copies_the_seeds_it_can_and_trains_the_others(tmp_path, monkeypatch):
    """Seeds 0 and 2 committed by the action-space sweep: copied, with this ablation's
    scenarios only and its `ablation` node; seed 1 trains. A rerun skips them as done and
    still names their source; ablation.reuse_from=null trains every seed."""
    reports = tmp_path / "reports"
    for seed in (0, 2):
        _committed(reports, ACCBR, seed, scenarios=("setpoint", "figure_eight"))
    calls = _one_seed_programs(monkeypatch, lambda cells: None)
    sweep = tmp_path / "sweep"
    overrides = [*TEAM3, "ablation.seeds=3", f"ablation.reuse_from={reports}",
                 "train.microbatches=2"]
    records = run_cell(compose_config(overrides), sweep / "team=n3,seed=0", COMMAND, [])
    assert calls == [("train", [1]), ("evaluate", [1])]
    assert [r["outcome"] for r in records] == ["reused", "trained", "reused"]
    for seed in (0, 2):
        cell = sweep / f"team=n3,seed={seed}"
        info = layout.read_json(cell / layout.CELL_FILE)
        assert info["ablation"] == "team_size" and info["seed"] == seed
        assert info[shared.REUSED_FROM] == f"action_space/cells/{SOURCE.format(seed)}"
        saved = OmegaConf.load(cell / layout.CONFIG_FILE)
        assert saved.ablation.name == "team_size" and saved.seed == seed
        assert saved.train.microbatches == 1  # as it was trained
        assert sorted(p.name for p in (cell / "eval" / "gazebo_like").iterdir()) == ["setpoint"]
        assert (cell / layout.COMMAND_FILE).read_text().startswith(
            "python -m multilift.run +ablation=action_space")
        assert layout.cell_state(cell, "gazebo_like", ["setpoint"]) == layout.DONE
    rerun = run_cell(compose_config(overrides), sweep / "team=n3,seed=0", COMMAND, [])
    assert [r["outcome"] for r in rerun][::2] == ["skipped (done)"] * 2
    assert rerun[0][shared.REUSED_FROM] == f"action_space/cells/{SOURCE.format(0)}"
    calls.clear()
    run_cell(compose_config([*TEAM3, "ablation.seeds=1", "ablation.reuse_from=null"]),
             tmp_path / "off" / "team=n3,seed=0", COMMAND, [])
    assert calls == [("train", [0]), ("evaluate", [0])]


def test_a_sweep_folder_beside_the_jobs_is_searched_too(tmp_path, monkeypatch):
    """Sweeps run in turn on one machine (runs/ablations/<ablation>/): a cell an earlier sweep
    finished is found there before its report is rebuilt, and named where its report will
    keep it; a folder not named for an ablation is not searched."""
    made = _committed(tmp_path / "reports", ACCBR)
    sweeps = tmp_path / "runs" / "ablations"
    (sweeps / "action_space").mkdir(parents=True)
    made.rename(sweeps / "action_space" / made.name)
    (sweeps / "elsewhere").mkdir()
    _committed(tmp_path / "stray", ACCBR, seed=1).rename(sweeps / "elsewhere" / "x,seed=1")
    _one_seed_programs(monkeypatch, lambda cells: None)
    overrides = [*TEAM3, "ablation.seeds=2", f"ablation.reuse_from={tmp_path / 'none'}"]
    records = run_cell(compose_config(overrides), sweeps / "team_size" / "team=n3,seed=0",
                       COMMAND, [])
    assert [r["outcome"] for r in records] == ["reused", "trained"]
    assert records[0][shared.REUSED_FROM] == f"action_space/cells/{SOURCE.format(0)}"


def test_the_table_names_the_copied_cells_and_their_source():
    rows = pd.DataFrame({"cell": ["3", "3", "4"], "seed": [0, 1, 0],
                         "reused_from": ["action_space/cells/a,seed=0",
                                         "action_space/cells/a,seed=1", ""]})
    assert _reused_lines(rows) == [
        "- cell 3 (seeds 0, 1): the same training and evaluation as `action_space/cells/a` "
        "(the same seeds), copied from there, not trained again"]
    assert _reused_lines(rows.iloc[2:]) == []


def test_extra_scenarios_are_evaluated_and_their_failure_fails_no_cell(tmp_path, monkeypatch):
    """`ablation.extra_scenarios` (for another ablation that copies the cell): evaluated after
    the cell's own scenarios, kept beside them; one that fails is said and dropped, and the
    cell stays done for its own."""
    from multilift.ablation import cell as cell_module

    evaluated = []

    def batch(setups):
        for cell_dir, spec, scenario in setups:
            if scenario == "figure_eight":
                raise RuntimeError("boom")
            evaluated.append(scenario)
            folder = layout.eval_dir(cell_dir, spec.eval, scenario)
            folder.mkdir(parents=True)
            layout.write_json(folder / layout.SUMMARY_FILE, {})

    monkeypatch.setattr(cell_module, "cell_eval_setup", lambda c, spec, s: (c, spec, s))
    monkeypatch.setattr(cell_module, "evaluate_batch", batch)
    node = _resolved([*ACCBR, "ablation.extra_scenarios=[random_goals,figure_eight,setpoint]"]
                     )["ablation"]
    spec = ablation_config(node, layout.CONF_DIR)
    assert spec.evaluated == ("setpoint", "random_goals", "figure_eight")
    cell = tmp_path / "cell"
    cell.mkdir()
    layout.write_json(cell / layout.SUMMARY_FILE, {})
    outcomes, _ = cell_module._evaluate({0: cell}, spec, {0: layout.NEW}, {0: {}})
    assert evaluated == ["setpoint", "random_goals"] and outcomes == {0: "trained"}
    assert not (cell / layout.FAILED_FILE).exists()
    assert layout.cell_state(cell, "gazebo_like", ["random_goals"]) == layout.DONE
    with pytest.raises(ValueError, match=r"ablation.extra_scenarios: 'nowhere' is not one of"):
        ablation_config({**node, "extra_scenarios": ["nowhere"]}, layout.CONF_DIR)
    with pytest.raises(ValueError, match=r"ablation.extra_scenarios='random_goals' must be a "
                                         r"list of strings"):
        ablation_config({**node, "extra_scenarios": "random_goals"}, layout.CONF_DIR)
    with pytest.raises(ValueError, match=r"ablation.reuse_from=3 must be a string or null"):
        ablation_config({**node, "reuse_from": 3}, layout.CONF_DIR)
