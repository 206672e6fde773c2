"""Actor (shared Gaussian policy) and critic MLPs built on brax.training.networks.MLP.

Agents fold into the batch axis: both networks map `[..., D] -> [..., out]`, so `[B, N, D]`
observations give one output per agent from shared parameters.
"""

import dataclasses
import functools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import jax
import jax.numpy as jnp
from brax.training import networks as brax_networks

from multilift.config_types import typed_config

Params = Any

_DTYPES = {"float32": jnp.float32, "bfloat16": jnp.bfloat16}
_LOG_SQRT_2PI = 0.5 * math.log(2.0 * math.pi)


@dataclass(frozen=True)
class ActorSpec:
    """Everything needed to rebuild the actor from disk (written as network.json)."""

    obs_size: int
    action_size: int
    num_agents: int
    hidden: tuple[int, ...]
    activation: str
    dtype: str = "float32"
    init_log_std: float = 0.0
    min_log_std: float = -20.0
    max_log_std: float = 2.0
    obs_clip: float = 5.0
    normalize_observations: bool = True

    def to_dict(self) -> dict:
        """JSON-friendly dict."""
        return {k: list(v) if isinstance(v, tuple) else v
                for k, v in dataclasses.asdict(self).items()}

    @classmethod
    def from_dict(cls, values: dict) -> "ActorSpec":
        """Inverse of to_dict (network.json); unknown keys raise ValueError naming them."""
        return typed_config(cls, values, "network")


@dataclass(frozen=True)
class Network:
    """A pure `init(key) -> params` / `apply(params, x) -> y` pair."""

    init: Callable[[jax.Array], Params]
    apply: Callable[..., Any]


def _mlp_apply(module, dtype, params, x):
    """Run `module` with params and input cast to `dtype`; f32 output (mixed precision)."""
    cast = jax.tree_util.tree_map(lambda p: p.astype(dtype), params)
    return module.apply(cast, x.astype(dtype)).astype(jnp.float32)


def make_actor(spec: ActorSpec) -> Network:
    """Shared Gaussian actor with a learned, state-independent log-std.

    apply(params, obs [..., Da]) -> (mean [..., A], log_std [A])
    """
    module = brax_networks.MLP(
        layer_sizes=tuple(spec.hidden) + (spec.action_size,),
        activation=brax_networks.ACTIVATION[spec.activation],
        # A small output layer starts the policy near mean 0, so early actions are not clipped.
        output_kernel_init=jax.nn.initializers.variance_scaling(0.01, "fan_in", "uniform"),
    )
    dtype = _DTYPES[spec.dtype]

    def init(key):
        mlp = module.init(key, jnp.zeros((1, spec.obs_size)))
        return {"mlp": mlp,
                "log_std": jnp.full((spec.action_size,), spec.init_log_std, jnp.float32)}

    def apply(params, obs):
        mean = _mlp_apply(module, dtype, params["mlp"], obs)
        log_std = jnp.clip(params["log_std"], spec.min_log_std, spec.max_log_std)
        return mean, log_std

    return Network(init=init, apply=apply)


def make_critic(obs_size: int, hidden: tuple[int, ...], activation: str,
                dtype: str = "float32") -> Network:
    """Value MLP: apply(params, obs [..., Dc]) -> value [...] (one per agent)."""
    module = brax_networks.MLP(
        layer_sizes=tuple(hidden) + (1,),
        activation=brax_networks.ACTIVATION[activation],
    )
    compute_dtype = _DTYPES[dtype]

    def init(key):
        return module.init(key, jnp.zeros((1, obs_size)))

    def apply(params, obs):
        return _mlp_apply(module, compute_dtype, params, obs)[..., 0]

    return Network(init=init, apply=apply)


def gaussian_log_prob(mean: jax.Array, log_std: jax.Array, x: jax.Array) -> jax.Array:
    """Diagonal-Gaussian log density summed over the action axis: [..., A] -> [...]."""
    z = (x - mean) * jnp.exp(-log_std)
    return jnp.sum(-0.5 * z**2 - log_std - _LOG_SQRT_2PI, axis=-1)


def gaussian_entropy(log_std: jax.Array) -> jax.Array:
    """Entropy of a diagonal Gaussian with the given log-std [A] (a scalar)."""
    return jnp.sum(log_std + 0.5 + _LOG_SQRT_2PI)


def normalize(x: jax.Array, mean: jax.Array, std: jax.Array, clip: float) -> jax.Array:
    """Standardise with running statistics and clip to +-clip."""
    return jnp.clip((x - mean) / std, -clip, clip)


@dataclass(frozen=True, eq=False)
class Policy:
    """A deterministic controller as a pure function and its weights: `policy(obs)` is
    `apply(params, obs)`. Rollouts take `params` as an argument, so one compiled program serves
    every set of weights of the same network (untrained, periodic and final evaluations)."""

    apply: Callable[[Params, jax.Array], jax.Array]
    params: Params

    def __call__(self, obs: jax.Array) -> jax.Array:
        return self.apply(self.params, jnp.asarray(obs, jnp.float32))


@functools.cache
def _deterministic_apply(spec: ActorSpec) -> Callable[[Params, jax.Array], jax.Array]:
    """One jitted `(weights, obs) -> mean action` per network spec."""
    actor = make_actor(spec)

    @jax.jit
    def apply(weights, obs):
        params, obs_mean, obs_std = weights
        if spec.normalize_observations:
            obs = normalize(obs, obs_mean, obs_std, spec.obs_clip)
        mean, _ = actor.apply(params, obs)
        return jnp.clip(mean, -1.0, 1.0)

    return apply


def make_policy_fn(spec: ActorSpec, params: Params, obs_mean: jax.Array,
                   obs_std: jax.Array) -> Policy:
    """Deterministic policy: obs_actor [..., N, Da] -> action [..., N, A] in [-1, 1].

    Scalar statistics broadcast to the observation size, so an untrained policy (mean 0, std 1)
    and a trained one share one compiled rollout.
    """
    def stat(x):
        return jnp.broadcast_to(jnp.asarray(x, jnp.float32), (spec.obs_size,))

    return Policy(_deterministic_apply(spec), (params, stat(obs_mean), stat(obs_std)))
