"""`python -m multilift.report` on synthetic sweeps: the numbers in the tables, every figure."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from omegaconf import OmegaConf

from multilift.envs.revision import TASK_REVISION
from multilift.eval import metrics as m
from multilift.markdown import unpadded
from multilift.pipeline import layout
from multilift.report import figures, results
from multilift.report.__main__ import main as report_main
from multilift.report.ablation import REPORTS
from tests.report.synthetic import make_cell, make_evaluation, run

CONF = Path(__file__).resolve().parents[2] / "conf" / "ablation"
HELD = {m.FINAL_POS_ERR: 0.2, m.FINAL_ATT_ERR: 10.0, m.SURVIVAL: 1.0, m.RETURN: 5.0}


def test_action_space_table_pools_runs_and_seeds_beside_the_paper_and_rebuilds(tmp_path,
                                                                            monkeypatch):
    titles = []  # every figure's title, as drawn
    monkeypatch.setattr(figures, "fitted", lambda title, width: titles.append(title) or title)
    sweep = tmp_path / "sweep"
    make_cell(sweep, "action_space", "accbr", 0, {"setpoint": [run(0.1, 10), run(0.3, 30)]},
              held_out=HELD)
    make_cell(sweep, "action_space", "accbr", 1, {"setpoint": [run(0.5, 50)]},
              held_out={**HELD, m.FINAL_POS_ERR: 0.4, m.SURVIVAL: 0.5})
    make_cell(sweep, "action_space", "vel", 0,
              {"setpoint": [run(0.2, 20, crashed=1.0), run(0.2, 20)]}, held_out=HELD)
    make_cell(sweep, "action_space", "ctbr", 0, {"setpoint": []}, error="diverged at iteration 3")
    (sweep / "action_space=accbr,seed=0" / "run.log").write_text("training step ready\n")
    (sweep / "action_space=accbr,seed=0" / "checkpoints").mkdir()
    (sweep / "action_space=accbr,seed=0" / "checkpoints" / "state").write_text("big")
    resumed = sweep / "action_space=accbr,seed=1" / "command.txt"  # a resumed cell: two launches
    resumed.write_text(resumed.read_text() + "python -m multilift.run +ablation=action_space x=1\n")
    with open(resumed.parent / "hardware.txt", "a") as launches:  # relaunched elsewhere
        launches.write("GPU: W\n")
    report_main([str(sweep), "--out", str(tmp_path / "reports")])
    out = tmp_path / "reports" / "action_space"
    kept = out / "cells" / "action_space=accbr,seed=0"  # the log travels, checkpoints do not
    assert (kept / "run.log").read_text() == "training step ready\n"
    assert not (kept / "checkpoints").exists() and (kept / layout.SUMMARY_FILE).exists()
    table = pd.read_csv(out / "table.csv").set_index("cell")
    assert list(table.index) == ["accbr", "ctbr", "acc", "vel"]  # the paper's order
    assert table.loc["acc", "seeds"] == 0  # not run: a row all the same
    accbr = table.loc["accbr"]
    assert accbr["setpoint/eval/pos_rmse_m"] == pytest.approx(0.3)
    assert accbr["setpoint/eval/pos_rmse_m_std"] == pytest.approx(np.std([0.1, 0.3, 0.5]))
    assert accbr["setpoint/eval/pos_rmse_m_n"] == 3
    assert accbr[f"held_out/{m.FINAL_POS_ERR}"] == pytest.approx(0.3)
    assert accbr[f"held_out/{m.SURVIVAL}_std"] == pytest.approx(0.25)
    assert accbr["paper/setpoint/pos_rmse_m"] == pytest.approx(0.64)
    assert table.loc["vel", "setpoint/eval/crashed"] == pytest.approx(0.5)
    assert table.loc["ctbr", "seeds_failed"] == 1 and table.loc["ctbr", "seeds_done"] == 0
    assert "diverged at iteration 3" in table.loc["ctbr", "errors"]
    text = (out / "table.md").read_text()
    rows = {line.split("|")[1].strip(): line for line in text.splitlines()
            if line.startswith("| ") and not line.startswith("| action space")}
    assert "0.30 ± 0.16 m / 30.0 ± 16.3 deg" in rows["accbr"]
    assert "0.64 m / 33.87 deg" in rows["accbr"]
    assert "**failed**" in rows["ctbr"] and "cannot take off" in rows["ctbr"]
    assert "50 %" in rows["vel"] and "hazardous oscillation" in rows["vel"]
    # Every launch's machine, each once, though two cells share GPU: X.
    assert "- trained on: GPU: X, GPU: W\n" in text and "evaluated on: CPU: Y" in text
    assert table.loc["accbr", "trained_on"] == "GPU: X + GPU: W"
    assert [line for line in text.splitlines() if line.startswith("- command:")] == [
        "- command: `python -m multilift.run +ablation=action_space`",
        "- command: `python -m multilift.run +ablation=action_space x=1`"]
    for name in ("training_curves.png", "error_vs_time_setpoint.png"):
        assert (out / name).stat().st_size > 5000, name
    # Each figure names its machines and the commands behind it, as the table does.
    assert len(titles) == 2 and all(
        "trained on GPU: X + GPU: W; evaluated on CPU: Y\n"
        "cells of `python -m multilift.run +ablation=action_space` and 1 more (table.md); "
        "drawn by `python -m multilift.report` (make report)" in t for t in titles), titles
    assert "## Reading" not in text
    before = (out / "table.csv").read_text()
    (out / "notes.md").write_text("CTBR agrees with the paper.\n")  # by hand, kept
    report_main([str(out / "cells"), "--out", str(tmp_path / "reports")])  # `make report`
    assert (out / "table.csv").read_text() == before
    text = (out / "table.md").read_text()
    assert text.endswith("## Reading (notes.md, by hand)\n\nCTBR agrees with the paper.\n")


def _expected_figures(name: str, scenarios: list[str]) -> list[str]:
    files = {"training_curves": ["training_curves.png"], "test_reward": ["test_reward.png"],
             "figure_eight": ["figure_eight.png"],
             "error_vs_time": [f"error_vs_time_{s}.png" for s in scenarios if s != "figure_eight"]}
    return [f for fig in REPORTS[name].figures for f in files[fig]]


@pytest.mark.parametrize("name", sorted(REPORTS))
def test_every_ablation_report_writes_its_figures(name, tmp_path):
    ablation = OmegaConf.load(CONF / f"{name}.yaml").ablation
    scenarios = list(ablation.scenarios)
    cells = {"action_space": ["accbr", "vel"], "observation": ["full", "partial"],
             "critic": ["centralized", "local"], "history": ["10", "3"],
             "team_size": ["4", "3"]}[name]
    sweep = tmp_path / "sweep"
    for i, cell in enumerate(cells):
        runs = {s: [run(0.1 * (i + 1), 5.0, ret=2.0 + i), run(0.2, 6.0, crashed=1.0)]
                for s in scenarios}
        make_cell(sweep, name, cell, 0, runs, returns=(0.0, 1.0 + i, 3.0), held_out=HELD)
    make_cell(sweep, name, "failing", 0, {s: [] for s in scenarios}, error="bad override")
    reports = tmp_path / "reports"
    report_main([str(sweep), "--out", str(reports)])
    out = reports / name
    for file in _expected_figures(name, scenarios):
        assert (out / file).stat().st_size > 5000, file
    table = pd.read_csv(out / "table.csv").set_index("cell")
    # Every cell of the sweep in the paper's (or numeric) order, then the unknown one.
    assert list(table.index) == [*REPORTS[name].order, "failing"]
    not_run = [c for c in REPORTS[name].order if c not in cells]
    assert (table.loc[not_run, "seeds"] == 0).all()
    rows = {line.split("|")[1].strip(): line for line in unpadded((out / "table.md").read_text())
            .splitlines() if line.startswith("| ")}
    assert all("| not run |" in rows[c] for c in not_run)
    assert "not run" not in rows[cells[0]]
    for s in scenarios:
        assert table.loc[cells[1], f"{s}/eval/pos_rmse_m"] == pytest.approx(0.2)
        assert table.loc[cells[1], f"{s}/{m.CRASHED}"] == pytest.approx(0.5)
    assert "**failed**: ValueError: bad override" in (out / "table.md").read_text()


def test_importing_the_report_does_not_import_jax():
    code = ("import sys, multilift.report.__main__, multilift.report.ablation; "
            "sys.exit(any(n == 'jax' or n.startswith('jax.') for n in sys.modules))")
    root = Path(__file__).resolve().parents[2]
    assert subprocess.run([sys.executable, "-c", code], cwd=root).returncode == 0


def test_pooled_series_equals_statistics_over_all_repetitions_of_all_seeds():
    from multilift.eval.timeseries import error_series
    from multilift.report.figures import pooled_series
    from tests.report.synthetic import scenario_series

    rng = np.random.default_rng(0)
    frames, errors = [], []
    for seed in range(2):
        series = scenario_series(0.0, steps=4, repetitions=3)
        series["load_pos"][..., 2] -= rng.uniform(0.1, 1.0, (3, 4))  # random heights below goal
        errors.append(series["goal_pos"][..., 2] - series["load_pos"][..., 2])
        frames.append(error_series(series, stride=1).assign(cell="a", seed=seed))
    pooled = pooled_series(pd.concat(frames), "pos_err_m")
    every = np.concatenate(errors)  # [6, T]
    assert pooled["mean"].to_numpy() == pytest.approx(every.mean(0))
    assert pooled["std"].to_numpy() == pytest.approx(every.std(0))
    assert pooled["alive"].tolist() == [1.0] * 4


def _rows(text: str) -> dict[str, list[str]]:
    """The cells of each markdown table line of table.md, by its first cell."""
    rows = [[c.strip() for c in line.strip().strip("|").split("|")] for line in text.splitlines()
            if line.startswith("| ")]
    return {row[0]: row for row in rows}


def test_baselines_are_rows_with_their_numbers_on_the_tables_scenarios(tmp_path):
    sweep, task = tmp_path / "sweep", tmp_path / "task"
    make_cell(sweep, "team_size", "3", 0, {"setpoint": [run(0.3, 30)]}, held_out=HELD)
    make_cell(sweep, "team_size", "4", 0, {"setpoint": [run(0.5, 50)]}, held_out=HELD)
    task.mkdir()
    (task / "config.yaml").write_text("team:\n  num_mavs: 3\n")
    geo, nmpc = tmp_path / "geo", tmp_path / "nmpc"
    make_evaluation(geo, "setpoint", [run(0.1, 10), run(0.3, 20, crashed=1.0)], task)
    make_evaluation(geo, "hover", [run(0.9, 90)], task)  # not a scenario of the table
    make_evaluation(nmpc, "hover", [run(0.2, 2)], task)
    report_main([str(sweep), "--out", str(tmp_path / "reports"),
                 "--baseline", f"geometric={geo}", "--baseline", f"nmpc={nmpc}"])
    out = tmp_path / "reports" / "team_size"
    table = pd.read_csv(out / "table.csv").set_index("cell")
    assert list(table.index) == ["3", "4", "5", "6", "baseline: geometric"]  # nmpc: no row
    geometric = table.loc["baseline: geometric"]
    # An RMSE is the survivors' (whole scenario): the crashed repetition has none.
    assert geometric["setpoint/eval/pos_rmse_m"] == pytest.approx(0.1)
    assert geometric["setpoint/eval/pos_rmse_m_n"] == 1
    assert geometric[f"setpoint/{m.CRASH_TIME}"] == pytest.approx(4.0)
    assert geometric[f"setpoint/{m.CRASHED}"] == pytest.approx(0.5)
    assert geometric["num_mavs"] == 3 and geometric["evaluated_on"] == "CPU: Z"
    assert table.loc["4", "setpoint/eval/pos_rmse_m"] == pytest.approx(0.5)  # cells untouched
    assert not any(c.startswith("hover/") for c in table.columns)
    text = (out / "table.md").read_text()
    row, header = _rows(text)["baseline: geometric (N = 3)"], _rows(text)["MAVs"]
    assert (row[header.index("setpoint: pos / att RMSE (whole scenario)")]
            == "0.10 m / 10.0 deg (1 survivors; 1 crashed at t = 4.0 s)")
    assert row[header.index("setpoint: crash rate")] == "50 ± 50 %"
    assert row[header.index("setpoint: paper")] == "—"
    assert row[header.index("held-out survival")] == "—"
    assert f"baseline geometric: `{geo}` (N = 3; repetitions: setpoint 2; " in text
    assert f"baseline nmpc: `{nmpc}` (not run on: setpoint)" in text


def test_a_baseline_under_other_perturbations_is_left_out(tmp_path):
    sweep = tmp_path / "sweep"
    cell = make_cell(sweep, "critic", "local", 0, {"setpoint": [run(0.3, 30)]}, held_out=HELD)
    summary = cell / "eval" / "gazebo_like" / "setpoint" / "summary.json"
    wind = {"wind_mean_m_s": [0.5, 0.0, 0.0]}
    summary.write_text(json.dumps({**json.loads(summary.read_text()), "perturbations": wind}))
    same, calm = tmp_path / "same", tmp_path / "calm"
    make_evaluation(same, "setpoint", [run(0.1, 10)], perturbations=wind)
    make_evaluation(calm, "setpoint", [run(0.1, 10)], perturbations={"wind_mean_m_s": [0, 0, 0]})
    report_main([str(sweep), "--out", str(tmp_path / "reports"),
                 "--baseline", f"same={same}", "--baseline", f"calm={calm}"])
    out = tmp_path / "reports" / "critic"
    table = pd.read_csv(out / "table.csv").set_index("cell")
    assert list(table.index) == ["centralized", "local", "baseline: same"]
    assert table.loc["baseline: same", "setpoint/eval/pos_rmse_m"] == pytest.approx(0.1)
    assert "left out on setpoint: evaluated under other perturbations" in (
        out / "table.md").read_text()


def test_cells_of_an_older_task_revision_are_marked_as_old_definitions(tmp_path):
    sweep = tmp_path / "sweep"
    made = make_cell(sweep, "critic", "centralized", 0, {"setpoint": [run(0.1, 10)]},
                     held_out=HELD)
    with (made / "config.yaml").open("a") as config:
        config.write("train:\n  deterministic: true\n  critic_samples: per_state\n")
    make_cell(sweep, "critic", "local", 0, {"setpoint": [run(0.2, 20)]}, held_out=HELD,
              task_revision=None)  # trained before revisions were recorded: revision 1
    report_main([str(sweep), "--out", str(tmp_path / "reports")])
    out = tmp_path / "reports" / "critic"
    rows = {line.split("|")[1].strip(): line for line in (out / "table.md").read_text()
            .splitlines() if line.startswith("| ") and not line.startswith("| critic")}
    assert "old definitions (task revision 1)" in rows["local"]
    assert "old definitions" not in rows["centralized"]
    table = pd.read_csv(out / "table.csv").set_index("cell")
    assert str(table.loc["local", "task_revisions"]) == "1"
    assert str(table.loc["centralized", "task_revisions"]) == str(TASK_REVISION)
    text = (out / "table.md").read_text()
    assert "- XLA deterministic ops (`train.deterministic`): on for 1 of 2 seed runs" in text
    assert ("- critic samples (`train.critic_samples`): per_agent for 1 of 2 seed runs, "
            "per_state for 1 of 2 seed runs") in text


def test_seeds_of_the_sweep_without_a_folder_count_as_not_run(tmp_path):
    """Two finished seeds of a 3-seed sweep (the third left on the machine that trains it) read
    "2/3, 1 not run", not "2/2"."""
    sweep = tmp_path / "sweep"
    for seed in (0, 1):
        make_cell(sweep, "critic", "local", seed, {"setpoint": [run(0.2, 20)]}, held_out=HELD,
                  seeds_asked=3)
    for seed in (0, 1, 2):
        make_cell(sweep, "critic", "centralized", seed, {"setpoint": [run(0.1, 10)]},
                  held_out=HELD, seeds_asked=3)
    report_main([str(sweep), "--out", str(tmp_path / "reports")])
    rows = {line.split("|")[1].strip(): line.split("|")[2].strip() for line in
            (tmp_path / "reports" / "critic" / "table.md").read_text().splitlines()
            if line.startswith("| ") and not line.startswith("| critic")}
    assert rows["local"] == "2/3, 1 not run"
    assert rows["centralized"] == "3/3"


def test_a_new_sweep_replaces_the_committed_cells_of_an_older_revision(tmp_path):
    """The report's cells/ holds exactly the table's cells: one of an older task revision,
    left out of the new sweep (multilift.ablation.seed_sweep), does not survive its report."""
    old = tmp_path / "old"
    for cell in ("centralized", "local"):
        make_cell(old, "critic", cell, 1, {"setpoint": [run(0.5, 50)]}, held_out=HELD,
                  task_revision=None)
    report_main([str(old), "--out", str(tmp_path / "reports")])
    cells = tmp_path / "reports" / "critic" / "cells"
    assert sorted(p.name for p in cells.iterdir()) == [
        "critic=centralized,seed=1", "critic=local,seed=1"]
    new = tmp_path / "new"
    make_cell(new, "critic", "centralized", 0, {"setpoint": [run(0.1, 10)]}, held_out=HELD)
    report_main([str(new), "--out", str(tmp_path / "reports")])
    assert [p.name for p in cells.iterdir()] == ["critic=centralized,seed=0"]
    table = pd.read_csv(tmp_path / "reports" / "critic" / "table.csv").set_index("cell")
    assert table.loc["local", "seeds"] == 0  # not run: no longer the old cell's numbers
    report_main([str(cells), "--out", str(tmp_path / "reports")])  # `make report` keeps them
    assert [p.name for p in cells.iterdir()] == ["critic=centralized,seed=0"]


def test_training_curves_carry_the_return_summed_over_the_team(tmp_path):
    sweep = tmp_path / "sweep"
    make_cell(sweep, "team_size", "4", 0, returns=(1.0, 2.0), num_mavs=4)
    make_cell(sweep, "team_size", "3", 0, returns=(1.0, 2.0), num_mavs=3)
    rows = results.cell_rows(sorted(sweep.iterdir()))
    curves = results.learning_curves(rows).set_index(["cell", "charts/env_steps"])
    assert curves.loc[("4", 2000), results.TEAM_RETURN] == pytest.approx(8.0)
    assert curves.loc[("3", 1000), results.TEAM_RETURN] == pytest.approx(3.0)
    assert curves.loc[("3", 1000), "episode/return"] == pytest.approx(1.0)
