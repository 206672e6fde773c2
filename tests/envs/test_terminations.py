"""Each termination cause fires on a state built to trigger it, and only then."""

import dataclasses

import jax.numpy as jnp
import numpy as np
import pytest

from multilift.envs.config import EnvConfig, TerminationLimits
from multilift.envs.kinematics import Kinematics
from multilift.envs.terminations import crash_causes, segment_distance, termination_causes
from multilift.sim.mjcf import MAV_TIP_RADIUS_M
from multilift.sim.team import TeamConfig

LIMITS = EnvConfig().limits  # 3 MAVs


def nominal() -> Kinematics:
    """Three MAVs 1.4 m apart, 0.8 m above a level load at 1 m, cables tilted 35 deg outward."""
    angles = 2 * np.pi * np.arange(3) / 3
    radial = np.stack([np.cos(angles), np.sin(angles), np.zeros(3)], -1)
    attach = 0.25 * radial + np.array([0, 0, 1.06])
    u = np.sin(np.deg2rad(35)) * radial + np.cos(np.deg2rad(35)) * np.array([0, 0, 1.0])
    mav = attach + u
    eye = np.eye(3)
    return Kinematics(
        load_pos=jnp.array([0.0, 0.0, 1.0]), load_quat=jnp.array([1.0, 0, 0, 0]),
        load_rot=jnp.eye(3), load_vel=jnp.zeros(3), load_ang=jnp.zeros(3),
        mav_pos=jnp.asarray(mav), mav_rot=jnp.asarray(np.stack([eye] * 3)),
        mav_vel=jnp.zeros((3, 3)), mav_ang=jnp.zeros((3, 3)),
        seg_start=jnp.asarray(attach[:, None]), seg_end=jnp.asarray(mav[:, None]),
    )


def fired(k, tensions=None, slack=None):
    tensions = jnp.full(3, 5.0) if tensions is None else tensions
    return {name for name, v in termination_causes(k, tensions, LIMITS, slack).items() if bool(v)}


def test_nominal_state_is_alive():
    assert fired(nominal()) == set()


def test_segment_distance_hand_computed():
    d = segment_distance(jnp.array([0.0, 0, 0]), jnp.array([1.0, 0, 0]),
                         jnp.array([0.5, 1.0, 0.3]), jnp.array([0.5, 1.0, 2.0]))
    assert float(d) == pytest.approx(np.hypot(1.0, 0.3), abs=1e-6)
    parallel = segment_distance(jnp.array([0.0, 0, 0]), jnp.array([1.0, 0, 0]),
                                jnp.array([2.0, 0.5, 0]), jnp.array([3.0, 0.5, 0]))
    assert float(parallel) == pytest.approx(np.hypot(1.0, 0.5), abs=1e-6)


def test_each_cause_triggers():
    k = nominal()
    low = k._replace(load_pos=k.load_pos.at[2].set(0.05))
    assert "ground" in fired(low)
    far = k._replace(mav_pos=k.mav_pos.at[0, 0].set(5.5))
    assert "out_of_bounds" in fired(far)
    close = k._replace(mav_pos=k.mav_pos.at[1].set(k.mav_pos[0] + jnp.array([0.3, 0.0, 0.0])))
    assert "mav_proximity" in fired(close)
    crossed = k._replace(seg_end=k.seg_end.at[1, 0].set(k.seg_end[0, 0] + 0.05))
    assert "cable_proximity" in fired(crossed)
    upside_down = k._replace(load_rot=jnp.diag(jnp.array([1.0, -1.0, -1.0])))
    assert "load_cable_angle" in fired(upside_down)  # 145 deg from the load's z axis
    flip = jnp.diag(jnp.array([1.0, -1.0, -1.0]))
    upside = k._replace(mav_rot=k.mav_rot.at[2].set(flip))
    assert fired(upside) == {"cable_mav_angle"}
    assert fired(k, tensions=jnp.array([5.0, 1.0, 5.0]), slack=2.0) == {"slack"}
    assert fired(k, tensions=jnp.array([5.0, 1.0, 5.0]), slack=None) == set()
    nan = k._replace(mav_pos=k.mav_pos.at[0, 0].set(jnp.nan))
    assert "nan" in fired(nan)


def test_limits_are_configurable():
    k = nominal()
    strict = dataclasses.replace(LIMITS, min_mav_distance_m=2.0)
    causes = termination_causes(k, jnp.full(3, 5.0), strict, None)
    assert bool(causes["mav_proximity"])


def _cable_tilt(k: Kinematics, deg: float) -> Kinematics:
    """k with cable 0 tilted `deg` from the load's z axis, outward (towards +x)."""
    u = jnp.array([np.sin(np.deg2rad(deg)), 0.0, np.cos(np.deg2rad(deg))])
    return k._replace(seg_end=k.seg_end.at[0, 0].set(k.seg_start[0, 0] + u))


def test_load_cable_limit_is_the_authors_135_deg():
    """cos(tilt) < -sqrt(2)/2 in the authors' code: a cable 100 deg from the load's z axis
    (hanging below the load's plane) is no termination, 140 deg is."""
    assert LIMITS.max_load_cable_angle_deg == 135.0
    assert "load_cable_angle" not in fired(_cable_tilt(nominal(), 100.0))
    assert "load_cable_angle" in fired(_cable_tilt(nominal(), 140.0))


@pytest.mark.parametrize(("num_mavs", "metres"), [(2, 0.6), (3, 0.6), (4, 0.7), (5, 0.7),
                                                  (6, 0.7)])
def test_mav_separation_limit_per_team_size(num_mavs, metres):
    cfg = EnvConfig(team=TeamConfig(num_mavs=num_mavs))
    assert cfg.limits.min_mav_distance_m == metres
    given = EnvConfig(team=TeamConfig(num_mavs=num_mavs),
                      termination=TerminationLimits(min_mav_distance_m=0.4))
    assert given.limits.min_mav_distance_m == 0.4


HALF = np.array((0.3, 0.25, 0.06))
R = MAV_TIP_RADIUS_M
POWERED = jnp.ones(3, bool)


def crashed(k, powered=POWERED):
    return {name for name, v in crash_causes(k, powered, HALF).items() if bool(v)}


def test_tip_radius_is_arm_plus_rotor():
    assert R == pytest.approx(0.106 + 0.05)


def test_nominal_state_is_no_crash():
    assert crashed(nominal()) == set()


def test_load_ground_uses_the_box_size_and_attitude():
    k = nominal()
    assert crashed(k._replace(load_pos=jnp.array([0.0, 0.0, 0.061]))) == set()
    assert crashed(k._replace(load_pos=jnp.array([0.0, 0.0, 0.059]))) == {"load_ground"}
    # Rolled 90 deg about x: the 0.25 m half width points down.
    rolled = k._replace(load_pos=jnp.array([0.0, 0.0, 0.2]),
                        load_rot=jnp.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]]))
    assert crashed(rolled) == {"load_ground"}
    # The training definition's 0.1 m margin fires where the physical one does not.
    assert "ground" in fired(k._replace(load_pos=jnp.array([0.0, 0.0, 0.08])))
    assert crashed(k._replace(load_pos=jnp.array([0.0, 0.0, 0.08]))) == set()


def test_mav_ground_and_collision_use_the_rotor_tip_radius():
    k = nominal()
    low = k._replace(mav_pos=k.mav_pos.at[0, 2].set(R - 0.01))
    assert crashed(low) == {"mav_ground"}
    assert crashed(k._replace(mav_pos=k.mav_pos.at[0, 2].set(R + 0.01))) == set()
    gap = lambda d: k._replace(mav_pos=k.mav_pos.at[1].set(k.mav_pos[0]  # noqa: E731
                                                             + jnp.array([0.0, 0.0, d])))
    assert "mav_collision" in crashed(gap(2 * R - 0.01))
    assert "mav_collision" not in crashed(gap(2 * R + 0.01))
    # 0.5 m apart: the training proximity limit (0.6 m) ends it, a real flight goes on.
    assert "mav_proximity" in fired(gap(0.5)) and "mav_collision" not in crashed(gap(0.5))


def test_mav_cable_checks_other_mavs_cables_only():
    k = nominal()
    mid = 0.5 * (k.seg_start[1, 0] + k.seg_end[1, 0])  # the middle of cable 1
    across = jnp.array([-np.sin(2 * np.pi / 3), np.cos(2 * np.pi / 3), 0.0])  # normal to it
    hit = k._replace(mav_pos=k.mav_pos.at[0].set(mid + (R - 0.01) * across))
    assert crashed(hit) == {"mav_cable"}
    clear = k._replace(mav_pos=k.mav_pos.at[0].set(mid + (R + 0.01) * across))
    assert "mav_cable" not in crashed(clear)
    # Every MAV sits at the end of its own cable (distance 0): never a crash.
    assert crashed(k) == set()


def test_mav_load_is_the_box_grown_by_the_tip_radius():
    k = nominal()
    beside = lambda x: k._replace(mav_pos=k.mav_pos.at[2].set(  # noqa: E731
        k.load_pos + jnp.array([x, 0.0, 0.0])))
    assert "mav_load" in crashed(beside(0.3 + R - 0.01))
    assert "mav_load" not in crashed(beside(0.3 + R + 0.01))


def test_unpowered_mav_is_in_no_check_and_nan_is_a_crash():
    k = nominal()
    failed = jnp.array([False, True, True])
    below = k._replace(mav_pos=k.mav_pos.at[0].set(jnp.array([0.0, 0.0, 0.05])))  # on the floor
    assert crashed(below) == {"mav_ground"}
    assert crashed(below, failed) == set()
    onto = k._replace(mav_pos=k.mav_pos.at[0].set(k.mav_pos[1]))
    assert crashed(onto, failed) == set() and "mav_collision" in crashed(onto)
    nan = k._replace(load_pos=k.load_pos.at[0].set(jnp.nan))
    assert "nan" in crashed(nan) and "nan" not in crashed(k)


def test_diverged_names_a_body_faster_than_any_flight_even_unpowered():
    from multilift.envs.terminations import DIVERGED_RATE_RAD_S, DIVERGED_SPEED_M_S
    k = nominal()
    fast = lambda v: k._replace(mav_vel=k.mav_vel.at[0].set(jnp.array([0.0, v, 0.0])))  # noqa: E731
    assert crashed(fast(DIVERGED_SPEED_M_S - 1.0)) == set()
    assert crashed(fast(DIVERGED_SPEED_M_S + 1.0)) == {"diverged"}
    failed = jnp.array([False, True, True])
    assert crashed(fast(DIVERGED_SPEED_M_S + 1.0), failed) == {"diverged"}  # powered or not
    spin = k._replace(load_ang=jnp.array([0.0, 0.0, DIVERGED_RATE_RAD_S + 1.0]))
    assert crashed(spin) == {"diverged"}
    assert crashed(k._replace(mav_ang=k.mav_ang.at[2, 0].set(35.0))) == set()  # a real tumble


def test_a_divergence_flung_into_the_floor_is_named_diverged():
    from multilift.envs.terminations import CRASH_CAUSES, DIVERGED_SPEED_M_S
    from multilift.eval.metrics import crash_cause
    k = nominal()
    both = k._replace(mav_vel=k.mav_vel.at[0, 2].set(-2 * DIVERGED_SPEED_M_S),
                      mav_pos=k.mav_pos.at[0, 2].set(0.05))
    assert crashed(both) == {"diverged", "mav_ground"}
    flags = {name: np.array([name in crashed(both)]) for name in CRASH_CAUSES}
    assert crash_cause(flags) == "diverged"
