"""The centralized geometric baseline: state read-out, validation, closed-loop flight."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from multilift.baselines.config import GeometricGains
from multilift.baselines.geometric import (
    full_team_env_config,
    make_geometric_controller,
    read_full_frame,
)
from multilift.envs import env_config
from multilift.envs.kinematics import Kinematics
from multilift.envs.observations import full_obs
from multilift.eval.episodes import rollout
from multilift.sim.rotations import quat_from_euler, quat_to_mat

HOVER_S, TOTAL_S = 1.5, 6.0
STEP_M = np.array([0.5, 0.0, 0.3])  # setpoint: 0.5 m along x, 0.3 m up ...
STEP_YAW_RAD = np.radians(30.0)  # ... and 30 deg of yaw


def test_read_full_frame_inverts_the_full_observation():
    n, rng = 3, np.random.default_rng(0)
    arr = lambda *shape: jnp.asarray(rng.normal(size=shape), jnp.float32)  # noqa: E731
    rot = quat_to_mat(quat_from_euler(0.1, -0.2, 0.3))
    k = Kinematics(arr(3), None, rot, arr(3), arr(3), arr(n, 3), jnp.stack([rot] * n), arr(n, 3),
                   arr(n, 3), None, None)
    goal = {"pos": arr(3), "quat": quat_from_euler(0.3, 0.2, -1.0)}
    s = read_full_frame(full_obs(k, goal)[1], n)
    for got, want in [(s.load_pos, k.load_pos), (s.load_rot, rot), (s.load_vel, k.load_vel),
                      (s.load_ang, k.load_ang), (s.goal_pos, goal["pos"]),
                      (s.goal_from_load, quat_to_mat(goal["quat"]) @ rot.T),
                      (s.mav_pos, k.mav_pos), (s.mav_vel, k.mav_vel)]:
        np.testing.assert_allclose(got, want, atol=1e-6)


def test_bad_gains_and_action_spaces_are_refused_by_name():
    with pytest.raises(ValueError, match="controller.pos_kp_1_s2=-1.0"):
        GeometricGains(pos_kp_1_s2=-1.0)
    with pytest.raises(ValueError, match="controller.min_tension_n"):
        GeometricGains(min_tension_n=20.0)
    with pytest.raises(ValueError, match="action_space='vel'"):
        full_team_env_config(env_config(team=3, action_space="vel"))


@pytest.fixture(scope="module")
def flight():  # ~60-110 s on 2 cores: the slow test below
    """6 s on the clean plant, N = 3: hover 1.5 s, then a 0.58 m / 30 deg yaw setpoint."""
    from multilift.envs.env import MultiLiftEnv

    cfg = full_team_env_config(env_config(team=3, episode_s=TOTAL_S, sampling={
        "spawn_xy_m": 0.0, "spawn_z_m": (1.0, 1.0), "spawn_yaw_deg": 0.0}))
    env = MultiLiftEnv(cfg)
    steps = int(round(TOTAL_S / env.dt))
    t = np.arange(steps) * env.dt
    moved = (t >= HOVER_S)[:, None]
    start = np.array([0.0, 0.0, 1.0])
    goal = {"pos": np.where(moved, start + STEP_M, start).astype(np.float32),
            "quat": np.where(moved, np.asarray(quat_from_euler(0.0, 0.0, STEP_YAW_RAD)),
                             np.array([1.0, 0, 0, 0])).astype(np.float32)}
    _, series, _ = rollout(env, make_geometric_controller(env), jax.random.PRNGKey(0)[None],
                           steps, goal)
    return t, {k: v[0] for k, v in series.items()}


@pytest.mark.slow
def test_hovers_then_reaches_the_setpoint_on_the_clean_plant(flight):
    from multilift.eval.metrics import attitude_error_deg, position_error

    t, s = flight
    assert np.all(s["alive"] > 0)
    pos = position_error(s["load_pos"], s["goal_pos"])
    att = attitude_error_deg(s["load_quat"], s["goal_quat"])
    hover = t < HOVER_S
    # The spawn is the static equilibrium (task revision 2): the plant barely sags (6 mm
    # measured), the controller holds it and is coming back before the step.
    assert pos[hover].max() < 0.02 and att[hover].max() < 2.0
    assert pos[hover][-1] < pos[hover].max()
    assert pos[-1] < 0.05 and att[-1] < 3.0  # ... and settles on the new goal
    assert np.all(s["tension"][t > 0.1] > 0.5)  # cables stay taut throughout
    assert float(np.abs(s["action"]).max()) < 1.0  # never saturated the adapter


@pytest.mark.slow
def test_eval_cli_scores_the_geometric_controller(tmp_path):
    """`python -m multilift.eval controller=geometric ...` end to end, tiny: gazebo_like hover."""
    import json

    from multilift.eval.__main__ import main as eval_main

    out = tmp_path / "hover"
    summary = eval_main(["controller=geometric", "scenario=hover", "eval=gazebo_like",
                         "repetitions=2", "scenario.duration_s=0.3", "mcap=false", f"out={out}"])
    saved = json.loads((out / "summary.json").read_text())
    assert saved["controller"]["name"] == "geometric" and saved["repetitions"] == 2
    assert summary["eval/crashed"] == 0.0 and summary["eval/pos_rmse_m"] < 0.05
    with pytest.raises(SystemExit, match="unknown controller key"):
        eval_main(["controller=geometric", "+controller.kp=1.0", f"out={out}"])
    with pytest.raises(SystemExit, match="run=<run or policy folder> is required"):
        eval_main(["controller=policy", f"out={out}"])
