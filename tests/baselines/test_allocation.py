"""Cable-force allocation meets the wrench it is asked for, within the tension bounds."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from multilift.baselines import allocation
from multilift.baselines.allocation import cable_wrench, clip_tensions, grasp_matrix
from multilift.sim.statics import hover_tensions_n
from multilift.sim.team import TeamConfig

# One compiled program per call signature (eager jnp would compile op by op).
allocate_cable_forces = jax.jit(allocation.allocate_cable_forces, static_argnums=(3, 4, 5))


def _team(n):
    team = TeamConfig(num_mavs=n)
    lever = jnp.asarray(team.attachment_points(), jnp.float32)
    nominal = jnp.asarray(hover_tensions_n(team)[:, None] * team.cable_directions(), jnp.float32)
    return lever, nominal


def test_grasp_matrix_is_the_wrench_of_the_forces():
    lever, _ = _team(4)
    f = jnp.asarray(np.random.default_rng(0).normal(size=(4, 3)), jnp.float32)
    np.testing.assert_allclose(grasp_matrix(lever) @ f.reshape(-1), cable_wrench(f, lever),
                               atol=1e-5)


@pytest.mark.parametrize("n", [3, 5])
def test_hover_wrench_gives_the_quasi_static_hover_forces(n):
    lever, nominal = _team(n)
    f = allocate_cable_forces(cable_wrench(nominal, lever), lever, nominal, 1.0, 15.0)
    np.testing.assert_allclose(f, nominal, atol=1e-4)


@pytest.mark.parametrize("n", [3, 4])
def test_feasible_wrench_is_met_exactly_within_bounds(n):
    lever, nominal = _team(n)
    wrench = cable_wrench(nominal, lever) + jnp.array([2.0, -1.5, 3.0, 0.3, -0.2, 0.15])
    f = allocate_cable_forces(wrench, lever, nominal, 1.0, 15.0)
    np.testing.assert_allclose(cable_wrench(f, lever), wrench, atol=2e-4)
    tension = np.linalg.norm(f, axis=-1)
    assert np.all((tension >= 1.0 - 1e-5) & (tension <= 15.0 + 1e-5))


def test_bounds_win_where_the_wrench_needs_more_and_beat_plain_clipping():
    lever, nominal = _team(3)
    wrench = cable_wrench(nominal, lever) + jnp.array([0.0, 0.0, 0.0, 1.5, 0.0, 0.0])  # roll
    t_min, t_max = 3.0, 6.5
    f = allocate_cable_forces(wrench, lever, nominal, t_min, t_max)
    tension = np.linalg.norm(f, axis=-1)
    assert np.all((tension >= t_min - 1e-5) & (tension <= t_max + 1e-5))
    plain = clip_tensions(allocate_cable_forces(wrench, lever, nominal, 1e-3, 1e3, 0), t_min,
                          t_max)
    residual = np.linalg.norm(cable_wrench(f, lever) - wrench)
    assert residual < 0.8 * np.linalg.norm(cable_wrench(plain, lever) - wrench)


def test_two_cables_give_the_least_squares_wrench():
    """Two cables cannot twist the load about the line through them: the rest is still met."""
    lever, nominal = _team(2)
    wrench = cable_wrench(nominal, lever) + jnp.array([1.0, 0.0, 1.0, 0.0, 0.0, 0.0])
    f = allocate_cable_forces(wrench, lever, nominal, 0.5, 20.0)
    assert np.all(np.isfinite(f))
    np.testing.assert_allclose(cable_wrench(f, lever)[:3], wrench[:3], atol=2e-4)
