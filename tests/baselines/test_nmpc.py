"""The NMPC baseline: its taut-cable model against the plant and against finite differences,
one solve, the host-side harness loop, config validation, and (slow) a closed-loop flight."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from multilift import constants as c
from multilift.baselines.config import NmpcConfig
from multilift.baselines.geometric import full_team_env_config, make_geometric_controller
from multilift.baselines.nmpc import NmpcController, NmpcProblem, measured_state
from multilift.baselines.taut_cable import CABLE_STATES, LOAD_STATES, TautCableModel
from multilift.envs import env_config
from multilift.envs.observations import observation_size
from multilift.eval.episodes import rollout
from multilift.sim.statics import hover_mav_forces_n
from multilift.sim.team import TeamConfig
from tests.conftest import quick_jit

START = {"spawn_xy_m": 0.0, "spawn_z_m": (1.0, 1.0), "spawn_yaw_deg": 0.0}


@pytest.fixture(scope="module")
def env():
    from multilift.envs.env import MultiLiftEnv

    return MultiLiftEnv(full_team_env_config(env_config(team=3, sampling=START)))


@pytest.fixture(scope="module")
def model():
    return TautCableModel.from_team(TeamConfig(num_mavs=3))


def test_model_reads_the_plant_at_hover_and_holds_it_still(env, model):
    """At the spawn (the quasi-static hover) with hover tensions the model predicts no motion,
    puts the MAVs where the plant has them and asks each for the statics' hover thrust."""
    state = quick_jit(env.reset, jax.random.PRNGKey(0))(jax.random.PRNGKey(0))
    cfg = NmpcConfig(nodes=4)
    measure = measured_state(observation_size("full", 3), env.dt, cfg, model)
    x0 = np.asarray(measure(state.obs["actor"])[0], float)
    tensions = LOAD_STATES + CABLE_STATES * np.arange(3) + CABLE_STATES - 1
    x0[tensions] = np.linalg.norm(model.load.hover_forces_n, axis=-1)
    np.testing.assert_allclose(x0, model.hover_state(x0[:3]), atol=1e-5)
    f = model.functions()
    zero = np.zeros(model.nu)
    np.testing.assert_allclose(np.asarray(f["dynamics"](x0, zero)).ravel(), 0.0, atol=1e-5)
    np.testing.assert_allclose(np.asarray(f["mav_pos"](x0)).T,
                               state.pipeline_state.xpos[env.idx.mav_bodies], atol=1e-5)
    np.testing.assert_allclose(np.asarray(f["mav_thrust"](x0, zero)).T,
                               hover_mav_forces_n(env.cfg.team), atol=1e-4)


def _random_state(model, rng):
    """A moving, tilted, spinning state with unit cables, rates normal to them."""
    n = model.num_cables
    q = rng.normal(size=4) * [0.2, 0.2, 0.2, 0.2] + [1, 0, 0, 0]
    x = [rng.normal(size=3), rng.normal(size=3), q / np.linalg.norm(q), rng.normal(size=3)]
    for _ in range(n):
        s = model.load.hover_forces_n[0] / np.linalg.norm(model.load.hover_forces_n[0])
        s = s + 0.2 * rng.normal(size=3)
        s /= np.linalg.norm(s)
        r = np.cross(s, rng.normal(size=3))
        x.append(np.concatenate([s, r, [rng.uniform(2, 8)]]))
    return np.concatenate(x)


def test_mav_kinematics_and_momentum_match_the_dynamics(model):
    """Finite differences of the MAV positions along the integrated dynamics give the model's
    MAV velocities and accelerations; the constraints' invariants hold; and the team's total
    momentum changes by thrusts minus weight (cable tensions are internal)."""
    rng = np.random.default_rng(0)
    f = model.functions()
    step = f["rk4"]
    for _ in range(3):
        x, u = _random_state(model, rng), rng.normal(size=model.nu)
        h = 1e-3
        fwd, back = (np.asarray(step(x, u, d)).ravel() for d in (h, -h))
        pos = [np.asarray(f["mav_pos"](y)) for y in (back, x, fwd)]
        np.testing.assert_allclose((pos[2] - pos[0]) / (2 * h), f["mav_vel"](x), atol=1e-4)
        np.testing.assert_allclose((pos[2] - 2 * pos[1] + pos[0]) / h**2, f["mav_acc"](x, u),
                                   atol=2e-3)
        later = np.asarray(step(x, u, 0.05)).ravel()
        for i in range(model.num_cables):
            s, r = (later[LOAD_STATES + CABLE_STATES * i + o:][:3] for o in (0, 3))
            assert abs(np.linalg.norm(s) - 1.0) < 1e-5 and abs(s @ r) < 1e-5
        xdot = np.asarray(f["dynamics"](x, u)).ravel()
        mav_acc = np.asarray(f["mav_acc"](x, u))
        momentum_rate = model.load.mass_kg * xdot[3:6] + model.mav_mass_kg * mav_acc.sum(1)
        weight = (model.load.mass_kg + model.num_cables * model.mav_mass_kg) * c.GRAVITY_M_S2
        np.testing.assert_allclose(momentum_rate, np.asarray(f["mav_thrust"](x, u)).sum(1)
                                   - [0, 0, weight], atol=1e-9)


def test_solver_plans_a_feasible_move_towards_the_setpoint_and_warm_starts(model):
    cfg = NmpcConfig(nodes=8, horizon_s=1.6, max_cpu_time_s=5.0, max_iter=100)
    prob = NmpcProblem(model, cfg)
    x0 = model.hover_state(np.array([0.0, 0.0, 1.0]))
    goal = np.array([0.4, 0.0, 1.0])
    params = prob.parameters(prob.hover_tensions, np.tile(goal, (cfg.nodes + 1, 1)),
                             np.zeros((cfg.nodes + 1, 3)), np.array([1.0, 0, 0, 0]))
    plan = prob.solve(x0, params, prob.initial_guess(x0))
    assert plan.status == "Solve_Succeeded" and prob.accepted(plan) and plan.violation < 1e-6
    assert np.all(plan.tensions >= cfg.min_tension_n - 1e-6)
    assert np.all(plan.tensions <= cfg.max_tension_n + 1e-6)
    np.testing.assert_allclose(np.delete(plan.x[0], prob._tension_rows()),
                               np.delete(x0, prob._tension_rows()))
    assert plan.x[-1, 0] > 0.1  # the load is planned to travel towards the goal ...
    assert prob.mav_accelerations(plan.x[0], plan.u[0])[:, 0].mean() > 0.0  # ... pulled along x
    # The fallback continues the plan: integrating node 0 for one node spacing lands on node 1.
    np.testing.assert_allclose(prob.continued(plan, cfg.node_dt_s)[0], plan.x[1], atol=1e-5)
    # Warm start from the plan shifted by one control step: converges in a few iterations.
    again = prob.solve(x0, params, prob.shifted(plan, 0.01))
    assert prob.accepted(again) and again.iterations <= 5


@pytest.mark.slow
def test_host_side_rollout_records_what_the_compiled_one_does(env):
    """~60-170 s (two compiles of the env step). The same jittable controller run inside the
    compiled scan and from the host loop gives the same series (a host controller sees exactly
    the observations a compiled one does)."""

    class OnHost:
        runs_on_host = True

        def __init__(self, policy):
            self.policy, self.episodes = policy, 0

        def reset(self):
            self.episodes += 1

        def __call__(self, obs):
            return np.asarray(self.policy(jnp.asarray(obs)))

    policy = make_geometric_controller(env)
    keys = jax.random.split(jax.random.PRNGKey(1), 2)
    goal = {"pos": np.tile([0.2, 0.0, 1.1], (3, 1)).astype(np.float32),
            "quat": np.tile([1.0, 0, 0, 0], (3, 1)).astype(np.float32)}
    _, compiled, ret_c = rollout(env, policy, keys, 3, goal)
    host = OnHost(policy)
    _, hosted, ret_h = rollout(env, host, keys, 3, goal)
    assert host.episodes == 2 and set(hosted) == set(compiled)
    for k in compiled:
        assert hosted[k].shape == compiled[k].shape, k
        np.testing.assert_allclose(hosted[k], compiled[k], atol=1e-5, err_msg=k)
    np.testing.assert_allclose(ret_h, ret_c, atol=1e-5)


def test_bad_nmpc_settings_are_refused_by_name():
    from multilift.pipeline.evaluation import configure_eval

    with pytest.raises(ValueError, match="controller.nodes=0"):
        configure_eval(["controller=nmpc", "controller.nodes=0"])
    with pytest.raises(ValueError, match="controller.nodes=2.5 must be an integer"):
        NmpcConfig(nodes=2.5)
    with pytest.raises(ValueError, match="controller.max_cable_angle_deg"):
        NmpcConfig(max_cable_angle_deg=95.0)
    with pytest.raises(ValueError, match="unknown controller key"):
        configure_eval(["controller=nmpc", "+controller.horizon=1.0"])
    with pytest.raises(ValueError, match="controller=geometric/nmpc needs action_space"):
        full_team_env_config(env_config(team=3, action_space="vel"))


@pytest.mark.slow
def test_nmpc_hovers_then_moves_to_a_setpoint_on_the_clean_plant(env):
    """~60 s on 2 cores: hover 1 s, then 0.5 m along x, 0.3 m up and 30 deg of yaw."""
    from multilift.eval.metrics import attitude_error_deg, position_error
    from multilift.sim.rotations import quat_from_euler

    steps = 400
    t = np.arange(steps) * env.dt
    moved = (t >= 1.0)[:, None]
    start = np.array([0.0, 0.0, 1.0])
    goal = {"pos": np.where(moved, start + [0.5, 0.0, 0.3], start).astype(np.float32),
            "quat": np.where(moved, np.asarray(quat_from_euler(0.0, 0.0, np.radians(30.0))),
                             np.array([1.0, 0, 0, 0])).astype(np.float32)}
    controller = NmpcController(env)
    _, series, _ = rollout(env, controller, jax.random.PRNGKey(0)[None], steps, goal)
    s = {k: v[0] for k, v in series.items()}
    pos = position_error(s["load_pos"], s["goal_pos"])
    att = attitude_error_deg(s["load_quat"], s["goal_quat"])
    assert np.all(s["alive"] > 0)
    assert pos[t < 1.0].max() < 0.15 and att[t < 1.0].max() < 2.0  # holds the hover (sag)
    assert pos[-1] < 0.12 and att[-1] < 8.0 and pos[-1] < 0.3 * pos[t >= 1.0][0]  # gets there
    assert np.all(s["tension"][t > 0.1] > 0.5)
    assert sum(r["fallback"] for r in controller.stats) <= 2
