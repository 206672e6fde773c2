"""Synthetic ablation cells with the files a real cell leaves, and numbers chosen by the test."""

import json
from pathlib import Path

import numpy as np
import pandas as pd

from multilift.envs.revision import REVISION_FILE, TASK_REVISION
from multilift.eval import metrics as m
from multilift.eval.timeseries import TIMESERIES_FILE, write_error_series
from multilift.pipeline import layout

PRESET = "gazebo_like"


def scenario_series(pos_err_m: float, steps: int = 40, repetitions: int = 2,
                    crash_at: int | None = None) -> dict:
    """A rollout-shaped series: the load sits pos_err_m below a goal tracing a circle; the last
    repetition crashes at `crash_at` (alive drops to 0)."""
    t = (np.arange(steps) + 1) * 0.01
    goal = np.stack([np.cos(t), np.sin(t), np.ones_like(t)], -1)
    load = goal - np.array([0.0, 0.0, pos_err_m])
    alive = np.ones((repetitions, steps))
    if crash_at is not None:
        alive[-1, crash_at:] = 0.0
    quat = np.tile([1.0, 0.0, 0.0, 0.0], (repetitions, steps, 1))
    return {"t": t, "load_pos": np.tile(load, (repetitions, 1, 1)),
            "goal_pos": np.tile(goal, (repetitions, 1, 1)), "load_quat": quat,
            "goal_quat": quat, "alive": alive}


def make_cell(root: Path, ablation: str, cell: str, seed: int, scenarios: dict | None = None,
              returns=(0.0, 1.0, 2.0), held_out: dict | None = None, hardware: str = "GPU: X",
              error: str | None = None, num_mavs: int = 3,
              task_revision: int | None = TASK_REVISION, seeds_asked: int | None = None) -> Path:
    """One cell folder under root.

    Args:
      scenarios: {scenario: list of per-repetition metric dicts}; evaluated scenarios.
      returns: the logged episode returns (one training iteration each).
      held_out: summary.json metrics (noise-free held-out evaluation).
      error: make a failed cell (failed.json, nothing trained) with this message.
      task_revision: the task revision it was trained under (None: no record, as cells
        trained before revisions were recorded).
      seeds_asked: the sweep's `ablation.seeds` in its config.yaml (None: not written).
    """
    scenarios = scenarios or {}
    folder = root / f"{ablation}={cell},seed={seed}"
    folder.mkdir(parents=True)
    layout.write_json(folder / layout.CELL_FILE, {
        "ablation": ablation, "cell": cell, "seed": seed, "overrides": [],
        "scenarios": list(scenarios), "eval": PRESET, "outcome": "trained"})
    if error is not None:
        layout.write_json(folder / layout.FAILED_FILE, {
            "stage": "train", "type": "ValueError", "error": error, "traceback": ""})
        return folder
    (folder / layout.CONFIG_FILE).write_text(
        f"seed: 0\nteam:\n  num_mavs: {num_mavs}\n"
        + (f"ablation:\n  seeds: {seeds_asked}\n" if seeds_asked is not None else ""))
    if task_revision is not None:
        (folder / REVISION_FILE).write_text(f"{task_revision}\n")
    (folder / "command.txt").write_text(f"python -m multilift.run +ablation={ablation}\n")
    (folder / layout.HARDWARE_FILE).write_text(hardware + "\n")
    steps = 1000 * (np.arange(len(returns)) + 1)
    pd.DataFrame({"charts/env_steps": steps, "episode/return": returns,
                  "episode/length": np.asarray(returns) * 10}).to_csv(folder / "metrics.csv",
                                                                      index=False)
    layout.write_json(folder / layout.SUMMARY_FILE,
                      {"env_steps": int(steps[-1]), **(held_out or {})})
    (folder / layout.POLICY_DIR).mkdir()  # a trained run exports its actor here
    for scenario, runs in scenarios.items():
        out = layout.eval_dir(folder, PRESET, scenario)
        out.mkdir(parents=True)
        pd.DataFrame(runs).to_csv(out / "metrics.csv", index=False)
        crash = next((i for i, r in enumerate(runs) if r.get(m.CRASHED)), None)
        series = scenario_series(runs[0][m.POS_RMSE], repetitions=len(runs),
                                 crash_at=20 if crash is not None else None)
        write_error_series(series, out / TIMESERIES_FILE)
        (out / layout.SUMMARY_FILE).write_text(json.dumps(
            {"scenario": scenario, "hardware": "CPU: Y", **m.aggregate(runs)}) + "\n")
    return folder


def run(pos: float, att: float, crashed: float = 0.0, ret: float = 1.0) -> dict:
    """One evaluated repetition's metrics row."""
    return {m.POS_RMSE: pos, m.ATT_RMSE: att, m.CRASHED: crashed, m.RETURN: ret,
            m.CRASH_TIME: 4.0 if crashed else float("nan"),
            m.FINAL_POS: pos / 2, m.FINAL_ATT: att / 2, m.OSCILLATION: 0.01,
            m.TIME_TO_TARGET: float("nan")}


def make_evaluation(folder: Path, scenario: str, runs: list[dict], task: Path | None = None,
                    perturbations: dict | None = None) -> Path:
    """`folder/<scenario>/` as `python -m multilift.eval` leaves it (metrics.csv, summary.json)
    for the given per-repetition metric rows; `task` is its `run=` folder."""
    out = folder / scenario
    out.mkdir(parents=True)
    pd.DataFrame(runs).to_csv(out / "metrics.csv", index=False)
    summary = {"scenario": scenario, "run": str(task), "repetitions": len(runs),
               "hardware": "CPU: Z", **m.aggregate(runs), "crash_causes": []}
    if perturbations is not None:
        summary["perturbations"] = perturbations
    (out / layout.SUMMARY_FILE).write_text(json.dumps(summary) + "\n")
    return out
