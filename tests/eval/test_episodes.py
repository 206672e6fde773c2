"""Rollouts of several policies of one network as one program (a cell's seeds); what a
finished episode steps."""

from types import SimpleNamespace
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from multilift.envs.env import MultiLiftEnv
from multilift.eval import episodes
from multilift.eval.episodes import rollout_policies
from multilift.train.networks import ActorSpec, make_actor, make_policy_fn


def _policies(env, count, hidden=(8,)):
    spec = ActorSpec(obs_size=int(env.observation_size["actor"]), action_size=env.action_size,
                     num_agents=env.num_agents, hidden=hidden, activation="elu")
    return [make_policy_fn(spec, make_actor(spec).init(jax.random.PRNGKey(k)), 0.0, 1.0)
            for k in range(count)]


def test_the_program_lowers_the_same_on_every_trace():
    """A new env per evaluation traces the rollout again; the persistent compilation cache
    finds the compiled program only if the lowering is the same text (a vmap over the weights
    around the whole episode lowered differently from one trace to the next, and compiled
    every time)."""
    from multilift.envs import env_config

    texts = []
    for _ in range(2):
        env = MultiLiftEnv(env_config())
        policies = _policies(env, 2)
        run = episodes._compiled_policies_rollout(env, policies[0].apply, 2, True, None,
                                                  False, 2)
        params = jax.tree_util.tree_map(lambda *a: jnp.stack(a), *[p.params for p in policies])
        keys = jax.random.split(jax.random.PRNGKey(0), 4)
        texts.append(run.lower(params, None, env.task_data, keys).as_text())
    assert texts[0] == texts[1]


def test_policies_of_different_networks_or_plain_callables_are_refused():
    from multilift.envs import env_config

    env = MultiLiftEnv(env_config())
    keys = jax.random.split(jax.random.PRNGKey(0), 1)
    mixed = [*_policies(env, 1), *_policies(env, 1, hidden=(4,))]
    with pytest.raises(ValueError, match="different networks"):
        rollout_policies(env, mixed, keys, 1)
    with pytest.raises(ValueError, match="one or more Policy objects"):
        rollout_policies(env, [lambda obs: obs], keys, 1)
    with pytest.raises(ValueError, match="one or more Policy objects"):
        rollout_policies(env, [], keys, 1)


def test_held_out_scores_of_several_policies_are_each_policys_own():
    """evaluate_policies (a seed set's held-out evaluation, one program) gives every policy
    the summary evaluate_policy gives it alone, to float32 rounding."""
    from multilift.envs import env_config
    from multilift.eval.episodes import evaluate_policies, evaluate_policy
    from tests.conftest import fast_compile

    env = MultiLiftEnv(env_config())
    policies = _policies(env, 2)
    with fast_compile():
        together = evaluate_policies(env, policies, 3, 7, steps=4)
        alone = [evaluate_policy(env, p, 3, 7, steps=4) for p in policies]
    for a, b in zip(together, alone, strict=True):
        assert a.keys() == b.keys()
        assert a == pytest.approx(b, rel=1e-4, abs=1e-6)
    assert together[0] != together[1]  # two policies, two scores


class _Toy(NamedTuple):
    x: jax.Array
    reward: jax.Array
    done: jax.Array

    @property
    def obs(self):
        return {"actor": self.x[None, None]}


class _ToyEnv:
    """x moves by the action and the episode ends at x >= 2; every step it is given is logged
    (where it is called eagerly, not traced)."""

    pert = SimpleNamespace(wind_mean_m_s=(0.0, 0.0, 0.0))

    def __init__(self):
        self.stepped_from = []

    def reset(self, key):
        del key
        return _Toy(jnp.zeros(()), jnp.zeros(()), jnp.zeros(()))

    def step(self, s, action):
        if not isinstance(s.x, jax.core.Tracer):
            self.stepped_from.append(float(s.x))
        x = s.x + jnp.sum(action)
        return _Toy(x, jnp.ones(()), (x >= 2.0).astype(jnp.float32))


def test_a_finished_episode_steps_from_its_start_and_stays_frozen():
    """A crashed episode keeps its crash state, return and alive flag; the step it discards
    is taken from its start state, not from the crash (a solver can iterate long there). A
    live episode steps its own state."""
    env, one = _ToyEnv(), jnp.ones(())
    crashed, start = _Toy(7 * one, 0 * one, one), _Toy(0 * one, 0 * one, 0 * one)
    (s, alive, ret), _ = episodes._advance(env, crashed, 0 * one, 3 * one, one, 0, None, False,
                                           None, start)
    assert env.stepped_from == [0.0]
    assert (float(s.x), float(alive), float(ret)) == (7.0, 0.0, 3.0)
    (s, alive, ret), _ = episodes._advance(env, crashed, one, 3 * one, one, 0, None, False,
                                           None, start)
    assert env.stepped_from == [0.0, 7.0]  # from its own state, to x = 8: that ends it
    assert (float(s.x), float(alive), float(ret)) == (8.0, 0.0, 4.0)


def test_a_host_controller_is_not_asked_again_after_the_crash():
    """The host loop (e.g. the NMPC: minutes per repetition) stops stepping an episode that has
    ended, its state and return kept."""

    class Counting:
        runs_on_host, calls = True, 0

        def reset(self):
            pass

        def __call__(self, obs):
            Counting.calls += 1
            return np.ones((1,), np.float32)

    keys = jax.random.split(jax.random.PRNGKey(0), 2)
    final, series, ret = episodes._host_rollout(_ToyEnv(), Counting(), keys, 6, None, False,
                                                None)
    assert Counting.calls == 2 * 2  # two steps reach x = 2 in each episode, then no more
    np.testing.assert_array_equal(np.asarray(final.x), [2.0, 2.0])
    np.testing.assert_array_equal(ret, [2.0, 2.0])
    assert series is None
