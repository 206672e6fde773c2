"""A tiny cooperative task with the multilift single-env contract, for trainer tests.

Each of N agents moves its own 1-D point by 0.2 * action per step towards a target it sees in
its observation; the team shares exp(-2 * mean distance) as reward. A point leaving [-2, 2]
ends the episode ("termination/out_of_bounds").
"""

import jax
import jax.numpy as jnp
from brax.envs.base import Env, State

from multilift.envs.wrappers import TrainingEnv

STEP_GAIN = 0.2
BOUND = 2.0


class PointTargets(Env):
    """N agents, actor obs [N, 2 + N] = (position, target error, one-hot id). The critic sees
    the team's positions and errors and its own id, or with `shared_critic` only the former:
    the same input for every agent, as multilift's centralized critic."""

    def __init__(self, num_agents: int = 2, shared_critic: bool = False):
        self.num_agents = num_agents
        self.critic_input_shared = shared_critic

    @property
    def observation_size(self) -> dict:
        n = self.num_agents
        return {"actor": 2 + n, "critic": 2 * n if self.critic_input_shared else 3 * n}

    @property
    def action_size(self) -> int:
        return 1

    @property
    def backend(self) -> str:
        return "toy"

    def _obs(self, pos: jax.Array, goal: jax.Array) -> dict:
        ids = jnp.eye(self.num_agents)
        error = goal - pos
        actor = jnp.concatenate([pos[:, None], error[:, None], ids], axis=-1)
        n = self.num_agents
        team = jnp.broadcast_to(jnp.concatenate([pos, error]), (n, 2 * n))
        if self.critic_input_shared:
            return {"actor": actor, "critic": team}
        return {"actor": actor, "critic": jnp.concatenate([team, ids], axis=-1)}

    def reset(self, rng: jax.Array) -> State:
        k_pos, k_goal = jax.random.split(rng)
        pos = jax.random.uniform(k_pos, (self.num_agents,), minval=-1.0, maxval=1.0)
        goal = jax.random.uniform(k_goal, (self.num_agents,), minval=-1.0, maxval=1.0)
        zero = jnp.zeros(())
        return State(
            pipeline_state=None,
            obs=self._obs(pos, goal),
            reward=zero,
            done=zero,
            metrics={"reward/distance": zero, "termination/out_of_bounds": zero},
            info={"pos": pos, "goal": goal},
        )

    def step(self, state: State, action: jax.Array) -> State:
        pos = state.info["pos"] + STEP_GAIN * action[:, 0]
        goal = state.info["goal"]
        reward = jnp.exp(-2.0 * jnp.mean(jnp.abs(goal - pos)))
        out = jnp.any(jnp.abs(pos) > BOUND).astype(jnp.float32)
        return state.replace(
            obs=self._obs(pos, goal),
            reward=reward,
            done=out,
            metrics={"reward/distance": reward, "termination/out_of_bounds": out},
            info={**state.info, "pos": pos},
        )


def make_toy_env(episode_steps: int = 16, num_agents: int = 2,
                 shared_critic: bool = False) -> TrainingEnv:
    """The toy task batched, time-limited and auto-resetting."""
    return TrainingEnv(PointTargets(num_agents, shared_critic), episode_steps)


class NaNRewardAfter:
    """Wrap a TrainingEnv so its reward turns NaN after `steps` batched steps (divergence tests).

    With `chance` < 1 only some runs diverge: those whose first reset key draws
    bernoulli(chance) true (a property of the training seed).
    """

    def __init__(self, env: TrainingEnv, steps: int, chance: float = 1.0):
        self.env = env
        self.steps = steps
        self.chance = chance

    def __getattr__(self, name):
        return getattr(self.env, name)

    def reset(self, keys: jax.Array) -> State:
        state = self.env.reset(keys)
        doomed = jax.random.bernoulli(keys[0], self.chance) if self.chance < 1.0 else True
        clock = jnp.zeros(keys.shape[0])
        return state.replace(info={**state.info, "clock": clock,
                                   "doomed": jnp.broadcast_to(doomed, clock.shape)})

    def step(self, state: State, action: jax.Array) -> State:
        info = dict(state.info)
        clock = info.pop("clock") + 1.0
        doomed = info.pop("doomed")
        nstate = self.env.step(state.replace(info=info), action)
        reward = jnp.where((clock > self.steps) & doomed, jnp.nan, nstate.reward)
        return nstate.replace(reward=reward,
                              info={**nstate.info, "clock": clock, "doomed": doomed})
