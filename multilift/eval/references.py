"""Goal references of the evaluation scenarios (docs/evaluation.md), pure functions of time.

Pure numpy functions (float64 on the host). World frame throughout; positions in metres,
quaternions (w, x, y, z). Every entry of SCENARIOS maps `(start_pos [3], t [T], **kwargs)`
to `(goal_pos [T, 3], goal_quat [T, 4])`. The random-goal scenario is sampled by the env
itself and is not here.
"""

from collections.abc import Callable

import numpy as np

from multilift.sim.euler import quat_from_euler

IDENTITY_QUAT = np.array([1.0, 0.0, 0.0, 0.0])
SETPOINT_DISPLACEMENT_M = (2.0, 0.0, 0.0)
SETPOINT_ATTITUDE_DEG = (30.0, -20.0, -90.0)  # roll, pitch, yaw
FAILURE_MOVE_M = (0.0, 1.0, -0.5)  # 1 m along +y, 0.5 m down
FAILURE_YAW_DEG = -180.0

# Peak |dP/dphi| and |d^2P/dphi^2| of x = a sin(phi), y = (a / 2) sin(2 phi), in units of a.
# Speed^2 = a^2 w^2 (cos^2 phi + cos^2 2phi) peaks at phi = 0; acceleration^2 =
# a^2 w^4 (s + 16 s (1 - s)) with s = sin^2 phi peaks at s = 17/32, where it is (17/8)^2.
_EIGHT_PEAK_SPEED = np.sqrt(2.0)
_EIGHT_PEAK_ACC = 17.0 / 8.0


def _constant(pos, quat, t) -> tuple[np.ndarray, np.ndarray]:
    """Broadcast one pose to every time stamp: ([T, 3], [T, 4])."""
    shape = np.shape(t)
    return (np.broadcast_to(np.asarray(pos, float), shape + (3,)).copy(),
            np.broadcast_to(np.asarray(quat, float), shape + (4,)).copy())


def _smoothstep(x) -> np.ndarray:
    """Quintic 0 -> 1 step on x in [0, 1], zero first and second derivative at both ends."""
    x = np.clip(x, 0.0, 1.0)
    return x**3 * (10.0 - 15.0 * x + 6.0 * x**2)


def setpoint(start_pos, t, displacement=SETPOINT_DISPLACEMENT_M,
             attitude_deg=SETPOINT_ATTITUDE_DEG) -> tuple[np.ndarray, np.ndarray]:
    """Constant goal at start_pos [3] + displacement [3] (m) with roll/pitch/yaw attitude_deg."""
    quat = quat_from_euler(*np.radians(attitude_deg))
    return _constant(np.asarray(start_pos, float) + np.asarray(displacement, float), quat, t)


def hover(start_pos, t) -> tuple[np.ndarray, np.ndarray]:
    """Hold start_pos [3] level: goal = start, identity attitude."""
    return _constant(start_pos, IDENTITY_QUAT, t)


def figure_eight_parameters(max_speed: float = 1.0, max_acc: float = 0.5) -> tuple[float, float]:
    """Amplitude a (m) and angular rate w (rad/s) of the lemniscate at exactly both peak limits.

    With x = a sin(w t), y = (a / 2) sin(2 w t): peak speed sqrt(2) a w and peak acceleration
    (17 / 8) a w^2; setting both equal to their limits gives the largest figure that obeys them.
    """
    w = (max_acc / _EIGHT_PEAK_ACC) / (max_speed / _EIGHT_PEAK_SPEED)
    return max_speed / (_EIGHT_PEAK_SPEED * w), w


def figure_eight(center, t, max_speed: float = 1.0,
                 max_acc: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """Horizontal lemniscate through center [3] at t = 0, level attitude (pose-only reference).

    The phase rate ramps in as w s(t), s = tanh^2(c t) with c = max_acc / max_speed, so the
    reference starts at rest with zero acceleration and reaches full rate after about 3 / c s.
    The limits hold during the ramp too: speed <= max_speed s, and acceleration <= max_acc s^2 +
    max_speed ds/dt <= max_acc, since ds/dt = 2 c tanh (1 - tanh^2) <= c (1 - s^2).
    """
    a, w = figure_eight_parameters(max_speed, max_acc)
    c = max_acc / max_speed
    t = np.asarray(t, float)
    phase = w * (t - np.tanh(c * t) / c)  # integral of w tanh^2(c t) from 0
    offset = np.stack([a * np.sin(phase), 0.5 * a * np.sin(2.0 * phase), np.zeros_like(t)], -1)
    pos, quat = _constant(center, IDENTITY_QUAT, t)
    return pos + offset, quat


def failure_commands(start_pos, t, t_attitude: float = 15.0,
                     t_position: float = 25.0) -> tuple[np.ndarray, np.ndarray]:
    """The paper's commands after an in-flight failure (appendix): hold start_pos [3] level,
    yaw -180 deg from t_attitude, then also 0.5 m down and 1 m along +y from t_position."""
    if t_position < t_attitude:
        raise ValueError(f"failure_commands: t_position={t_position} precedes "
                         f"t_attitude={t_attitude}")
    start_pos, t = np.asarray(start_pos, float), np.asarray(t, float)
    pos, quat = hover(start_pos, t)
    turned = quat_from_euler(0.0, 0.0, np.radians(FAILURE_YAW_DEG))
    quat = np.where((t >= t_attitude)[..., None], turned, quat)
    pos = np.where((t >= t_position)[..., None], start_pos + np.asarray(FAILURE_MOVE_M), pos)
    return pos, quat


def heterogeneous_offsets(t, t_out: float = 5.0, t_in: float = 12.0, out_m: float = 0.7,
                          in_m: float = -0.3, transition_s: float = 1.0) -> np.ndarray:
    """Radial offset [T] (m) of the model-based MAV's reference from its nominal position.

    0 until t_out, then out_m (pulled out), then in_m from t_in (pushed in past nominal); each
    change starts at its time and completes transition_s later along a quintic smoothstep.
    """
    t = np.asarray(t, float)
    return (out_m * _smoothstep((t - t_out) / transition_s)
            + (in_m - out_m) * _smoothstep((t - t_in) / transition_s))


SCENARIOS: dict[str, Callable[..., tuple[np.ndarray, np.ndarray]]] = {
    "setpoint": setpoint,
    "hover": hover,
    "figure_eight": figure_eight,
    "failure_commands": failure_commands,
}
