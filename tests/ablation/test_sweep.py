"""A tiny ablation sweep through the real entry point: one configuration's two seed cells train
as one program and are evaluated, the other's are forced to fail (an invalid override) and are
recorded, so the sweep exits non-zero; the report builds; a rerun skips them all."""

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
from omegaconf import OmegaConf

from multilift.eval import metrics as m
from multilift.pipeline import layout
from multilift.report.__main__ import main as report_main

ROOT = Path(__file__).resolve().parents[2]
# history=0 passes composition but not validation: that cell must fail and the other finish.
TINY_SWEEP = ["+ablation=history", "history=1,0", "ablation.seeds=2", "train=tiny",
              "ablation.budget_env_steps=64", "ablation.repetitions=1",
              "ablation.scenario_duration_s=0.1", "evaluation.episodes=1", "episode_s=0.1"]


def _sweep(sweep_dir: Path) -> str:
    env = {**os.environ, "JAX_DISABLE_MOST_OPTIMIZATIONS": "1"}  # tiny shapes: compile fast
    proc = subprocess.run([sys.executable, "-m", "multilift.run", *TINY_SWEEP,
                           f"hydra.sweep.dir={sweep_dir}"], capture_output=True, text=True,
                          timeout=900, cwd=ROOT, env=env)
    # The H = 0 cells (both seeds) fail, the others run, and the sweep then exits non-zero
    # naming them.
    assert proc.returncode == 1, proc.stderr[-4000:]
    assert "2 of 4 cells" in proc.stderr and "history=0" in proc.stderr, proc.stderr[-4000:]
    return proc.stdout


def _cells(sweep_dir: Path) -> dict[tuple[str, int], Path]:
    """{(cell value, seed): cell folder}."""
    records = {c: layout.read_json(c / layout.CELL_FILE) for c in layout.find_cells(sweep_dir)}
    return {(r["cell"], r["seed"]): c for c, r in records.items()}


def _copied_cells(sweep, tmp_path: Path) -> tuple[Path, list[Path]]:
    """A copy of the fixture's sweep folder, and its two finished seed cells of H = 1 in the
    copy (a killed job interrupts both; reports/ keeps no weights for either)."""
    sweep_dir = tmp_path / "history"
    shutil.copytree(sweep[0], sweep_dir)
    return sweep_dir, [_cells(sweep_dir)["1", s] for s in (0, 1)]


def _metrics(cell: Path) -> pd.DataFrame:
    """The cell's metrics.csv without its timing columns (which differ between runs)."""
    return pd.read_csv(cell / "metrics.csv").drop(columns=["charts/sps", "charts/wall_time_s"])


def _check_timing(done: list[Path], failed: list[Path]) -> None:
    """timing.json of one job's seed cells: one training shared by both, of which its XLA
    compiles, the seeds' evaluation per scenario (one program for both), and the job's wall
    time around them."""
    runs = [layout.read_json(cell / layout.TIMING_FILE)["runs"] for cell in done]
    assert [len(r) for r in runs] == [1, 1]
    first, second = (r[0] for r in runs)
    for key in ("started", "job", "train_wall_s", "train_compile_s", "job_wall_s"):
        assert first[key] == second[key], key  # the job's, shared
    assert first["job"] == done[0].name and first["seeds_in_program"] == 2
    assert first["outcome"] == "trained" and first["train_programs"] > 0
    assert first["train_wall_s"] >= first["train_compile_s"] + first["train_cache_load_s"] > 0
    assert 0 < first["train_trace_s"] < first["train_wall_s"]
    assert 0 < first["train_lower_s"] < first["train_wall_s"]
    assert first["eval"] == second["eval"]  # both seeds' policies in one evaluation program
    for record in (first, second):
        (scenario,) = record["eval"].values()
        assert set(record["eval"]) == {"random_goals"} and scenario["shared_by"] == 2
        assert scenario["wall_s"] >= scenario["compile_s"] + scenario["cache_load_s"] >= 0
        assert 0 < scenario["trace_s"] < scenario["wall_s"]
        cell = record["cell"]
        assert cell["train_s"] == pytest.approx(record["train_wall_s"] / 2)
        assert cell["eval_s"] == pytest.approx(scenario["wall_s"] / 2)
        assert cell["total_s"] == pytest.approx(cell["train_s"] + cell["eval_s"])
    evaluation = first["eval"]["random_goals"]
    assert evaluation["compile_s"] > 0  # the batched rollout compiles once
    # The job: its training, then the seeds' one evaluation, and little else.
    assert first["train_wall_s"] + evaluation["wall_s"] <= first["job_wall_s"]
    assert first["job_wall_s"] == pytest.approx(first["train_wall_s"] + evaluation["wall_s"],
                                                rel=0.05)
    for cell in failed:  # the configuration failed in training: no evaluation
        (record,) = layout.read_json(cell / layout.TIMING_FILE)["runs"]
        assert record["outcome"] == "failed" and record["eval"] == {}


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    sweep_dir = tmp_path_factory.mktemp("sweep") / "history"
    return sweep_dir, _sweep(sweep_dir)


def test_tiny_sweep_trains_evaluates_records_the_failure_reports_and_skips_on_rerun(sweep,
                                                                                  tmp_path):
    sweep_dir, stdout = sweep
    cells = _cells(sweep_dir)
    assert set(cells) == {("1", 0), ("1", 1), ("0", 0), ("0", 1)}
    assert cells["1", 1].name == cells["1", 0].name.replace(",seed=0", ",seed=1")
    assert cells["1", 1].parent == sweep_dir and cells["1", 1].name.endswith(",seed=1")
    for seed in (0, 1):
        done, failed = cells["1", seed], cells["0", seed]
        evaluated = layout.eval_dir(done, "gazebo_like", "random_goals")
        for name in ("summary.json", "hardware.txt", "metrics.csv", "policy/network.json"):
            assert (done / name).exists(), name
        for name in ("summary.json", "metrics.csv", "timeseries.csv"):
            assert (evaluated / name).exists(), name
        assert layout.read_json(done / layout.CELL_FILE)["outcome"] == "trained"
        assert OmegaConf.load(done / "config.yaml").seed == seed
        failure = layout.read_json(failed / layout.FAILED_FILE)
        assert failure["stage"] == "train" and "history=0" in failure["error"]
        assert not (failed / layout.SUMMARY_FILE).exists()
    _check_timing([cells["1", s] for s in (0, 1)], [cells["0", s] for s in (0, 1)])
    # One program, two seeds: their training differs (own keys) but shares the iterations.
    first, second = (_metrics(cells["1", s]) for s in (0, 1))
    assert len(first) == len(second) and not first.equals(second)
    assert "repetitions of 2 policies as one program" in stdout, stdout
    # Progress as each job starts: one job per cell value, its seeds trained together.
    for k, value in ((1, "1"), (2, "0")):
        assert re.search(rf"cell {k} of 2: \S*history={value}\S*, seeds 0-1\n", stdout), stdout
    status = stdout.split("sweep status", 1)[1].splitlines()
    assert any(done.name in line and " done " in line for line in status)
    assert any(failed.name in line and " failed " in line for line in status)
    assert "4 cells in" in status[-1] and (sweep_dir / "status.txt").exists()

    report_main([str(sweep_dir), "--out", str(tmp_path)])
    out = tmp_path / "history"
    table = pd.read_csv(out / "table.csv").set_index("cell")
    scored = [json.loads((layout.eval_dir(cells["1", s], "gazebo_like", "random_goals")
                          / "summary.json").read_text())[m.POS_RMSE] for s in (0, 1)]
    assert table.loc[1, f"random_goals/{m.POS_RMSE}"] == pytest.approx(sum(scored) / 2)
    assert table.loc[0, "seeds_failed"] == 2
    assert table.loc[1, "time/cells"] == 2 and 0 < table.loc[1, "time/compile_eval_share"] < 1
    assert (out / "cells" / cells["1", 0].name / layout.TIMING_FILE).exists()
    assert "**failed**" in (out / "table.md").read_text()
    for name in ("training_curves.png", "test_reward.png", "error_vs_time_random_goals.png"):
        assert (out / name).stat().st_size > 5000, name

    # Rerunning the same command skips the finished and the failed cell (one test, so that
    # xdist does not run the sweep fixture on two workers).
    done, failed = cells["1", 0], cells["0", 1]
    stamp = (done / layout.SUMMARY_FILE).stat().st_mtime_ns
    _sweep(sweep_dir)
    assert layout.read_json(done / layout.CELL_FILE)["outcome"] == "skipped (done)"
    assert layout.read_json(failed / layout.CELL_FILE)["outcome"].startswith(
        "skipped (failed before")
    assert (done / layout.SUMMARY_FILE).stat().st_mtime_ns == stamp
    assert len(layout.read_json(done / layout.TIMING_FILE)["runs"]) == 1  # skipped: no run


@pytest.mark.slow
def test_an_interrupted_cell_resumes_from_its_checkpoint(sweep, tmp_path):
    """Killed after the checkpoint of iteration 1 of 2: the rerun trains iteration 2 of both
    seeds from it (the same metrics as uninterrupted, on the CPU), then evaluates. (One seed
    resumed alone runs a one-seed program: equal to rounding only, tests/pipeline/test_seeds.py.)"""
    sweep_dir, cells = _copied_cells(sweep, tmp_path)
    uninterrupted = [_metrics(cell) for cell in cells]
    for cell in cells:
        assert layout.latest_checkpoint(cell) == 2
        shutil.rmtree(cell / layout.CHECKPOINT_DIR / "2")
        (cell / layout.SUMMARY_FILE).unlink()
        shutil.rmtree(cell / "eval")
    _sweep(sweep_dir)
    for cell, before in zip(cells, uninterrupted, strict=True):
        assert layout.read_json(cell / layout.CELL_FILE)["outcome"] == "resumed"
        runs = layout.read_json(cell / layout.TIMING_FILE)["runs"]
        assert [r["outcome"] for r in runs] == ["trained", "resumed"]  # the history kept
        assert layout.cell_state(cell, "gazebo_like", ["random_goals"]) == layout.DONE
        pd.testing.assert_frame_equal(_metrics(cell), before)  # the same two-seed program


@pytest.mark.slow
def test_a_trained_cell_without_its_policy_trains_again(sweep, tmp_path):
    """A cell as reports/ keeps it (no weights, no checkpoints) with an evaluation missing: the
    rerun trains it again from scratch (the same metrics, on the CPU) and evaluates it, instead
    of failing the evaluation on every rerun."""
    sweep_dir, cells = _copied_cells(sweep, tmp_path)
    trained = [_metrics(cell) for cell in cells]
    for cell in cells:
        for folder in (layout.POLICY_DIR, layout.CHECKPOINT_DIR, "eval"):
            shutil.rmtree(cell / folder)
    _sweep(sweep_dir)
    for cell, before in zip(cells, trained, strict=True):
        assert not (cell / layout.FAILED_FILE).exists()
        assert layout.cell_state(cell, "gazebo_like", ["random_goals"]) == layout.DONE
        assert (cell / layout.POLICY_DIR / "network.json").exists()
        pd.testing.assert_frame_equal(_metrics(cell), before)
