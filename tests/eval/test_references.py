"""Scenario goal references: hand-built rotations, derivative bounds, schedules."""

import numpy as np
import pytest

from multilift.eval import references as r
from multilift.eval.metrics import attitude_error_deg

START = np.array([0.3, -0.4, 1.0])
T = np.arange(6000) * 0.01  # 60 s at 100 Hz


def _quat_to_mat(q):
    w, x, y, z = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def _rx(a):
    return np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])


def _ry(a):
    return np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])


def _rz(a):
    return np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])


def test_setpoint_is_2m_away_with_the_commanded_attitude():
    pos, quat = r.setpoint(START, T[:10])
    assert pos.shape == (10, 3) and quat.shape == (10, 4)
    np.testing.assert_allclose(np.linalg.norm(pos - START, axis=-1), 2.0)
    np.testing.assert_allclose(pos[0], START + [2.0, 0.0, 0.0])
    roll, pitch, yaw = np.radians([30.0, -20.0, -90.0])
    np.testing.assert_allclose(_quat_to_mat(quat[0]), _rz(yaw) @ _ry(pitch) @ _rx(roll),
                               atol=1e-12)
    pos_y, _ = r.setpoint(START, T[:3], displacement=(0.0, -1.2, 1.6))
    np.testing.assert_allclose(pos_y, np.tile(START + [0.0, -1.2, 1.6], (3, 1)))


def test_hover_holds_the_start_level():
    pos, quat = r.hover(START, T[:4])
    np.testing.assert_allclose(pos, np.tile(START, (4, 1)))
    np.testing.assert_allclose(quat, np.tile([1.0, 0.0, 0.0, 0.0], (4, 1)))


def test_figure_eight_obeys_speed_and_acceleration_limits():
    pos, quat = r.figure_eight(START, T)
    vel = np.gradient(pos, T, axis=0)
    acc = np.gradient(vel, T, axis=0)
    speed, accel = np.linalg.norm(vel, axis=-1), np.linalg.norm(acc, axis=-1)
    assert speed.max() <= 1.0 + 1e-3 and accel.max() <= 0.5 + 1e-3
    assert speed.max() > 0.95 and accel.max() > 0.45  # uses the envelope, not a timid figure
    assert np.ptp(pos[:, 0]) > 1.0 and np.ptp(pos[:, 1]) > 0.5
    np.testing.assert_allclose(pos[0], START)  # starts on the path, at rest
    assert speed[0] < 1e-3 and np.all(pos[:, 2] == START[2])
    np.testing.assert_allclose(quat, np.tile([1.0, 0.0, 0.0, 0.0], (T.size, 1)))


def test_figure_eight_parameters_hit_both_peaks():
    a, w = r.figure_eight_parameters(1.0, 0.5)
    assert np.sqrt(2.0) * a * w == pytest.approx(1.0)
    assert 17.0 / 8.0 * a * w**2 == pytest.approx(0.5)


def test_failure_commands_attitude_then_position_at_the_papers_times():
    t = np.array([0.0, 14.99, 15.0, 24.99, 25.0, 30.0])
    pos, quat = r.failure_commands(START, t)
    level, turned = np.array([1.0, 0.0, 0.0, 0.0]), np.array([0.0, 0.0, 0.0, 1.0])
    np.testing.assert_allclose(np.abs(quat), [level, level, turned, turned, turned, turned],
                               atol=1e-12)
    moved = START + np.array([0.0, 1.0, -0.5])
    np.testing.assert_allclose(pos, [START, START, START, START, moved, moved])
    assert attitude_error_deg(quat[:1], quat[2:3]) == pytest.approx([180.0])
    with pytest.raises(ValueError, match="t_position=10"):
        r.failure_commands(START, t, t_attitude=12.0, t_position=10.0)


def test_heterogeneous_offsets_at_representative_times():
    t = np.array([0.0, 5.0, 5.5, 6.0, 11.9, 12.5, 13.0, 20.0])
    np.testing.assert_allclose(r.heterogeneous_offsets(t),
                               [0.0, 0.0, 0.35, 0.7, 0.7, 0.2, -0.3, -0.3], atol=1e-12)
    dense = r.heterogeneous_offsets(T)
    assert np.all(np.diff(dense[(T >= 5.0) & (T <= 6.0)]) >= 0)
    assert np.all(np.diff(dense[(T >= 12.0) & (T <= 13.0)]) <= 0)
    assert np.abs(np.diff(dense)).max() < 0.03  # smooth, no step


@pytest.mark.parametrize("name", sorted(r.SCENARIOS))
def test_every_scenario_returns_unit_quaternion_poses(name):
    pos, quat = r.SCENARIOS[name](START, T)
    assert pos.shape == (T.size, 3) and quat.shape == (T.size, 4)
    assert np.all(np.isfinite(pos)) and np.all(np.isfinite(quat))
    np.testing.assert_allclose(np.linalg.norm(quat, axis=-1), 1.0)
