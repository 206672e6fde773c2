import jax.numpy as jnp
import numpy as np
import pytest

from multilift.sim.euler import quat_from_euler


@pytest.mark.parametrize("xp, atol", [(np, 1e-12), (jnp, 1e-6)])
def test_quat_from_euler_hand_computed(xp, atol):
    c = np.sqrt(0.5)
    np.testing.assert_allclose(quat_from_euler(np.pi / 2, 0, 0, xp=xp), [c, c, 0, 0], atol=atol)
    np.testing.assert_allclose(quat_from_euler(0, 0, np.pi / 2, xp=xp), [c, 0, 0, c], atol=atol)
    # Rz(90) Rx(90) cycles x -> y -> z -> x: 120 deg about (1, 1, 1), i.e. (1/2, 1/2, 1/2, 1/2).
    np.testing.assert_allclose(quat_from_euler(np.pi / 2, 0, np.pi / 2, xp=xp), [0.5] * 4,
                               atol=atol)


def test_quat_from_euler_stays_numpy_float64_on_the_host():
    # Rz Ry Rx at general angles: tests/eval/test_references.py, through the setpoint goal.
    q = quat_from_euler(0.3, -0.7, 2.1)
    assert isinstance(q, np.ndarray) and q.dtype == np.float64
