"""Figures of several runs' training curves (multilift.report.curves)."""

import pandas as pd

from multilift.report.curves import commands_of, compare_curves, run_labels


def test_labels_keep_only_the_parts_that_differ():
    names = ["action_space=accbr,train.network_dtype=bfloat16,seed=0",
             "action_space=ctbr,train.network_dtype=bfloat16,seed=0",
             "action_space=ctbr,train.network_dtype=bfloat16,seed=1"]
    assert run_labels(names) == ["action_space=accbr,seed=0", "action_space=ctbr,seed=0",
                                 "action_space=ctbr,seed=1"]


def test_a_single_or_an_identical_name_stays_whole():
    assert run_labels(["critic=local,seed=0"]) == ["critic=local,seed=0"]
    assert run_labels(["seed=0", "seed=0"]) == ["seed=0", "seed=0"]


def test_the_csv_keeps_whole_folder_names(tmp_path):
    runs = []
    for cell in ("a=x,b=z", "a=y,b=z"):
        run = tmp_path / cell
        run.mkdir()
        pd.DataFrame({"charts/env_steps": [1000, 2000], "charts/wall_time_s": [1.0, 2.0],
                      "episode/return": [1.0, 2.0]}).to_csv(run / "metrics.csv", index=False)
        runs.append(run)
    csv_path, png = compare_curves(runs, tmp_path / "out" / "curves.png")
    assert png.exists()
    assert list(pd.read_csv(csv_path)["run"].unique()) == ["a=x,b=z", "a=y,b=z"]


def test_a_learning_curve_names_each_launch_of_its_run(tmp_path):
    (tmp_path / "command.txt").write_text("python -m multilift.run seed=0\n\n"
                                          "python -m multilift.run resume=runs/x\n")
    assert commands_of(tmp_path) == ("`python -m multilift.run seed=0`; "
                                     "`python -m multilift.run resume=runs/x`")
    assert commands_of(tmp_path / "missing") == "command not recorded"
