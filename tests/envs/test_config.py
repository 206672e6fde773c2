"""Invalid configurations fail before any model is built or compiled, naming the key."""

import dataclasses
import math
import time

import pytest

from multilift.envs import env_config, make_env
from multilift.envs.config import Perturbations
from multilift.envs.observations import flatten_history, stack_history


@pytest.mark.parametrize(
    "kwargs,message",
    [
        ({"team": 1}, "team.num_mavs=1"),
        ({"history": 0}, "history=0"),
        ({"action_space": "thrust"}, "action_space='thrust' is not one of"),
        ({"observation": "pixels"}, "observation='pixels' is not one of"),
        ({"critic": "oracle"}, "critic='oracle' is not one of"),
        ({"team": {"num_mavs": 3, "load_mass_kg": -1.4}}, "team.load_mass_kg"),
        ({"reward": {"pos_scael": 1.0}}, "unknown reward key"),
        ({"sampling": {"goal_z_m": (2.0, 1.0)}}, "sampling.goal_z_m"),
        ({"sampling": {"spawn_perturbation_deg": -1.0}}, "sampling.spawn_perturbation_deg=-1.0"),
        ({"sampling": {"spawn_perturbation_deg": 60.0}}, "spawn_perturbation_deg=60.0 must be in"),
        ({"reward": {"pos_scale": math.nan}}, "reward.pos_scale=nan must be a finite number"),
        ({"reward": {"act_scale": math.inf}}, "reward.act_scale=inf must be a finite number"),
        ({"reward": {"br_scale": "0.5"}}, "reward.br_scale='0.5' must be a number"),
        ({"sampling": {"goal_xy_m": math.nan}}, "sampling.goal_xy_m=nan"),
        ({"termination": {"bounds_m": -1.0}}, "termination.bounds_m=-1.0 must be >= 0"),
        ({"termination": {"bounds_m": 0.05}}, "termination.bounds_m=0.05 must be > "),
        ({"termination": {"min_height_m": math.nan}}, "termination.min_height_m=nan"),
        ({"termination": {"max_load_cable_angle_deg": 0.0}}, "max_load_cable_angle_deg=0.0"),
        ({"termination": {"slack_tension_n": -2.0}}, "termination.slack_tension_n=-2.0"),
        ({"episode_s": 0.001}, "episode_s=0.001 must be .* at least one policy step"),
        ({"episode_s": math.inf}, "episode_s=inf"),
    ],
)
def test_bad_config_raises_early(kwargs, message):
    start = time.perf_counter()
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        make_env(**kwargs)
    assert time.perf_counter() - start < 1.0  # nothing was compiled


@pytest.mark.parametrize("field", [f.name for f in dataclasses.fields(Perturbations)
                                   if f.name not in ("failed_mav", "wind_mean_m_s")])
def test_nan_perturbation_is_refused_by_name(field):
    """eval.<key>=nan would silently turn a perturbation off (NaN > 0 is false)."""
    with pytest.raises(ValueError, match=f"perturbations.{field}=nan"):
        Perturbations(**{field: math.nan})
    with pytest.raises(ValueError, match="perturbations.wind_mean_m_s"):
        Perturbations(wind_mean_m_s=(0.0, math.nan, 0.0))


def test_overrides_reach_the_config():
    cfg = env_config(team=4, reward={"pos_scale": 2.0}, termination={"min_mav_distance_m": 0.5})
    assert cfg.reward.pos_scale == 2.0 and cfg.termination.min_mav_distance_m == 0.5
    assert cfg.team.segments == 3 and cfg.slack_tension_n == 2.0
    assert cfg.load_mass_range_kg == (1.0, 1.8) and cfg.episode_steps == 2000


def test_history_defaults_to_the_observation_sets():
    assert env_config(observation="full").history == 1
    assert env_config(observation="partial").history == 3
    assert env_config(observation="augmented").history == 3
    assert env_config(observation="full", history=4).history == 4


def test_slack_threshold_is_the_papers_fraction_of_hover_tension():
    """The paper's 2.0 N (4 MAVs) and 1.6 N (5) are one fraction of the nominal hover tension;
    6 MAVs, which the paper gives no threshold for, get that fraction of theirs."""
    from multilift.envs.config import SLACK_FRACTION_OF_HOVER, SLACK_TENSION_N
    from multilift.sim.statics import hover_tensions_n

    for n, paper in SLACK_TENSION_N.items():
        hover = hover_tensions_n(env_config(team=n).team)
        assert SLACK_FRACTION_OF_HOVER * hover.min() == pytest.approx(paper, rel=0.01)
        assert env_config(team=n).slack_tension_n == paper
    six = env_config(team=6)
    assert six.slack_tension_n == pytest.approx(0.46 * 2.94, abs=0.01)  # 1.35 N, not 1.6
    assert env_config(team=3).slack_tension_n is None
    assert env_config(team=6, termination={"slack_tension_n": 1.6}).slack_tension_n == 1.6


def test_history_keeps_the_last_h_steps_oldest_first():
    import jax.numpy as jnp

    h = jnp.zeros((3, 2, 4))
    for t in range(1, 5):
        h = stack_history(h, jnp.full((2, 4), float(t)))
    flat = flatten_history(h)
    assert flat.shape == (2, 12)
    assert flat[0].tolist() == [2.0] * 4 + [3.0] * 4 + [4.0] * 4
