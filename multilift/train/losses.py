"""MAPPO maths as pure functions: GAE, per-agent clipped policy loss, clipped value loss,
advantage filtering. Axes: T time, B envs, N agents, M flattened agent-samples.
"""

import jax
import jax.numpy as jnp


def compute_gae(
    rewards: jax.Array,
    values: jax.Array,
    bootstrap_value: jax.Array,
    dones: jax.Array,
    truncation: jax.Array,
    truncation_values: jax.Array,
    discount: float,
    gae_lambda: float,
) -> tuple[jax.Array, jax.Array]:
    """Generalised advantage estimates per agent from a shared team reward.

    A time-out is a done for the recursion, but its reward gets `discount * V(last_obs)` added,
    so the value beyond the time limit is bootstrapped rather than taken as zero.

    Args:
      rewards: float32 [T, B] shared team reward of step t.
      values: float32 [T, B, N] V(s_t) per agent (denormalised).
      bootstrap_value: float32 [B, N] V(s_T) of the observation after the last step.
      dones: float32 [T, B] 1 where the episode ended at step t (failure or time-out).
      truncation: float32 [T, B] 1 where it ended by time-out only.
      truncation_values: float32 [T, B, N] V of the pre-reset observation of step t
        (used where truncation is 1).
      discount: gamma.
      gae_lambda: lambda.

    Returns:
      advantages [T, B, N], returns (= advantages + values) [T, B, N].
    """
    rewards = rewards[..., None] + discount * truncation[..., None] * truncation_values
    not_done = 1.0 - dones[..., None]
    next_values = jnp.concatenate([values[1:], bootstrap_value[None]], axis=0)
    deltas = rewards + discount * not_done * next_values - values

    def backward(next_advantage, x):
        delta, nd = x
        advantage = delta + discount * gae_lambda * nd * next_advantage
        return advantage, advantage

    _, advantages = jax.lax.scan(
        backward, jnp.zeros_like(bootstrap_value), (deltas, not_done), reverse=True
    )
    return advantages, advantages + values


def policy_loss(
    log_prob: jax.Array,
    old_log_prob: jax.Array,
    advantages: jax.Array,
    clip_ratio: float,
) -> tuple[jax.Array, dict]:
    """Clipped PPO surrogate with one ratio per agent-sample (MAPPO's per-agent ratio).

    Every element is one agent's own action at one step, so the ratio is
    exp(log pi(a_i | o_i) - log pi_old(a_i | o_i)), never the joint-action product.

    Args:
      log_prob, old_log_prob, advantages: float32 [M] (or any equal shape): the samples the
        loss sees, i.e. those the advantage filter kept (`advantage_filter_indices`).
      clip_ratio: epsilon of the clip.

    Returns:
      loss (scalar, mean over the samples), {"approx_kl", "clip_fraction"} over them.
    """
    log_ratio = log_prob - old_log_prob
    ratio = jnp.exp(log_ratio)
    surrogate = jnp.minimum(
        ratio * advantages, jnp.clip(ratio, 1.0 - clip_ratio, 1.0 + clip_ratio) * advantages
    )
    loss = -jnp.mean(surrogate)
    stats = {
        "approx_kl": jnp.mean((ratio - 1.0) - log_ratio),
        "clip_fraction": jnp.mean((jnp.abs(ratio - 1.0) > clip_ratio).astype(jnp.float32)),
    }
    return loss, stats


def value_loss(
    values: jax.Array, old_values: jax.Array, returns: jax.Array, clip_value: float
) -> jax.Array:
    """Squared error of the clipped value prediction (skrl's form, as the paper's code).

    The prediction may move at most clip_value from the rollout-time value:
    v_clipped = old + clip(v - old, -c, c); loss = mean((returns - v_clipped)^2).

    Args:
      values: float32 [M] current (normalised) predictions.
      old_values: float32 [M] rollout-time predictions, same normalisation.
      returns: float32 [M] targets, same normalisation.
      clip_value: c.
    """
    clipped = old_values + jnp.clip(values - old_values, -clip_value, clip_value)
    return jnp.mean((returns - clipped) ** 2)


def advantage_filter_indices(advantages: jax.Array, fraction: float) -> jax.Array:
    """Indices of the M - floor(fraction * M) samples of largest |advantage|.

    The policy loss then runs the actor on these samples only, so dropping half of them halves
    the actor's share of the update instead of masking work that was done anyway. Ties are
    broken by position, so exactly that many indices are returned (static shapes).

    Args:
      advantages: float32 [M].
      fraction: share of samples to drop, in [0, 1).

    Returns:
      int32 [M - floor(fraction * M)], in increasing order of |advantage|.
    """
    size = advantages.shape[0]
    drop = int(fraction * size)
    if drop == 0:
        return jnp.arange(size)
    return jnp.argsort(jnp.abs(advantages))[drop:]


def explained_variance(predictions: jax.Array, targets: jax.Array) -> jax.Array:
    """1 - Var[targets - predictions] / Var[targets] over all elements."""
    var = jnp.var(targets)
    return jnp.where(var > 0, 1.0 - jnp.var(targets - predictions) / var, 0.0)
