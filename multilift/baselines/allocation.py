"""Cable-force allocation: a desired load wrench -> one force vector per cable, within bounds.

Cable i pulls the load at lever arm r_i (world frame, from the load's centre of mass) with the
force f_i = T_i q_i (tension T_i >= 0 along the unit vector q_i towards its MAV). The wrench is

    [F; M] = G f,   G = [[I, I, ...], [skew(r_1), skew(r_2), ...]]   ([6, 3N]),

which leaves 3N - 6 internal (squeezing) directions free. The allocation takes the minimum-norm
solution G^+ W, adds the part of a preferred internal distribution that lies in the null space
of G (it changes no wrench), then alternates projections between the wrench-exact affine set and
the tension bounds T_min <= |f_i| <= T_max. Where the bounds allow the wrench it is met
exactly; where they do not, the bounds win (the last projection is onto them).
"""

import jax.numpy as jnp


def skew(v: jnp.ndarray) -> jnp.ndarray:
    """Cross-product matrices [..., 3, 3] with skew(a) @ b = a x b."""
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    zero = jnp.zeros_like(x)
    return jnp.stack([jnp.stack([zero, -z, y], -1), jnp.stack([z, zero, -x], -1),
                      jnp.stack([-y, x, zero], -1)], -2)


def grasp_matrix(lever_arms: jnp.ndarray) -> jnp.ndarray:
    """G [6, 3N] mapping stacked cable forces [3N] to the load wrench [force (3), moment (3)]."""
    n = lever_arms.shape[0]
    forces = jnp.tile(jnp.eye(3), (1, n))
    moments = jnp.concatenate(list(skew(lever_arms)), axis=-1)
    return jnp.concatenate([forces, moments], axis=0)


def cable_wrench(forces: jnp.ndarray, lever_arms: jnp.ndarray) -> jnp.ndarray:
    """Wrench [6] (N, N m) of cable forces [N, 3] applied at lever arms [N, 3]."""
    return jnp.concatenate([forces.sum(0), jnp.cross(lever_arms, forces).sum(0)])


def clip_tensions(forces: jnp.ndarray, t_min: float, t_max: float) -> jnp.ndarray:
    """Forces [N, 3] with their magnitudes clipped into [t_min, t_max], directions kept."""
    norm = jnp.linalg.norm(forces, axis=-1, keepdims=True)
    return forces * jnp.clip(norm, t_min, t_max) / jnp.maximum(norm, 1e-9)


def allocate_cable_forces(wrench: jnp.ndarray, lever_arms: jnp.ndarray,
                          internal: jnp.ndarray, t_min: float, t_max: float,
                          iterations: int = 8) -> jnp.ndarray:
    """Cable forces [N, 3] (world, N) that produce `wrench` [6] within the tension bounds.

    Args:
      wrench: desired [force (3), moment about the centre of mass (3)], world frame.
      lever_arms: [N, 3] attachment points minus the load's centre of mass, world frame.
      internal: [N, 3] preferred force distribution (e.g. the nominal hover forces); only its
        null-space part is kept, so it sets the squeeze between cables, never the wrench.
      t_min, t_max: tension bounds (N); t_min > 0 keeps every cable taut.
      iterations: alternating projections (wrench set <-> bounds) after the first solution.
    """
    n = lever_arms.shape[0]
    g = grasp_matrix(lever_arms)
    g_pinv = jnp.linalg.pinv(g)
    null = jnp.eye(3 * n) - g_pinv @ g

    def to_wrench_set(f):  # orthogonal projection onto {f : G f = wrench}
        flat = f.reshape(-1)
        return (g_pinv @ wrench + null @ flat).reshape(n, 3)

    f = to_wrench_set(internal)
    for _ in range(iterations):
        f = to_wrench_set(clip_tensions(f, t_min, t_max))
    return clip_tensions(f, t_min, t_max)
