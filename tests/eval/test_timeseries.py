"""timeseries.csv rows: error statistics over the repetitions still flying, hand-computed."""

import numpy as np
import pandas as pd
import pytest

from multilift.eval.timeseries import error_series, write_error_series


def test_error_series_counts_only_flying_repetitions():
    t = np.arange(1, 6) * 0.01
    goal = np.zeros((2, 5, 3))
    load = goal.copy()
    load[0, :, 0], load[1, :, 2] = 1.0, -3.0  # 1 m and 3 m from the goal
    level = np.tile([1.0, 0.0, 0.0, 0.0], (2, 5, 1))
    yawed = np.tile([np.cos(np.pi / 4), 0.0, 0.0, np.sin(np.pi / 4)], (2, 5, 1))  # 90 deg
    alive = np.ones((2, 5))
    alive[1, 2:] = 0.0  # repetition 1 crashed at step 2
    rows = error_series({"t": t, "load_pos": load, "goal_pos": goal, "load_quat": level,
                         "goal_quat": yawed, "alive": alive}, stride=2)
    assert rows["t_s"].tolist() == pytest.approx([0.01, 0.03, 0.05])
    assert rows["alive"].tolist() == [2, 1, 1] and rows["repetitions"].tolist() == [2, 2, 2]
    assert rows["pos_err_m_mean"].tolist() == pytest.approx([2.0, 1.0, 1.0])
    assert rows["pos_err_m_std"].tolist() == pytest.approx([1.0, 0.0, 0.0])
    assert rows["att_err_deg_mean"].tolist() == pytest.approx([90.0] * 3)
    assert rows["load_x_m"].tolist() == [1.0] * 3 and rows["goal_z_m"].tolist() == [0.0] * 3


def test_error_series_is_nan_where_every_repetition_crashed():
    series = {"t": np.array([0.01, 0.02]), "load_pos": np.zeros((1, 2, 3)),
              "goal_pos": np.ones((1, 2, 3)), "load_quat": np.tile([1.0, 0, 0, 0], (1, 2, 1)),
              "goal_quat": np.tile([1.0, 0, 0, 0], (1, 2, 1)), "alive": np.array([[1.0, 0.0]])}
    rows = error_series(series, stride=1)
    assert rows["pos_err_m_mean"][0] == pytest.approx(np.sqrt(3.0))
    assert np.isnan(rows["pos_err_m_mean"][1]) and rows["alive"][1] == 0


def test_written_series_keeps_seven_significant_digits(tmp_path):
    third = np.float32(1.0) / np.float32(3.0)  # a float32 position: 0.3333333432674408 in f64
    steps = 5  # rows at steps 0 and 4 (STRIDE 4); the repetition has crashed at step 4
    series = {"t": np.arange(1, steps + 1) * 0.01,
              "load_pos": np.full((1, steps, 3), third, np.float32),
              "goal_pos": np.zeros((1, steps, 3)),
              "load_quat": np.tile([1.0, 0, 0, 0], (1, steps, 1)),
              "goal_quat": np.tile([1.0, 0, 0, 0], (1, steps, 1)),
              "alive": np.array([[1.0, 1.0, 1.0, 1.0, 0.0]])}
    path = tmp_path / "timeseries.csv"
    write_error_series(series, path)
    lines = path.read_text().splitlines()
    assert lines[1].split(",")[:4] == ["0.01", "1", "1", "0.5773503"]  # sqrt(3)/3, 7 digits
    assert lines[1].split(",")[7] == "0.3333333"
    read = pd.read_csv(path)
    assert np.isnan(read["pos_err_m_mean"][1]) and read["alive"].tolist() == [1, 0]
    assert read["load_x_m"][0] == pytest.approx(float(third), rel=5e-7)
