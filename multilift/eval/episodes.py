"""Episode rollouts of a policy (or any controller with the same interface), recorded per step.

A controller is `policy(obs_actor [N, Da]) -> action [N, A]`, jittable (run inside one compiled
scan) or host-side (`runs_on_host`: the env is stepped from Python around it); an optional goal
reference replaces the env's goal at every step (scenarios). A crashed episode freezes at its
crash and its `alive` flag drops to 0 from there on. In a compiled rollout a finished episode
goes on stepping, as vmap steps every episode, but from its start state, whose step is
discarded: a crash state (a MAV in the floor, a tangled cable) can keep the constraint solver
at its iteration limit, and a vmapped solver iterates until its slowest episode converges.
"""

import functools
from collections.abc import Callable

import jax
import jax.numpy as jnp
import numpy as np
from tqdm import tqdm

from multilift.control.rotor import rotor_thrusts
from multilift.envs.wrappers import with_task_data
from multilift.eval.metrics import summarize_episodes
from multilift.sim.rotations import quat_angle
from multilift.train.networks import Policy


def _record(env, s, alive, wind) -> dict:
    """Per-step quantities of one env state (all world frame)."""
    d, idx = s.pipeline_state, env.idx
    return {
        "load_pos": d.xpos[idx.load_body], "load_quat": d.xquat[idx.load_body],
        "goal_pos": s.info["goal"]["pos"], "goal_quat": s.info["goal"]["quat"],
        "mav_pos": d.xpos[idx.mav_bodies], "mav_quat": d.xquat[idx.mav_bodies],
        "mav_vel": d.xd.vel[idx.mav_bodies - 1], "action": s.info["prev_action"],
        "rotor_thrust": rotor_thrusts(s.info["rotor_speed"], env.plant),
        "tension": s.info["tension_n"], "alive": alive,
        **{f"termination/{k.split('/', 1)[1]}": v for k, v in s.metrics.items()
           if k.startswith("termination/")},
        "perturbation/wind": wind,
        "qpos": d.qpos,  # the whole state, for replay (video)
    }


def _as_pure(policy: Callable) -> tuple[Callable, object]:
    """(apply(params, obs), params) of a Policy; a plain callable gets params None."""
    if isinstance(policy, Policy):
        return policy.apply, policy.params
    return (lambda _, obs: policy(obs)), None


def _with_goal(s, goal_ref, t):
    """State s with its goal replaced by the reference's entry t."""
    return s.replace(info={**s.info, "goal": {"pos": goal_ref["pos"][t],
                                              "quat": goal_ref["quat"][t]}})


def _advance(env, s, alive, ret, action, t, override, record, mean_wind, start=None):
    """One policy step of an episode: (next carry (s, alive, ret), recorded quantities). A
    finished episode (alive 0) keeps s; given its `start` state, the step it discards is
    taken from there instead of from s (the module docstring says why)."""
    def while_alive(live, finished):  # live's leaves while the episode flies, else finished's
        return jax.tree_util.tree_map(lambda a, b: jnp.where(alive > 0, a, b), live, finished)

    if override is not None:
        action = override(s, t, action)
    nxt = env.step(s if start is None else while_alive(s, start), action)
    ret = ret + alive * nxt.reward
    keep = alive * (1.0 - nxt.done)
    s = while_alive(nxt, s)
    out = _record(env, s, keep, mean_wind + s.info["gust"]) if record else None
    return (s, keep, ret), out


@functools.lru_cache(maxsize=8)
def _compiled_rollout(env, apply: Callable, steps: int, record: bool,
                      override: Callable | None, with_reference: bool) -> Callable:
    """jit(vmap) of one episode: (params, goal_ref, task, keys [R, 2]) -> (final, series,
    returns). The env's task data (reward weights) are arguments, not constants, so tasks
    that differ only in them share the program."""
    mean_wind = jnp.asarray(env.pert.wind_mean_m_s, jnp.float32)

    def one(params, goal_ref, task, key):
        start = state = with_task_data(env.reset(key), task)

        def policy_step(carry, t):
            s, alive, ret = carry
            if with_reference:
                s = _with_goal(s, goal_ref, t)
            action = apply(params, s.obs["actor"])
            return _advance(env, s, alive, ret, action, t, override, record, mean_wind,
                            start)

        (state, _, ret), series = jax.lax.scan(
            policy_step, (state, jnp.ones(()), jnp.zeros(())), jnp.arange(steps)
        )
        return state, series, ret

    return jax.jit(jax.vmap(one, in_axes=(None, None, None, 0)))


@functools.lru_cache(maxsize=8)
def _compiled_policies_rollout(env, apply: Callable, steps: int, record: bool,
                               override: Callable | None, with_reference: bool,
                               count: int) -> Callable:
    """The rollout of `count` policies of one network: (stacked params [P, ...], goal_ref,
    task, keys [P * R, 2]) -> (final [P * R], series {k: [P * R, T, ...]}, returns [P * R]),
    episodes policy-major. One scan over time around the batch: each step applies every
    policy to its own R episodes (a vmap over the weights of the network alone, so R episodes
    share one weight read) and steps all P * R envs (one vmap). Its lowering is the same text
    on every trace, which the persistent compilation cache needs to find it again; a vmap over
    the weights around the whole episode lowered differently from one trace to the next."""
    mean_wind = jnp.asarray(env.pert.wind_mean_m_s, jnp.float32)
    advance = jax.vmap(lambda s, alive, ret, action, t, start: _advance(
        env, s, alive, ret, action, t, override, record, mean_wind, start),
        in_axes=(0, 0, 0, 0, None, 0))
    with_goal = jax.vmap(_with_goal, in_axes=(0, None, None))
    per_policy = jax.vmap(apply)

    def episodes(stacked, goal_ref, task, keys):
        starts = states = jax.vmap(lambda key: with_task_data(env.reset(key), task))(keys)
        batch = keys.shape[0]

        def policy_step(carry, t):
            s, alive, ret = carry
            if with_reference:
                s = with_goal(s, goal_ref, t)
            obs = s.obs["actor"]
            actions = per_policy(stacked, obs.reshape(count, batch // count, *obs.shape[1:]))
            return advance(s, alive, ret, actions.reshape(batch, *actions.shape[2:]), t,
                           starts)

        (states, _, ret), series = jax.lax.scan(
            policy_step, (states, jnp.ones(batch), jnp.zeros(batch)), jnp.arange(steps))
        if series is not None:
            series = jax.tree_util.tree_map(lambda a: jnp.swapaxes(a, 0, 1), series)
        return states, series, ret

    return jax.jit(episodes)


@functools.lru_cache(maxsize=8)
def _compiled_policy_step(env, record: bool, override: Callable | None,
                          with_reference: bool) -> tuple[Callable, Callable]:
    """(jit(reset), jit(step)) for a host-side controller: step(s, alive, ret, action, t,
    goal_ref) runs the same policy step as the compiled rollout, the action given."""
    mean_wind = jnp.asarray(env.pert.wind_mean_m_s, jnp.float32)

    def step(s, alive, ret, action, t, goal_ref):
        if with_reference:
            s = _with_goal(s, goal_ref, t)
        return _advance(env, s, alive, ret, action, t, override, record, mean_wind)

    return jax.jit(env.reset), jax.jit(step)


def _host_rollout(env, controller, keys, steps: int, goal_ref, record: bool, override):
    """Episodes one after another, the controller called on the host between jitted policy
    steps; returns what the compiled rollout returns (arrays on the host). An episode that
    has crashed is not stepped further: its state and record stay as they were (the compiled
    rollout's frozen steps), so the controller is not asked again."""
    reset, step = _compiled_policy_step(env, record, override, goal_ref is not None)
    finals, series, returns = [], [], []
    # Host-side controllers are slow (an NMPC: minutes per repetition): show the progress.
    for key in tqdm(keys, desc="repetitions (host-side controller)", unit="rep", leave=False,
                    dynamic_ncols=True):
        controller.reset()
        carry, outs = (reset(key), jnp.ones(()), jnp.zeros(())), []
        for t in range(steps):
            action = jnp.asarray(controller(np.asarray(carry[0].obs["actor"])), jnp.float32)
            carry, out = step(*carry, action, jnp.asarray(t), goal_ref)
            outs.append(out)
            if float(carry[1]) == 0.0:  # crashed: every later step repeats this one
                outs.extend([out] * (steps - t - 1))
                break
        finals.append(carry[0])
        returns.append(carry[2])
        if record:
            series.append(jax.tree_util.tree_map(lambda *a: np.stack(a), *outs))
    stack = lambda *a: np.stack([np.asarray(x) for x in a])  # noqa: E731
    final = jax.tree_util.tree_map(stack, *finals)
    return final, (jax.tree_util.tree_map(stack, *series) if record else None), np.stack(returns)


def rollout(env, policy: Callable, keys, steps: int, goal_ref: dict | None = None,
            record: bool = True, override: Callable | None = None):
    """Run len(keys) episodes in parallel for `steps` policy steps.

    Args:
      policy: a `Policy` (its weights are arguments of the compiled program, which is reused
        across calls), any jittable callable obs_actor [N, Da] -> action [N, A], or a host-side
        controller (`runs_on_host` true, `reset()` per episode, numpy in and out: e.g. an
        optimisation-based one), which runs the episodes one after another, stepping the
        jitted env one policy step at a time; the results have the same form either way;
      keys: [R, 2] reset keys; goal_ref: optional {"pos": [T, 3], "quat": [T, 4]};
      override: optional (state, t, actions [N, A]) -> actions, e.g. a model-based agent.
    Returns:
      (final states, per-step series dict of [R, T, ...] arrays or None, returns [R]).
    """
    if goal_ref is not None:
        goal_ref = jax.tree_util.tree_map(jnp.asarray, goal_ref)
    if getattr(policy, "runs_on_host", False):
        return _host_rollout(env, policy, keys, int(steps), goal_ref, record, override)
    apply, params = _as_pure(policy)
    run = _compiled_rollout(env, apply, int(steps), record, override, goal_ref is not None)
    final, series, returns = run(params, goal_ref, env.task_data, keys)
    if series is not None:
        series = {k: np.asarray(v) for k, v in series.items()}
    return final, series, np.asarray(returns)


def rollout_policies(env, policies: list[Policy], keys, steps: int, goal_ref: dict | None = None,
                     record: bool = True, override: Callable | None = None):
    """`rollout` of several policies of one network (e.g. the seeds of one configuration) as
    one compiled program: the policies' weights stacked on a leading axis, every policy on the
    same len(keys) episodes. Each policy's results equal its own `rollout` to rounding.

    Returns (final states, series dict or None, returns) with a leading axis [P] before [R].
    ValueError: an empty list, a controller that is not a Policy, or policies of different
    networks (their apply functions differ)."""
    if not policies or not all(isinstance(p, Policy) for p in policies):
        raise ValueError("rollout_policies needs one or more Policy objects (trained networks); "
                         f"got {[type(p).__name__ for p in policies]}")
    if len({id(p.apply) for p in policies}) > 1:
        raise ValueError("rollout_policies: the policies are of different networks (one "
                         "compiled program serves one network); roll them out one by one")
    if goal_ref is not None:
        goal_ref = jax.tree_util.tree_map(jnp.asarray, goal_ref)
    count, reps = len(policies), len(keys)
    params = jax.tree_util.tree_map(lambda *a: jnp.stack(a), *[p.params for p in policies])
    run = _compiled_policies_rollout(env, policies[0].apply, int(steps), record, override,
                                     goal_ref is not None, count)
    final, series, returns = run(params, goal_ref, env.task_data,
                                 jnp.tile(jnp.asarray(keys), (count, 1)))
    split = lambda a: a.reshape(count, reps, *a.shape[1:])  # noqa: E731
    final = jax.tree_util.tree_map(split, final)
    if series is not None:
        series = {k: split(np.asarray(v)) for k, v in series.items()}
    return final, series, split(np.asarray(returns))


def _final_errors(env, final, returns):
    """(final position error (m), final attitude error (rad), survived, return) arrays [...]
    of rollout final states [..., ...]."""
    d, goal = final.pipeline_state, final.info["goal"]
    pos = jnp.linalg.norm(goal["pos"] - d.xpos[..., env.idx.load_body, :], axis=-1)
    att = quat_angle(goal["quat"], d.xquat[..., env.idx.load_body, :])
    survived = np.asarray(final.done) == 0  # a crashed episode froze on its done step
    return np.asarray(pos), np.asarray(att), survived, np.asarray(returns)


def rollout_episodes(env, policy: Callable, num_episodes: int, seed: int, steps: int):
    """Final errors of `num_episodes` episodes on goals drawn from `seed`.

    Returns numpy arrays [E]: final position error (m), final attitude error (rad), survived
    (bool), return.
    """
    keys = jax.random.split(jax.random.PRNGKey(seed), num_episodes)
    final, _, returns = rollout(env, policy, keys, steps, record=False)
    return _final_errors(env, final, returns)


def evaluate_policy(env, policy: Callable, num_episodes: int, seed: int,
                    steps: int | None = None) -> dict[str, float]:
    """Summary metrics (eval/...) of `policy` over held-out episodes."""
    steps = steps or env.cfg.episode_steps
    return summarize_episodes(*rollout_episodes(env, policy, num_episodes, seed, steps))


def evaluate_policies(env, policies: list[Policy], num_episodes: int, seed: int,
                      steps: int | None = None) -> list[dict[str, float]]:
    """evaluate_policy of several policies of one network (a seed set's) as one program
    (`rollout_policies`), every policy on the same held-out episodes; a summary per policy,
    equal to its own evaluate_policy's to float32 rounding."""
    keys = jax.random.split(jax.random.PRNGKey(seed), num_episodes)
    final, _, returns = rollout_policies(env, policies, keys, steps or env.cfg.episode_steps,
                                         record=False)
    errors = _final_errors(env, final, returns)  # each [P, E]
    return [summarize_episodes(*(e[i] for e in errors)) for i in range(len(policies))]
