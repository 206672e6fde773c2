"""Evaluation metrics against hand-computed values on synthetic trajectories."""

import subprocess
import sys

import numpy as np
import pytest

from multilift.eval import metrics as m

DT = 0.01
T = np.arange(2001) * DT  # 0 .. 20 s at 100 Hz


def _yaw_quat(deg):
    half = np.radians(deg) / 2
    return np.array([np.cos(half), 0.0, 0.0, np.sin(half)])


def test_position_error_is_euclidean():
    load = np.array([[0.0, 0.0, 1.0], [1.0, 1.0, 1.0]])
    goal = np.array([[3.0, 4.0, 1.0], [1.0, 1.0, 1.0]])
    np.testing.assert_allclose(m.position_error(load, goal), [5.0, 0.0])


def test_attitude_error_of_a_90_deg_yaw():
    identity = np.array([[1.0, 0.0, 0.0, 0.0]])
    yaw90 = _yaw_quat(90.0)[None]
    assert m.attitude_error_deg(identity, yaw90) == pytest.approx([90.0])
    assert m.attitude_error_deg(-identity, yaw90) == pytest.approx([90.0])  # sign-invariant
    # Relative rotation only: q_G = yaw90 * q_L for a tilted q_L (roll 90: (c, s, 0, 0)).
    c = np.sqrt(0.5)
    q_l = np.array([[c, c, 0.0, 0.0]])
    q_g = np.array([[c * c, c * c, c * c, c * c]])  # (c,0,0,c) * (c,c,0,0), by hand
    assert m.attitude_error_deg(q_l, q_g) == pytest.approx([90.0])
    assert m.attitude_error_deg(yaw90, _yaw_quat(-90.0)[None]) == pytest.approx([180.0])


def test_rmse_of_a_ramp_over_the_alive_window():
    err = np.array([0.0, 0.25, 0.5, 0.75, 1.0])
    assert m.rmse(err) == pytest.approx(np.sqrt(1.875 / 5))  # squares sum to 1.875
    alive = np.array([True, True, True, False, False])
    assert m.rmse(err, alive) == pytest.approx(np.sqrt(0.3125 / 3))
    assert np.isnan(m.rmse(err, np.zeros(5, bool)))


def test_time_to_target_of_exponential_decays():
    pos_err = 2.0 * np.exp(-T / 2.0)  # crosses 0.10 m at 2 ln 20 = 5.99 s
    att_err = 60.0 * np.exp(-T / 1.5)  # crosses 10 deg at 1.5 ln 6 = 2.69 s
    crossing = 2.0 * np.log(20.0)
    got = m.time_to_target(T, pos_err, att_err)
    assert crossing <= got < crossing + DT
    assert np.isnan(m.time_to_target(T, pos_err + 0.1, att_err))


def test_final_displacement_uses_the_last_seconds():
    step = np.where(T < 15.0 - 1e-6, 3.0, 0.5)
    assert m.final_displacement(T, step, 5.0) == pytest.approx(0.5)
    ramp = np.where(T < 15.0 - 1e-6, 3.0, T - 15.0)  # 0 .. 5 m over the window
    expected = DT * np.sqrt(np.mean(np.arange(501) ** 2.0))  # ~5 / sqrt(3)
    assert m.final_displacement(T, ramp, 5.0) == pytest.approx(expected)
    assert expected == pytest.approx(5.0 / np.sqrt(3.0), rel=1e-2)


def test_oscillation_index_separates_swing_from_offset_and_drift():
    offset = np.broadcast_to([1.0, -2.0, 0.5], (T.size, 3))
    drift = offset + np.outer(T, [0.03, -0.01, 0.02])
    assert m.oscillation_index(T, offset, 5.0) == pytest.approx(0.0, abs=1e-9)
    assert m.oscillation_index(T, drift, 5.0) == pytest.approx(0.0, abs=1e-9)
    amplitude = 0.2
    swing = drift + np.outer(amplitude * np.sin(2 * np.pi * 1.0 * T), [1.0, 0.0, 0.0])
    assert m.oscillation_index(T, swing, 5.0) == pytest.approx(amplitude / np.sqrt(2), rel=0.03)


def test_crash_cause_is_the_earliest_flag():
    flags = {"ground": [False, False, False, True], "slack": [False, True, True, True],
             "nan": [False] * 4}
    assert m.crash_cause(flags) == "slack"
    assert m.crash_cause({"a": [False, True], "b": [False, True]}) == "a"  # tie: dict order
    assert m.crash_cause({"a": [False, False]}) is None


def _hover_series(offset_m=0.3, crash_at=None):
    goal = np.broadcast_to([0.0, 0.0, 1.0], (T.size, 3))
    identity = np.broadcast_to([1.0, 0.0, 0.0, 0.0], (T.size, 4))
    alive = np.ones(T.size, bool)
    if crash_at is not None:
        alive[crash_at:] = False
    return {"t": T, "load_pos": goal + [offset_m, 0.0, 0.0], "goal_pos": goal,
            "load_quat": identity, "goal_quat": np.tile(_yaw_quat(20.0), (T.size, 1)),
            "alive": alive}


def test_score_repetition_of_a_steady_offset_hover():
    row = m.score_repetition(_hover_series(0.3))
    assert row[m.POS_RMSE] == pytest.approx(0.3)
    assert row[m.ATT_RMSE] == pytest.approx(20.0)
    assert row[m.FINAL_POS] == pytest.approx(0.3)
    assert row[m.FINAL_ATT] == pytest.approx(20.0)
    assert row[m.OSCILLATION] == pytest.approx(0.0, abs=1e-9)
    assert np.isnan(row[m.TIME_TO_TARGET])
    assert row[m.CRASHED] == 0.0


def test_score_repetition_of_a_crash_has_a_crash_time_and_no_rmse():
    series = _hover_series(0.05, crash_at=1000)
    series["goal_quat"] = np.tile([1.0, 0.0, 0.0, 0.0], (T.size, 1))
    series["load_pos"] = series["load_pos"].copy()
    series["load_pos"][1000:] += 4.0  # frozen garbage after the crash must not count
    row = m.score_repetition(series)
    assert row[m.TIME_TO_TARGET] == pytest.approx(0.0)
    assert row[m.CRASHED] == 1.0 and row[m.CRASH_TIME] == pytest.approx(T[1000])
    # Part of a flight has no RMSE comparable to a whole-flight one.
    assert all(np.isnan(row[k]) for k in (m.POS_RMSE, m.ATT_RMSE, m.FINAL_POS, m.FINAL_ATT,
                                          m.OSCILLATION))
    assert np.isnan(m.score_repetition(_hover_series(0.05))[m.CRASH_TIME])


def test_ground_contacts_count_touch_downs():
    z = np.array([1.0, 0.5, 0.1, 0.05, 0.2, 0.3, 0.1, 0.12, 0.5])
    assert m.ground_contacts(z, 0.156) == 2  # [0.1, 0.05] and [0.1, 0.12]
    assert m.ground_contacts(np.array([0.1, 0.2]), 0.156) == 1  # starts on the ground
    assert m.ground_contacts(np.ones(5), 0.156) == 0


def test_aggregate_mean_std_is_nan_aware():
    rows = [{m.POS_RMSE: 1.0, m.CRASHED: 0.0}, {m.POS_RMSE: 3.0, m.CRASHED: 1.0},
            {m.POS_RMSE: float("nan"), m.CRASHED: 0.0}]
    out = m.aggregate(rows)
    assert out[m.POS_RMSE] == pytest.approx(2.0)
    assert out[m.POS_RMSE + "_std"] == pytest.approx(1.0)
    assert out[m.CRASHED] == pytest.approx(1 / 3)  # crash rate
    assert out[m.CRASHED + "_std"] == pytest.approx(np.sqrt(2 / 9))
    assert m.aggregate(rows, ddof=1)[m.POS_RMSE + "_std"] == pytest.approx(np.sqrt(2.0))
    empty = m.aggregate([{m.TIME_TO_TARGET: float("nan")}])
    assert np.isnan(empty[m.TIME_TO_TARGET]) and np.isnan(empty[m.TIME_TO_TARGET + "_std"])


def test_metric_names_are_distinct_eval_names():
    names = [m.FINAL_POS_ERR, m.FINAL_ATT_ERR, m.SURVIVAL, m.RETURN, m.POS_RMSE, m.ATT_RMSE,
             m.TIME_TO_TARGET, m.FINAL_POS, m.FINAL_ATT, m.CRASHED, m.OSCILLATION,
             m.CRASH_TIME, m.GROUND_CONTACTS]
    assert len(set(names)) == len(names) and all(n.startswith("eval/") for n in names)


def test_eval_modules_import_without_jax():
    code = ("import sys, multilift.eval.metrics, multilift.eval.references; "
            "sys.exit('jax' in sys.modules)")
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0
