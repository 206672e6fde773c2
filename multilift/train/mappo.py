"""MAPPO update: one jitted `training_step` = rollout scan + GAE + epochs x minibatches of SGD.

Data parallel through `jax.shard_map` over the local devices: every device steps its own slice
of the envs, gradients and running-statistic updates are averaged over the device axis, so the
parameters stay identical everywhere. The maths lives in losses.py; the loop in runner.py.

The tunable PPO hyper-parameters (`HYPERPARAMETERS`: learning rates, ratio clip, entropy bonus)
are data of the state (`TrainState.hyper`), not constants of the programs, so runs that differ
only in them (a `+tune=ppo` study) share one compiled `init` and `training_step`.
"""

import functools
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
import optax
from brax.envs.base import State
from brax.training import gradients
from brax.training.acme import running_statistics
from flax import struct
from jax.sharding import Mesh, NamedSharding
from jax.sharding import PartitionSpec as P

from multilift.envs.wrappers import with_task_data
from multilift.train import losses
from multilift.train.config import TrainConfig, check_critic_samples
from multilift.train.networks import (
    ActorSpec,
    gaussian_entropy,
    gaussian_log_prob,
    make_actor,
    make_critic,
    normalize,
)

AXIS = "devices"
_STD_EPS = 1e-8
HYPERPARAMETERS = ("lr_actor", "lr_critic", "clip_ratio", "entropy_coef")  # TrainConfig fields


@struct.dataclass
class TrainState:
    """The full state of a run: restoring it continues the run bit for bit."""

    actor_params: Any
    critic_params: Any
    actor_opt_state: Any
    critic_opt_state: Any
    obs_stats: running_statistics.RunningStatisticsState  # {"actor": [Da], "critic": [Dc]}
    value_stats: running_statistics.RunningStatisticsState  # scalar value target
    env_state: State  # batched [num_envs, ...], split over devices
    key: jax.Array  # uint32 [2]
    iteration: jax.Array  # int32 [], iterations completed
    hyper: dict  # {name in HYPERPARAMETERS: float32 []}, set at init (a resume keeps them)


def _all_finite(tree: Any) -> jax.Array:
    leaves = [jnp.all(jnp.isfinite(x)) for x in jax.tree_util.tree_leaves(tree)
              if jnp.issubdtype(x.dtype, jnp.inexact)]
    return jnp.all(jnp.stack(leaves)) if leaves else jnp.array(True)


def _optimizer(max_grad_norm: float) -> optax.GradientTransformation:
    """Adam at unit step size: the learning rate (state data) scales its updates afterwards,
    which is bit for bit `optax.adam(lr)` (that one scales by -lr, this by -1 then lr)."""
    return optax.chain(optax.clip_by_global_norm(max_grad_norm), optax.adam(1.0))


def _scaled(updates: Any, lr: jax.Array) -> Any:
    return jax.tree_util.tree_map(lambda u: (lr * u).astype(u.dtype), updates)


def actor_spec(env: Any, cfg: TrainConfig) -> ActorSpec:
    """The shared actor of `env`'s agents under `cfg` (what MAPPO trains and exports)."""
    return ActorSpec(
        obs_size=int(env.observation_size["actor"]),
        action_size=int(env.action_size),
        num_agents=int(env.num_agents),
        hidden=cfg.actor_hidden,
        activation=cfg.activation,
        dtype=cfg.network_dtype,
        init_log_std=cfg.init_log_std,
        min_log_std=cfg.min_log_std,
        max_log_std=cfg.max_log_std,
        obs_clip=cfg.obs_clip,
        normalize_observations=cfg.normalize_observations,
    )


class MAPPO:
    """Builds the jitted `init` and `training_step` of MAPPO for one env and config."""

    def __init__(self, env: Any, cfg: TrainConfig):
        local = jax.local_devices()
        count = cfg.num_devices or len(local)
        if count > len(local):
            raise ValueError(
                f"train.num_devices={cfg.num_devices} but only {len(local)} local devices exist"
            )
        cfg.check_layout(env.num_agents, count)
        self.env = env
        self.task_data = getattr(env, "task_data", {})  # arguments of init, not constants
        self.hyper_data = {k: np.float32(getattr(cfg, k)) for k in HYPERPARAMETERS}  # as well
        self.cfg = cfg
        self.num_devices = count
        self.mesh = Mesh(np.array(local[:count]), (AXIS,))
        obs_size = env.observation_size
        self.num_agents = int(env.num_agents)
        self.action_size = int(env.action_size)
        self.actor_spec = actor_spec(env, cfg)
        self.critic_obs_size = int(obs_size["critic"])
        # A critic whose input is the same for every agent runs once per env step.
        self.critic_shared = bool(getattr(env, "critic_input_shared", False))
        check_critic_samples(cfg.critic_samples, self.critic_shared)
        self.actor = make_actor(self.actor_spec)
        self.critic = make_critic(
            self.critic_obs_size, cfg.critic_hidden, cfg.activation, cfg.network_dtype
        )
        self.actor_optimizer = _optimizer(cfg.max_grad_norm)
        self.critic_optimizer = _optimizer(cfg.max_grad_norm)
        self.state_specs = TrainState(
            actor_params=P(), critic_params=P(), actor_opt_state=P(), critic_opt_state=P(),
            obs_stats=P(), value_stats=P(), env_state=P(AXIS), key=P(), iteration=P(),
            hyper=P(),
        )
        self.state_shardings = jax.tree_util.tree_map(
            lambda spec: NamedSharding(self.mesh, spec), self.state_specs,
            is_leaf=lambda x: isinstance(x, P),
        )
        shard = functools.partial(jax.shard_map, mesh=self.mesh, check_vma=False)
        self.init = jax.jit(shard(self._init, in_specs=(P(), P(), P()),
                                       out_specs=self.state_specs))
        donate = (0,) if local[0].platform != "cpu" else ()
        self.training_step = jax.jit(
            shard(self._training_step, in_specs=(self.state_specs,),
                  out_specs=(self.state_specs, P(), P())),
            donate_argnums=donate,
        )

    # ---------------------------------------------------------------- helpers (traced)
    def _norm_obs(self, stats, obs: dict) -> tuple[jax.Array, jax.Array]:
        if not self.cfg.normalize_observations:
            return obs["actor"], obs["critic"]
        clip = self.cfg.obs_clip
        return (normalize(obs["actor"], stats.mean["actor"], stats.std["actor"], clip),
                normalize(obs["critic"], stats.mean["critic"], stats.std["critic"], clip))

    def _critic_raw(self, params, obs_critic: jax.Array) -> jax.Array:
        """Normalised value [..., N] of normalised critic observations [..., N, Dc]. A critic
        whose input is the same for every agent runs on the first agent's copy only."""
        if not self.critic_shared:
            return self.critic.apply(params, obs_critic)
        value = self.critic.apply(params, obs_critic[..., :1, :])
        return jnp.broadcast_to(value, obs_critic.shape[:-1])

    def _value(self, state: TrainState, obs_critic: jax.Array) -> jax.Array:
        """Denormalised value [..., N] of normalised critic observations [..., N, Dc]."""
        return self._denormalize(state, self._critic_raw(state.critic_params, obs_critic))

    def _denormalize(self, state: TrainState, value: jax.Array) -> jax.Array:
        if not self.cfg.normalize_values:
            return value
        return value * state.value_stats.std + state.value_stats.mean

    def _local_envs(self) -> int:
        return self.cfg.num_envs // self.num_devices

    # ---------------------------------------------------------------- init
    def _init(self, key: jax.Array, task: dict, hyper: dict) -> TrainState:
        k_actor, k_critic, k_env, k_train = jax.random.split(key, 4)
        actor_params = self.actor.init(k_actor)
        critic_params = self.critic.init(k_critic)
        env_keys = jax.random.split(k_env, self.cfg.num_envs)
        start = jax.lax.axis_index(AXIS) * self._local_envs()
        env_keys = jax.lax.dynamic_slice_in_dim(env_keys, start, self._local_envs())
        env_state = with_task_data(self.env.reset(env_keys), task)
        obs_stats = running_statistics.init_state(
            {"actor": jnp.zeros(self.actor_spec.obs_size),
             "critic": jnp.zeros(self.critic_obs_size)}, std_eps=_STD_EPS)
        # Seeding the scaler with the spawn observations keeps the first rollout's inputs O(1).
        obs_stats = running_statistics.update(
            obs_stats, {"actor": env_state.obs["actor"], "critic": env_state.obs["critic"]},
            pmap_axis_name=AXIS)
        return TrainState(
            actor_params=actor_params,
            critic_params=critic_params,
            actor_opt_state=self.actor_optimizer.init(actor_params),
            critic_opt_state=self.critic_optimizer.init(critic_params),
            obs_stats=obs_stats,
            value_stats=running_statistics.init_state(jnp.zeros(()), std_eps=_STD_EPS),
            env_state=env_state,
            key=k_train,
            iteration=jnp.zeros((), jnp.int32),
            hyper=dict(hyper),  # float32 scalars (hyper_data)
        )

    # ---------------------------------------------------------------- rollout
    def _rollout(self, state: TrainState, key: jax.Array):
        """Scan the envs for rollout_steps; returns (final env state, transitions [T, ...])."""

        def rollout_step(carry, _):
            env_state, key = carry
            key, k_act = jax.random.split(key)
            obs_actor, obs_critic = self._norm_obs(state.obs_stats, env_state.obs)
            mean, log_std = self.actor.apply(state.actor_params, obs_actor)
            raw = mean + jnp.exp(log_std) * jax.random.normal(k_act, mean.shape)
            value_raw = self._critic_raw(state.critic_params, obs_critic)
            next_state = self.env.step(env_state, jnp.clip(raw, -1.0, 1.0))
            _, last_critic = self._norm_obs(state.obs_stats, next_state.info["last_obs"])
            transition = {
                "obs": env_state.obs,
                "action": raw,
                "log_prob": gaussian_log_prob(mean, log_std, raw),
                "value_raw": value_raw,
                "value": self._denormalize(state, value_raw),
                "reward": next_state.reward,
                "done": next_state.done,
                "truncation": next_state.info["truncation"],
                "truncation_value": self._value(state, last_critic),
                "episode_return": next_state.info["episode_return"],
                "episode_length": next_state.info["episode_length"],
                "metrics": next_state.metrics,
            }
            return (next_state, key), transition

        (env_state, _), data = jax.lax.scan(
            rollout_step, (state.env_state, key), None, length=self.cfg.rollout_steps
        )
        return env_state, data

    def _rollout_metrics(self, data: dict) -> dict:
        """Team-level rollout statistics over all devices: per step, or per ended episode."""
        done = data["done"]
        ended = jax.lax.psum(jnp.sum(done), AXIS)

        def per_episode(x):
            return jax.lax.psum(jnp.sum(done * x), AXIS) / jnp.maximum(ended, 1.0)

        def per_step(x):
            return jax.lax.pmean(jnp.mean(x), AXIS)

        metrics = {
            "episode/count": ended,
            "episode/return": per_episode(data["episode_return"]),
            "episode/length": per_episode(data["episode_length"]),
            "rollout/reward": per_step(data["reward"]),
        }
        for name, value in data["metrics"].items():
            average = per_episode if name.startswith("termination/") else per_step
            metrics[name] = average(value)
        return metrics

    # ---------------------------------------------------------------- SGD
    def _actor_loss(self, params, batch: dict, hyper: dict):
        """Policy loss on the samples the advantage filter kept (`_actor_batch`)."""
        mean, log_std = self.actor.apply(params, batch["obs_actor"])
        log_prob = gaussian_log_prob(mean, log_std, batch["action"])
        loss, stats = losses.policy_loss(
            log_prob, batch["log_prob"], batch["advantage"], hyper["clip_ratio"])
        entropy = gaussian_entropy(log_std)
        stats.update(policy=loss, entropy=entropy, action_std=jnp.mean(jnp.exp(log_std)))
        return loss - hyper["entropy_coef"] * entropy, stats

    def _critic_loss(self, params, batch: dict):
        value = self.critic.apply(params, batch["obs_critic"])
        loss = losses.value_loss(value, batch["value"], batch["return"], self.cfg.clip_value)
        return self.cfg.value_loss_coef * loss, {"value": loss}

    def _actor_batch(self, batch: dict) -> dict:
        """Advantage filter: the actor sees only the kept samples of the mini-batch."""
        kept = losses.advantage_filter_indices(batch["advantage"], self.cfg.advantage_filter)
        return {k: v[kept] for k, v in batch.items()}

    def _accumulated(self, grad_fn, params, batch: dict, *args):
        """(stats, grads) of a mean loss over batch, averaged over cfg.microbatches equal
        chunks taken in sequence. Each chunk's loss and stats are means over it, so their
        average is the whole batch's: the same update as one pass, with a chunk's activations
        in memory instead of the batch's."""
        count = self.cfg.microbatches
        if count == 1:
            (_, stats), grads = grad_fn(params, batch, *args)
            return stats, grads

        def one(_, chunk):
            (_, stats), grads = grad_fn(params, chunk, *args)
            return None, (stats, grads)

        chunks = jax.tree_util.tree_map(lambda x: x.reshape((count, -1) + x.shape[1:]), batch)
        _, per_chunk = jax.lax.scan(one, None, chunks)  # count copies of grads: parameter-sized
        return jax.tree_util.tree_map(lambda x: jnp.mean(x, axis=0), per_chunk)

    def _sgd(self, state: TrainState, actor_data: dict, critic_data: dict, key: jax.Array):
        """epochs x minibatches of separate actor and critic updates over flat samples: the
        actor's [M] (agent-samples), the critic's [M] or, per state, [M / N]. Samples of equal
        count share one shuffle per epoch; the critic's per-state samples have their own."""
        actor_grad = gradients.loss_and_pgrad(self._actor_loss, AXIS, has_aux=True)
        critic_grad = gradients.loss_and_pgrad(self._critic_loss, AXIS, has_aux=True)
        actor_count = jax.tree_util.tree_leaves(actor_data)[0].shape[0]
        critic_count = jax.tree_util.tree_leaves(critic_data)[0].shape[0]
        hyper = state.hyper

        def minibatch_step(carry, batches):
            actor_params, critic_params, actor_opt, critic_opt = carry
            actor_batch, critic_batch = batches
            actor_stats, a_grads = self._accumulated(
                actor_grad, actor_params, self._actor_batch(actor_batch), hyper)
            critic_stats, c_grads = self._accumulated(critic_grad, critic_params, critic_batch)
            updates, actor_opt = self.actor_optimizer.update(a_grads, actor_opt)
            actor_params = optax.apply_updates(actor_params, _scaled(updates, hyper["lr_actor"]))
            updates, critic_opt = self.critic_optimizer.update(c_grads, critic_opt)
            critic_params = optax.apply_updates(critic_params,
                                                _scaled(updates, hyper["lr_critic"]))
            stats = {**actor_stats, **critic_stats,
                     "grad_norm_actor": optax.global_norm(a_grads),
                     "grad_norm_critic": optax.global_norm(c_grads)}
            return (actor_params, critic_params, actor_opt, critic_opt), stats

        def shuffled(tree, order):
            return jax.tree_util.tree_map(
                lambda x: x[order].reshape((self.cfg.minibatches, -1) + x.shape[1:]), tree)

        def sgd_step(carry, key):
            order = jax.random.permutation(key, actor_count)
            critic_order = order if critic_count == actor_count else jax.random.permutation(
                jax.random.fold_in(key, 1), critic_count)
            batches = (shuffled(actor_data, order), shuffled(critic_data, critic_order))
            return jax.lax.scan(minibatch_step, carry, batches)

        carry = (state.actor_params, state.critic_params, state.actor_opt_state,
                 state.critic_opt_state)
        carry, stats = jax.lax.scan(sgd_step, carry, jax.random.split(key, self.cfg.epochs))
        stats = jax.tree_util.tree_map(lambda x: jax.lax.pmean(jnp.mean(x), AXIS), stats)
        return carry, stats

    # ---------------------------------------------------------------- one iteration
    def _training_step(self, state: TrainState):
        """Rollout, GAE, normaliser updates and SGD; returns (state, metrics, health flags)."""
        cfg = self.cfg
        key, k_rollout, k_sgd = jax.random.split(state.key, 3)
        device = jax.lax.axis_index(AXIS)
        env_state, data = self._rollout(state, jax.random.fold_in(k_rollout, device))

        _, final_critic = self._norm_obs(state.obs_stats, env_state.obs)
        advantages, returns = losses.compute_gae(
            data["reward"], data["value"], self._value(state, final_critic), data["done"],
            data["truncation"], data["truncation_value"], cfg.discount, cfg.gae_lambda)

        # The value clip is centred on what the critic output in the rollout (the start of this
        # update), not on that value re-expressed in the updated scaler: after a shift of the
        # scaler the latter can sit outside the clip window and stall the critic.
        value_stats = state.value_stats
        targets = returns
        if cfg.normalize_values:
            value_stats = running_statistics.update(value_stats, returns, pmap_axis_name=AXIS)
            targets = (returns - value_stats.mean) / value_stats.std
        if cfg.normalize_advantages:
            mean = jax.lax.pmean(jnp.mean(advantages), AXIS)
            var = jax.lax.pmean(jnp.mean((advantages - mean) ** 2), AXIS)
            advantages = (advantages - mean) / (jnp.sqrt(var) + 1e-8)

        # Inputs exactly as the rollout saw them, so the first epoch's ratio is 1.
        obs_actor, obs_critic = self._norm_obs(state.obs_stats, data["obs"])
        actor_samples = _flat_samples({"obs_actor": obs_actor, "action": data["action"]},
                                      {"log_prob": data["log_prob"], "advantage": advantages})
        critic_vectors = {"obs_critic": obs_critic}
        critic_scalars = {"value": data["value_raw"], "return": targets}
        if cfg.critic_samples == "per_state":  # every agent's copy is the same: keep the first
            critic_vectors = {k: v[..., :1, :] for k, v in critic_vectors.items()}
            critic_scalars = {k: v[..., :1] for k, v in critic_scalars.items()}
        (actor_params, critic_params, actor_opt, critic_opt), sgd_stats = self._sgd(
            state, actor_samples, _flat_samples(critic_vectors, critic_scalars),
            jax.random.fold_in(k_sgd, device))

        obs_stats = state.obs_stats
        if cfg.normalize_observations:
            obs_stats = running_statistics.update(
                obs_stats, {"actor": data["obs"]["actor"], "critic": data["obs"]["critic"]},
                pmap_axis_name=AXIS)

        new_state = TrainState(
            actor_params=actor_params, critic_params=critic_params,
            actor_opt_state=actor_opt, critic_opt_state=critic_opt,
            obs_stats=obs_stats, value_stats=value_stats, env_state=env_state, key=key,
            iteration=state.iteration + 1, hyper=state.hyper,
        )
        metrics = self._rollout_metrics(data)
        metrics.update({f"losses/{k}": v for k, v in sgd_stats.items() if k != "action_std"})
        metrics["policy/action_std"] = sgd_stats["action_std"]
        metrics["losses/explained_variance"] = jax.lax.pmean(
            losses.explained_variance(data["value"], returns), AXIS)
        health = {
            "env/reward": jax.lax.pmin(_all_finite(data["reward"]).astype(jnp.int32), AXIS) > 0,
            "losses/policy": jnp.isfinite(sgd_stats["policy"]),
            "losses/value": jnp.isfinite(sgd_stats["value"]),
            "params/actor": _all_finite((actor_params, actor_opt)),
            "params/critic": _all_finite((critic_params, critic_opt)),
            "normalizers": _all_finite((obs_stats, value_stats)),
        }
        return new_state, metrics, health

    # ---------------------------------------------------------------- host side
    def init_state(self, seed: int) -> TrainState:
        """Fresh training state from an integer seed, laid out over the device mesh."""
        return self.init(jax.random.PRNGKey(seed), self.task_data, self.hyper_data)

    def with_fresh_envs(self, state: TrainState, seed: int) -> TrainState:
        """`state` on envs spawned afresh, as a fresh run spawns them, keyed by `seed` and the
        state's iteration (for a checkpoint restored without its env states)."""
        iteration = int(jax.device_get(state.iteration))
        key = jax.random.fold_in(jax.random.PRNGKey(seed), iteration)
        return state.replace(env_state=self.init(key, self.task_data, self.hyper_data).env_state)

    def abstract_state(self) -> TrainState:
        """Shapes, dtypes and shardings of the state: the restore target of a checkpoint, and
        what the training step is compiled for (fresh or restored, one program)."""
        shapes = jax.eval_shape(self.init, jax.random.PRNGKey(0), self.task_data,
                                self.hyper_data)
        return abstract_of(shapes, self.state_shardings)

    def policy_arrays(self, state: TrainState) -> tuple[Any, np.ndarray, np.ndarray]:
        """(actor params, actor obs mean [Da], actor obs std [Da]) as host numpy arrays."""
        params, stats = jax.device_get((state.actor_params, state.obs_stats))
        return params, np.asarray(stats.mean["actor"]), np.asarray(stats.std["actor"])


def leaf_shardings(tree: Any, shardings: Any) -> Any:
    """One NamedSharding per leaf of `tree` (`shardings`, a state's, is only a prefix of it)."""
    return jax.tree_util.tree_map(
        lambda sharding, sub: jax.tree_util.tree_map(lambda _: sharding, sub),
        shardings, tree, is_leaf=lambda x: isinstance(x, NamedSharding))


def abstract_of(shapes: Any, shardings: Any) -> Any:
    """`shapes` (from `jax.eval_shape`) as ShapeDtypeStructs laid out by `shardings`.

    The training steps are lowered for this rather than for the state at hand: a fresh
    state's arrays and a restored one's carry equivalent but differently written shardings
    (on one device, P() against P(None, 'devices')), which would lower to different programs
    and miss the persistent compilation cache on every resume."""
    return jax.tree_util.tree_map(
        lambda x, s: jax.ShapeDtypeStruct(x.shape, x.dtype, sharding=s),
        shapes, leaf_shardings(shapes, shardings))


def _flat_samples(vectors: dict, scalars: dict) -> dict:
    """Vectors [T, B, N, D] and scalars [T, B, N] -> samples [T * B * N, D] and [T * B * N]:
    agents fold into the sample axis."""
    samples = {k: v.reshape((-1, v.shape[-1])) for k, v in vectors.items()}
    samples.update({k: v.reshape(-1) for k, v in scalars.items()})
    return samples
