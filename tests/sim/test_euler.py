import jax.numpy as jnp
import numpy as np
import pytest

from multilift.sim.euler import quat_from_euler
from multilift.sim.rotations import quat_to_mat


def _rz(a):
    return np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])


def _rx(a):
    return np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])


def _ry(a):
    return np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])


@pytest.mark.parametrize("xp, atol", [(np, 1e-12), (jnp, 1e-6)])
def test_quat_from_euler_hand_computed(xp, atol):
    c = np.sqrt(0.5)
    np.testing.assert_allclose(quat_from_euler(np.pi / 2, 0, 0, xp=xp), [c, c, 0, 0], atol=atol)
    np.testing.assert_allclose(quat_from_euler(0, 0, np.pi / 2, xp=xp), [c, 0, 0, c], atol=atol)
    # Rz(90) Rx(90) cycles x -> y -> z -> x: 120 deg about (1, 1, 1), i.e. (1/2, 1/2, 1/2, 1/2).
    np.testing.assert_allclose(quat_from_euler(np.pi / 2, 0, np.pi / 2, xp=xp), [0.5] * 4,
                               atol=atol)


def test_quat_from_euler_is_rz_ry_rx_on_the_host_in_float64():
    roll, pitch, yaw = 0.3, -0.7, 2.1
    q = quat_from_euler(roll, pitch, yaw)
    assert isinstance(q, np.ndarray) and q.dtype == np.float64
    np.testing.assert_allclose(np.asarray(quat_to_mat(jnp.asarray(q))),
                               _rz(yaw) @ _ry(pitch) @ _rx(roll), atol=1e-6)
