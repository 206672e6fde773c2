"""The report of a seed set and the headline policy made from it (median seed, others beside)."""

import json
import math
from pathlib import Path

import pandas as pd
import pytest
from scipy import stats

from multilift.eval import metrics as m
from multilift.markdown import unpadded
from multilift.pipeline import layout
from multilift.report.__main__ import main as report_main
from multilift.report.seed_set import SeedSetError, median_seed, publish, seed_rows


def make_seed(root: Path, seed: int, ret: float | None, pos: float = 0.1,
              failed: bool = False) -> Path:
    """seed=<s>/ of a seed set: records, a metrics.csv, a policy and a checkpoint; summary.json
    with held-out numbers when ret is given (finished)."""
    folder = root / layout.SEED_FOLDER.format(seed)
    (folder / "policy").mkdir(parents=True)
    (folder / "policy" / "network.json").write_text("{}")
    (folder / "checkpoints" / "10").mkdir(parents=True)
    (folder / "checkpoints" / "10" / "state").write_text("big")
    (folder / layout.CONFIG_FILE).write_text(f"seed: {seed}\n")
    (folder / "command.txt").write_text("python -m multilift.run seed=[0,1,2]\n")
    (folder / "hardware.txt").write_text("GPU: test\n")
    pd.DataFrame({"charts/env_steps": [1000, 2000], "charts/wall_time_s": [1.0, 2.0],
                  "episode/return": [1.0, 2.0]}).to_csv(folder / layout.METRICS_FILE, index=False)
    (folder / layout.EVAL_DIR / "clean" / "setpoint").mkdir(parents=True)
    (folder / layout.EVAL_DIR / "clean" / "setpoint" / "summary.json").write_text("{}")
    (folder / layout.EVAL_DIR / "clean" / "setpoint" / "rep0.mcap").write_text("log")
    if failed:
        layout.write_json(folder / layout.FAILED_FILE, {"stage": "train", "error": "diverged"})
    elif ret is not None:
        layout.write_json(folder / layout.SUMMARY_FILE, {
            "env_steps": 2000, "wall_time_s": 2.0, m.RETURN: ret, m.FINAL_POS_ERR: pos,
            m.FINAL_ATT_ERR: 10 * pos, m.SURVIVAL: 1.0})
    return folder


def test_the_median_is_the_middle_finished_seed_by_return(tmp_path):
    for seed, ret in ((0, 80.0), (1, 60.0), (2, 70.0)):
        make_seed(tmp_path, seed, ret)
    make_seed(tmp_path, 3, None, failed=True)  # listed, never chosen
    make_seed(tmp_path, 4, None)  # not finished
    rows = seed_rows(tmp_path)
    assert list(rows["status"]) == ["finished"] * 3 + ["failed", "not finished"]
    assert median_seed(rows) == 2  # 60 < 70 < 80
    # An even count: the lower of the two middle ones (seeds 1 and 2 at 60 and 70 -> 1).
    assert median_seed(rows[rows["seed"] != 0]) == 1


def test_no_finished_seed_is_refused_with_the_statuses(tmp_path):
    make_seed(tmp_path, 0, None, failed=True)
    with pytest.raises(SeedSetError, match=r"no seed finished .*\{0: 'failed'\}"):
        median_seed(seed_rows(tmp_path))
    with pytest.raises(SeedSetError, match="no seed folders"):
        seed_rows(tmp_path / "seed=0")


def test_publish_copies_the_median_seed_and_the_others_numbers(tmp_path):
    run, dest = tmp_path / "runs" / "paper3", tmp_path / "reports" / "headline"
    for seed, ret, pos in ((0, 80.0, 0.04), (1, 60.0, 0.10), (2, 70.0, 0.07)):
        make_seed(run, seed, ret, pos)
    (dest / "stale").mkdir(parents=True)  # replaced, not merged
    publish(run, dest)
    assert not (dest / "stale").exists()
    assert json.loads((dest / "summary.json").read_text())[m.RETURN] == 70.0  # seed 2
    assert (dest / "policy" / "network.json").exists() and not (dest / "checkpoints").exists()
    assert (dest / "eval" / "clean" / "setpoint" / "summary.json").exists()
    assert not (dest / "eval" / "clean" / "setpoint" / "rep0.mcap").exists()
    others = dest / "seeds"
    assert sorted(p.name for p in others.iterdir()) == ["seed=0", "seed=1"]
    assert (others / "seed=0" / "summary.json").exists()
    assert not (others / "seed=0" / "policy").exists()  # numbers only, no weights
    assert json.loads((dest / "seed_set.json").read_text())["committed_seed"] == 2
    text = unpadded((dest / "seeds.md").read_text())
    half = stats.t.ppf(0.975, 2) * pd.Series([0.04, 0.10, 0.07]).std() / math.sqrt(3)
    assert f"| mean [95 % t-interval] (n = 3 finished) |  |  | 0.070 [{0.07 - half:.3f}, " \
           f"{0.07 + half:.3f}] |" in text
    assert "| **2** (committed: median by eval/return) | finished | 2,000 | 0.070 | 0.7 | 100 " \
           "| 70.0 |" in text
    table = pd.read_csv(dest / "seeds.csv")
    assert list(table.loc[table["committed"], "seed"]) == [2]
    curves = pd.read_csv(dest / "seeds_learning_curves.csv")
    assert sorted(curves["run"].unique()) == ["seed=0", "seed=1", "seed=2"]


def test_the_report_command_reports_a_seed_set_and_publishes_it(tmp_path):
    run = tmp_path / "set"
    for seed, ret in ((0, 1.0), (1, 3.0), (2, 2.0)):
        make_seed(run, seed, ret)
    written = report_main([str(run)])
    assert run / "seeds.md" in written and (run / "seeds_learning_curves.png").exists()
    report_main([str(run), "--publish", str(tmp_path / "out")])
    assert json.loads((tmp_path / "out" / "seed_set.json").read_text())["committed_seed"] == 2
    with pytest.raises(SystemExit):
        report_main([str(run / "seed=0"), "--publish", str(tmp_path / "x")])  # not a set
    with pytest.raises(SystemExit, match="inside the seed set"):
        report_main([str(run), "--publish", str(run / "seed=1")])
