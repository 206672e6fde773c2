"""The jitted MAPPO update: config validation, mixed precision, data parallelism."""

import json
import os
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from multilift.train.config import TrainConfig
from multilift.train.mappo import MAPPO
from tests.train.conftest import tiny

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"activation": "swishy"}, "train.activation='swishy' is unknown; allowed"),
        ({"network_dtype": "float16"}, "train.network_dtype='float16' is unknown"),
        ({"advantage_filter": 1.0}, "train.advantage_filter=1.0 must be in [0, 1)"),
        ({"advantage_filter": -0.1}, "train.advantage_filter"),
        ({"num_envs": 6, "num_devices": 4}, "train.num_envs=6 is not divisible"),
        ({"epochs": 0}, "train.epochs=0 must be >= 1"),
        ({"discount": 1.5}, "train.discount=1.5"),
        ({"actor_hidden": ()}, "train.actor_hidden"),
        ({"min_log_std": 3.0}, "train.min_log_std"),
        ({"num_envs": 2.5}, "train.num_envs=2.5 must be an integer"),
        ({"critic_samples": "per_env"}, "train.critic_samples='per_env' is unknown; allowed"),
    ],
)
def test_config_errors_name_the_key(changes, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        tiny(**changes)


def test_minibatches_must_divide_the_batch(toy_env):
    # 5 envs x 16 steps x 2 agents = 160 agent-samples: 3 minibatches do not divide it.
    with pytest.raises(ValueError, match=r"train\.minibatches=3 does not divide .* 160"):
        MAPPO(toy_env, tiny(num_envs=5, minibatches=3))
    with pytest.raises(ValueError, match="train.num_devices=8 but only"):
        MAPPO(toy_env, tiny(num_devices=8))


def test_config_round_trips_through_dict():
    assert tiny(total_env_steps=1e6).total_env_steps == 1_000_000  # YAML's 1e6 is a float
    cfg = tiny(actor_hidden=(8, 4))
    assert TrainConfig.from_dict(json.loads(json.dumps(cfg.to_dict()))) == cfg
    with pytest.raises(ValueError, match=r"unknown train key\(s\) \['lr'\]; allowed: \['act"):
        TrainConfig.from_dict({"lr": 1.0})


def _lowered(algos) -> tuple[list[str], list[str]]:
    """The text of each algo's lowered init and training_step."""
    key = jax.random.PRNGKey(0)
    return ([a.init.lower(key, a.task_data, a.hyper_data).as_text() for a in algos],
            [a.training_step.lower(a.abstract_state()).as_text() for a in algos])


def test_reward_weights_leave_the_training_programs_unchanged():
    """Runs that differ only in their reward weights (a tuning study) lower init and
    training_step to the same programs (one persistent-cache entry each); each run's weights
    are data of its state."""
    from multilift.envs import make_env
    from multilift.envs.wrappers import TrainingEnv

    cfg = tiny(num_envs=4, rollout_steps=2, epochs=1, minibatches=1, actor_hidden=(8,),
               critic_hidden=(8,))
    rewards = ({}, {"pos_scale": 3.0, "thrust_scale": 0.05})
    algos = [MAPPO(TrainingEnv(make_env(team=2, history=1, reward=r), 16), cfg) for r in rewards]
    init, step = _lowered(algos)
    assert init[0] == init[1] and step[0] == step[1]
    assert algos[1].task_data["reward_weights"][[0, 8]].tolist() == pytest.approx([3.0, 0.05])


def test_ppo_hyperparameters_leave_the_programs_unchanged_and_act(toy_env):
    """A `+tune=ppo` study: runs differing only in learning rates, ratio clip and entropy bonus
    lower to the same programs, and each run's values (state data) change its update."""
    base = tiny(epochs=1, minibatches=2)
    other = tiny(epochs=1, minibatches=2, lr_actor=1e-4, lr_critic=2e-2, clip_ratio=0.3,
                 entropy_coef=0.05)
    algos = [MAPPO(toy_env, cfg) for cfg in (base, other)]
    init, step = _lowered(algos)
    assert init[0] == init[1] and step[0] == step[1]
    states = [a.init_state(0) for a in algos]
    assert float(states[1].hyper["clip_ratio"]) == pytest.approx(0.3)
    # One compiled program (the first algo's) runs both states: only their data differ.
    after = [jax.device_get(algos[0].training_step(s)[0]) for s in states]
    moved = [jax.tree_util.tree_map(lambda a, b: float(np.max(np.abs(a - b))), s0, s1)
             for s0, s1 in zip(jax.device_get(states), after, strict=True)]
    # Adam's first steps move a parameter by ~lr each: the largest moves scale with the rates.
    critic = [max(jax.tree_util.tree_leaves(m.critic_params)) for m in moved]
    actor = [max(jax.tree_util.tree_leaves(m.actor_params)) for m in moved]
    assert critic[1] / critic[0] == pytest.approx(2e-2 / 3e-3, rel=0.1)
    assert actor[1] / actor[0] == pytest.approx(1e-4 / 3e-3, rel=0.1)


def test_unit_adam_scaled_by_the_learning_rate_is_adam():
    """The optimizer runs Adam at step 1 and scales by the state's learning rate afterwards:
    bit for bit optax.adam(lr) over several steps."""
    import optax

    from multilift.train.mappo import _optimizer, _scaled

    params = {"w": jnp.linspace(-1.0, 1.0, 7)}
    reference, ours = optax.chain(optax.clip_by_global_norm(1.0), optax.adam(3e-4)), _optimizer(1.0)
    p_ref, p_ours = params, params
    s_ref, s_ours = reference.init(params), ours.init(params)
    for k in range(4):
        grads = {"w": jnp.sin(jnp.arange(7.0) * (k + 1)) * 3.0}
        u_ref, s_ref = reference.update(grads, s_ref)
        u_ours, s_ours = ours.update(grads, s_ours)
        p_ref = optax.apply_updates(p_ref, u_ref)
        p_ours = optax.apply_updates(p_ours, _scaled(u_ours, jnp.float32(3e-4)))
    np.testing.assert_array_equal(np.asarray(p_ref["w"]), np.asarray(p_ours["w"]))


def test_training_step_compiles_once(toy_env):
    """The state leaving an iteration has the types of the state entering it: no retrace."""
    algo = MAPPO(toy_env, tiny(epochs=1))
    state = algo.init_state(0)
    before = jax.tree_util.tree_map(lambda x: (x.dtype, x.shape, x.weak_type), state)
    state, _, _ = algo.training_step(state)
    after = jax.tree_util.tree_map(lambda x: (x.dtype, x.shape, x.weak_type), state)
    assert before == after


def largest_gap(a, b) -> float:
    """Largest absolute difference between two parameter trees of one structure."""
    gaps = jax.tree_util.tree_map(lambda x, y: np.max(np.abs(x - y)), a, b)
    return max(float(g) for g in jax.tree_util.tree_leaves(gaps))


def test_microbatches_give_the_same_update(toy_env):
    """Summing each mini-batch's gradient over 4 chunks is the one-pass update to rounding,
    while the update itself moves the parameters by orders of magnitude more."""
    start = MAPPO(toy_env, tiny(epochs=1)).init_state(0)
    results = []
    for count in (1, 4):
        algo = MAPPO(toy_env, tiny(epochs=1, microbatches=count))
        state, metrics, _ = algo.training_step(start)
        results.append(jax.device_get((state.actor_params, state.critic_params, metrics)))
    (actor1, critic1, metrics1), (actor4, critic4, metrics4) = results
    start_params = jax.device_get((start.actor_params, start.critic_params))

    moved = largest_gap((actor1, critic1), start_params)
    differ = largest_gap((actor1, critic1), (actor4, critic4))
    assert moved > 1e-3 and differ < 1e-4 * moved, (moved, differ)
    for name in ("losses/policy", "losses/value", "losses/approx_kl"):
        assert metrics4[name] == pytest.approx(metrics1[name], rel=1e-4, abs=1e-7), name


def test_microbatches_must_divide_both_batches(toy_env):
    # 32 envs x 16 steps x 2 agents / 4 minibatches = 256 samples; the actor keeps 128.
    with pytest.raises(ValueError, match=r"train\.microbatches=3 does not divide the mini-batch "
                                         r"of 256"):
        MAPPO(toy_env, tiny(microbatches=3))
    with pytest.raises(ValueError, match=r"advantage-filtered mini-batch of 171"):
        MAPPO(toy_env, tiny(microbatches=2, advantage_filter=1 / 3))
    with pytest.raises(ValueError, match=r"train\.microbatches=0 must be >= 1"):
        tiny(microbatches=0)


def test_shared_input_critic_runs_on_one_copy(shared_critic_env):
    """A critic whose input is the same for every agent runs on the first agent's copy; the
    value it gives every agent is the one the full batch gives, to rounding."""
    algo = MAPPO(shared_critic_env, tiny(epochs=1))
    assert algo.critic_shared
    state = algo.init_state(0)
    obs = state.env_state.obs["critic"]  # [B, N, Dc], the copies equal by construction
    once = np.asarray(algo._critic_raw(state.critic_params, obs))
    full = np.asarray(algo.critic.apply(state.critic_params, obs))
    assert once.shape == full.shape == obs.shape[:-1]
    np.testing.assert_allclose(once, full, rtol=1e-6, atol=1e-7)
    assert np.ptp(full[:, 0]) > 1e-3  # the values differ over the envs, so the check can fail


def test_per_state_critic_loss_is_the_per_agent_loss_of_all_copies(shared_critic_env):
    """Hand check of `critic_samples=per_state`: the critic's loss and gradient on S states
    once are those on the S states' N agent copies (what a per-agent mini-batch holding every
    copy of its states gives)."""
    algo = MAPPO(shared_critic_env, tiny(epochs=1))
    params = algo.critic.init(jax.random.PRNGKey(1))
    keys = jax.random.split(jax.random.PRNGKey(2), 3)
    states = 24
    batch = {"obs_critic": jax.random.normal(keys[0], (states, algo.critic_obs_size)),
             "value": jax.random.normal(keys[1], (states,)),
             "return": jax.random.normal(keys[2], (states,))}
    copies = jax.tree_util.tree_map(lambda x: jnp.repeat(x, algo.num_agents, axis=0), batch)
    grad = jax.value_and_grad(lambda p, b: algo._critic_loss(p, b)[0])
    loss_once, grads_once = grad(params, batch)
    loss_copies, grads_copies = grad(params, copies)
    assert float(loss_once) == pytest.approx(float(loss_copies), rel=1e-6)
    for a, b in zip(jax.tree_util.tree_leaves(grads_once),
                    jax.tree_util.tree_leaves(grads_copies), strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-5, atol=1e-7)


def test_per_state_critic_changes_only_the_critic_update(shared_critic_env):
    """One iteration from the same state: the actor's update is the per-agent run's (the same
    shuffle, advantages from the same rollout), the critic's is not (its own samples)."""
    start = MAPPO(shared_critic_env, tiny(epochs=1)).init_state(0)
    results = {}
    for mode in ("per_agent", "per_state"):
        algo = MAPPO(shared_critic_env, tiny(epochs=1, critic_samples=mode))
        state, metrics, health = algo.training_step(start)
        assert all(bool(v) for v in jax.device_get(health).values()), mode
        results[mode] = jax.device_get((state.actor_params, state.critic_params, metrics))
    (actor_a, critic_a, metrics_a), (actor_s, critic_s, metrics_s) = results.values()
    for a, b in zip(jax.tree_util.tree_leaves(actor_a), jax.tree_util.tree_leaves(actor_s),
                    strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-6, atol=1e-7)
    assert metrics_s["losses/policy"] == pytest.approx(metrics_a["losses/policy"], rel=1e-6)
    start_critic = jax.device_get(start.critic_params)

    moved, differ = largest_gap(critic_s, start_critic), largest_gap(critic_s, critic_a)
    assert moved > 1e-3 and differ > 1e-2 * moved, (moved, differ)


def test_per_state_critic_needs_a_shared_input_and_whole_minibatches(toy_env,
                                                                    shared_critic_env):
    with pytest.raises(ValueError, match=r"train\.critic_samples=per_state needs a critic whose "
                                         r"input is the same for every agent"):
        MAPPO(toy_env, tiny(critic_samples="per_state"))
    # 5 envs x 16 steps = 80 env steps (160 agent-samples): 32 mini-batches split only the latter.
    MAPPO(shared_critic_env, tiny(num_envs=5, minibatches=32))
    with pytest.raises(ValueError, match=r"train\.minibatches=32 does not divide the per-device "
                                         r"80 env steps"):
        MAPPO(shared_critic_env, tiny(num_envs=5, minibatches=32, critic_samples="per_state"))


def test_training_step_bfloat16(toy_env):
    algo = MAPPO(toy_env, tiny(network_dtype="bfloat16", epochs=1))
    state = algo.init_state(0)
    state, metrics, health = algo.training_step(state)
    metrics, health = jax.device_get((metrics, health))
    assert all(health.values()), health
    assert all(np.isfinite(v) for v in metrics.values())
    dtypes = {x.dtype for x in jax.tree_util.tree_leaves((state.actor_params, state.critic_params))}
    assert dtypes == {jnp.dtype(jnp.float32)}
    assert int(state.iteration) == 1


_TWO_DEVICES = textwrap.dedent("""
    import json, sys
    import jax
    from multilift.train.mappo import MAPPO
    from multilift.train.runner import train
    from tests.train.conftest import tiny
    from tests.train.toy_env import make_toy_env

    assert jax.local_device_count() == 2, jax.devices()
    env = make_toy_env(16)
    run_dir = sys.argv[1]
    cfg = tiny(num_devices=2, total_env_steps=32 * 16 * 2, checkpoint_every=1, epochs=2)
    first = train(env, cfg, run_dir, progress=False)
    # Resume restores the env state split over both devices.
    second = train(env, tiny(num_devices=2, total_env_steps=32 * 16 * 3, checkpoint_every=1,
                             epochs=2), run_dir, resume=True, progress=False)
    state = MAPPO(env, cfg).init_state(0)
    obs = state.env_state.obs["actor"]
    layout = {"env_devices": len(obs.sharding.device_set),
              "env_shard_rows": obs.addressable_shards[0].data.shape[0],
              "params_replicated": all(x.sharding.is_fully_replicated
                                       for x in jax.tree_util.tree_leaves(state.actor_params))}
    print("RESULT" + json.dumps({"first": first, "second": second, "layout": layout}))
""")


def test_two_device_data_parallel(tmp_path):
    env = {**os.environ, "XLA_FLAGS": "--xla_force_host_platform_device_count=2",
           "JAX_PLATFORMS": "cpu", "PYTHONPATH": str(REPO),
           # The resumed run compiles the same programs again: load them from a private cache.
           "JAX_COMPILATION_CACHE_DIR": str(tmp_path / "jax_cache"),
           "JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS": "0",
           "JAX_PERSISTENT_CACHE_MIN_ENTRY_SIZE_BYTES": "-1"}
    proc = subprocess.run([sys.executable, "-c", _TWO_DEVICES, str(tmp_path / "run")],
                          env=env, cwd=REPO, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-4000:]
    line = next(x for x in proc.stdout.splitlines() if x.startswith("RESULT"))
    result = json.loads(line.removeprefix("RESULT"))
    first, second = result["first"], result["second"]
    assert first["iterations"] == 2 and second["iterations"] == 3
    assert second["env_steps"] == 32 * 16 * 3
    for summary in (first, second):
        for name in ("losses/policy", "losses/value", "losses/entropy", "losses/grad_norm_actor"):
            assert np.isfinite(summary[name]), (name, summary[name])
    assert set(first) == set(second)
    assert result["layout"] == {"env_devices": 2, "env_shard_rows": 16, "params_replicated": True}
