"""Benchmarks (`make bench`): env, training and evaluation throughput, written under reports/.

Env steps are policy steps (3 physics substeps + the low-level chain each). The ratio's base is
native MuJoCo (C, float64) on one CPU core of the same host stepping the same model (physics
only, no controller), converted to policy steps. Every number is the median of `repeats` timed
runs after a warm-up that includes compilation.
"""

import argparse
import itertools
import json
import os
import statistics
import sys
import time
from collections.abc import Iterable, Iterator
from pathlib import Path

import jax
import mujoco
import pandas as pd
from omegaconf import OmegaConf

import multilift.quiet  # noqa: F401  (third-party start-up noise off)
from multilift import constants as c
from multilift.counts import counted
from multilift.envs import env_config, make_env
from multilift.envs.env import MultiLiftEnv
from multilift.envs.wrappers import TrainingEnv
from multilift.eval.harness import (
    evaluate_scenario,
    evaluate_scenario_policies,
    scenario_env_config,
)
from multilift.hardware import hardware
from multilift.markdown import frame_table
from multilift.pipeline.evaluation import compose_eval, perturbations_from, scenario_from
from multilift.pipeline.layout import CONF_DIR
from multilift.sim.statics import hover_mav_forces_n
from multilift.train import determinism
from multilift.train.config import TrainConfig
from multilift.train.mappo import MAPPO, actor_spec
from multilift.train.networks import make_actor, make_policy_fn
from multilift.train.seeds import SeedsMAPPO


def first_and_median(fn, repeats: int) -> tuple[float, float]:
    """(seconds of fn's first call: its compile or cache load and one run, median seconds of
    `repeats` later calls), each waited for on the device."""
    times = []
    for _ in range(1 + repeats):
        start = time.perf_counter()
        jax.block_until_ready(fn())
        times.append(time.perf_counter() - start)
    return times[0], statistics.median(times[1:])


def _median_rate(fn, work: float, repeats: int) -> float:
    return work / first_and_median(fn, repeats)[1]


def env_steps_per_s(team: int, batch: int, steps: int, repeats: int) -> float:
    """Batched policy steps/s of the ACCBR/partial env under a fixed random action."""
    env = TrainingEnv(make_env(team=team), episode_steps=10**6)
    state = jax.jit(env.reset)(jax.random.split(jax.random.PRNGKey(0), batch))
    action = 0.2 * jax.random.normal(jax.random.PRNGKey(1), (batch, team, env.action_size))

    @jax.jit
    def run(s):
        return jax.lax.scan(lambda st, _: (env.step(st, action), None), s, None, length=steps)[0]

    return _median_rate(lambda: run(state).pipeline_state.qpos, batch * steps, repeats)


def native_policy_steps_per_s(team: int, seconds: float = 1.0) -> float:
    """Native MuJoCo on one core, converted to policy steps/s (physics only)."""
    env = make_env(team=team)
    model = env.team_model.mj_model
    data = mujoco.MjData(model)
    data.xfrc_applied[env.idx.mav_bodies, :3] = hover_mav_forces_n(env.cfg.team)  # stays put
    count, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        for _ in range(100):
            mujoco.mj_step(model, data)
        count += 100
    return count / (time.perf_counter() - start) / c.SUBSTEPS_PER_POLICY_STEP


def env_benchmark(teams, batches, steps, repeats) -> Iterator[dict]:
    """Rows of the env-throughput table, each as it is measured."""
    for team in teams:
        base = native_policy_steps_per_s(team)
        for batch in batches:
            rate = env_steps_per_s(team, batch, steps, repeats)
            print(f"N={team} B={batch}: {rate:,.0f} env steps/s ({rate / base:.1f}x native core)",
                  flush=True)
            yield {"team": team, "batch": batch, "env_steps_per_s": rate,
                   "native_1core_steps_per_s": base, "ratio": rate / base}


def _paper_algo(team: int, **train):
    """MAPPO with the paper's table (TrainConfig defaults) on the ACCBR/partial env."""
    env = make_env(team=team)
    return MAPPO(TrainingEnv(env, env.cfg.episode_steps), TrainConfig(**train))


def train_steps_per_s(num_envs: int, network_dtype: str, advantage_filter: float,
                      repeats: int, microbatches: int = 1) -> float:
    """Env steps/s of whole MAPPO iterations (rollout + GAE + SGD), paper network and layout."""
    algo = _paper_algo(3, num_envs=num_envs, network_dtype=network_dtype,
                       advantage_filter=advantage_filter, microbatches=microbatches)
    state = algo.init_state(0)

    def iteration():
        nonlocal state
        state, metrics, _ = algo.training_step(state)
        return metrics

    return _median_rate(iteration, algo.cfg.steps_per_iteration, repeats)


def train_benchmark(envs, dtypes, filters, repeats, microbatches=(1,)) -> Iterator[dict]:
    """Rows of the training-throughput table (3 MAVs, ACCBR, partial, H = 3, paper MAPPO),
    each as it is measured."""
    for num_envs in envs:
        for dtype in dtypes:
            for fraction in filters:
                for count in microbatches:
                    rate = train_steps_per_s(num_envs, dtype, fraction, repeats, count)
                    print(f"train envs={num_envs} {dtype} filter={fraction} "
                          f"microbatches={count}: {rate:,.0f} env steps/s", flush=True)
                    yield {"num_envs": num_envs, "network_dtype": dtype,
                           "advantage_filter": fraction, "microbatches": count,
                           "env_steps_per_s": rate}


def _tiny_train() -> dict:
    """conf/train/tiny.yaml's layout and network (CPU dry runs of the training rows)."""
    tiny = OmegaConf.to_container(OmegaConf.load(Path(CONF_DIR) / "train" / "tiny.yaml"))
    keys = ("rollout_steps", "epochs", "minibatches", "actor_hidden", "critic_hidden")
    return {k: tiny[k] for k in keys}


def seeds_steps_per_s(seeds: int, num_envs: int, repeats: int, tiny: bool,
                      network_dtype: str = "float32", microbatches: int = 1,
                      critic_samples: str = "per_agent") -> tuple[float, float]:
    """(seconds of the first iteration, compile included; aggregate env steps/s) of `seeds`
    seeds of the paper cell trained as one program (multilift.train.seeds), num_envs each;
    0 seeds: the plain single-seed MAPPO."""
    algo = _paper_algo(3, num_envs=num_envs, network_dtype=network_dtype,
                       microbatches=microbatches, critic_samples=critic_samples,
                       **(_tiny_train() if tiny else {}))
    if not seeds:
        state, step = algo.init_state(0), algo.training_step
    else:
        program = SeedsMAPPO(algo.env, algo.cfg, seeds)
        state, active = program.init_state(list(range(seeds))), jax.numpy.ones(seeds, bool)

        def step(s):
            return program.training_step(s, active)

    def iteration():
        nonlocal state
        state, metrics, *_ = step(state)
        return metrics

    first, median = first_and_median(iteration, repeats)
    return first, max(seeds, 1) * algo.cfg.steps_per_iteration / median


def seeds_benchmark(seeds, envs_per_seed, single_envs, repeats, tiny,
                    network_dtype="float32", microbatches=1,
                    critic_samples=("per_agent",)) -> Iterator[dict]:
    """Rows of the seeds-in-one-program table, each as it is measured: S seeds at
    envs_per_seed each, then one seed (plain MAPPO) at each of single_envs, all in this
    process; all of them for each train.critic_samples value."""
    rows = [(s, envs_per_seed) for s in seeds] + [(0, e) for e in single_envs]
    for samples, (count, envs) in itertools.product(critic_samples, rows):
        first, rate = seeds_steps_per_s(count, envs, repeats, tiny, network_dtype,
                                        microbatches, samples)
        program = counted(count, "seed") if count else "single seed"
        print(f"seeds {program} envs/seed={envs} critic {samples}: {rate:,.0f} "
              f"env steps/s aggregate (first iteration {first:.1f} s)", flush=True)
        yield {"program": program, "envs_per_seed": envs, "train": "tiny" if tiny else "paper",
               "network_dtype": network_dtype, "microbatches": microbatches,
               "critic_samples": samples, "deterministic": determinism.flag_set(),
               "env_steps_per_s": rate, "per_seed_env_steps_per_s": rate / max(count, 1),
               "first_call_s": first}


def _eval_inputs(scenario_name: str, duration_s: float, seeds: int):
    """(env config, scenario, policy weights, network spec) of the evaluation rows: the paper
    cell's task under the gazebo_like preset on one shipped scenario, `seeds` random
    paper-network policies."""
    cfg, _ = compose_eval([f"scenario={scenario_name}", "eval=gazebo_like"],
                          scenario={"duration_s": duration_s})
    scenario = scenario_from(cfg)
    env_cfg = scenario_env_config(env_config(), scenario, *perturbations_from(cfg))
    spec = actor_spec(MultiLiftEnv(env_cfg), TrainConfig())
    weights = [make_actor(spec).init(jax.random.PRNGKey(k)) for k in range(seeds)]
    return env_cfg, scenario, weights, spec


def eval_seconds(seeds: int, scenario_name: str, duration_s: float, repetitions: int,
                 repeats: int) -> list[dict]:
    """Wall seconds of one cell's evaluation of `seeds` policies on one scenario, as a cell
    runs it: as one compiled rollout (`evaluate_scenario_policies`, one env built) and one
    policy after another (`evaluate_scenario`, an env built for each, as a cell evaluated its
    seeds before: each traces its rollout again and finds the compiled program in the cache),
    each its first call (compile included) and the median of `repeats` later calls (tracing
    and scoring on the host included)."""
    env_cfg, scenario, weights, spec = _eval_inputs(scenario_name, duration_s, seeds)

    def together():
        evaluate_scenario_policies(MultiLiftEnv(env_cfg), [make_policy_fn(spec, w, 0.0, 1.0)
                                                           for w in weights],
                                   scenario, repetitions, 0)

    def one_by_one():
        for w in weights:
            evaluate_scenario(MultiLiftEnv(env_cfg), make_policy_fn(spec, w, 0.0, 1.0),
                              scenario, repetitions, 0)

    rows = []
    for mode, run in (("one program", together), ("one by one", one_by_one)):
        first, median = first_and_median(run, repeats)
        rows.append({"seeds": seeds, "mode": mode, "scenario": scenario_name,
                     "duration_s": duration_s, "repetitions": repetitions,
                     "first_call_s": first, "median_ms": 1e3 * median})
        print(f"eval {seeds} seeds {mode}: first {first:.1f} s, then "
              f"{rows[-1]['median_ms']:,.0f} ms", flush=True)
    return rows


def eval_benchmark(seeds, scenario_name, duration_s, repetitions, repeats) -> Iterator[dict]:
    """Rows of the evaluation table: eval_seconds for each seed count, a count at a time."""
    for count in seeds:
        yield from eval_seconds(count, scenario_name, duration_s, repetitions, repeats)


def train_memory(team: int, num_envs: int, microbatches: int) -> dict:
    """The compiled paper `training_step`'s memory (GiB; XLA's buffer assignment, nothing
    run): temporaries (activations, rollout, mini-batches) and the state it takes."""
    algo = _paper_algo(team, num_envs=num_envs, microbatches=microbatches)
    memory = algo.training_step.lower(algo.abstract_state()).compile().memory_analysis()
    return {"team": team, "num_envs": num_envs, "microbatches": microbatches,
            "temp_gib": memory.temp_size_in_bytes / 2**30,
            "state_gib": memory.argument_size_in_bytes / 2**30}


def memory_benchmark(teams, num_envs, microbatches) -> Iterator[dict]:
    """Rows of the training-memory table (ACCBR, partial, H = 3, paper MAPPO), each as it is
    compiled."""
    for team in teams:
        for count in microbatches:
            row = train_memory(team, num_envs, count)
            print(f"memory N={team} envs={num_envs} microbatches={count}: "
                  f"{row['temp_gib']:.2f} GiB temporaries", flush=True)
            yield row


def record(kind: str, rows: Iterable[dict], out: Path, command: str) -> list[dict]:
    """Measure `rows` one by one, rewriting the benchmark's report after each, so that a
    process cut at a time limit leaves every row it finished on disk; the rows."""
    done = []
    for row in rows:
        done.append(row)
        write_report(kind, done, out, command)
    return done


def write_report(kind: str, rows: list[dict], out: Path, command: str) -> None:
    """Write JSON and a markdown table for one benchmark under `out`."""
    out.mkdir(parents=True, exist_ok=True)
    hw = hardware()
    flags = os.environ.get("XLA_FLAGS", "")  # the recipes' flags change the programs timed
    record = {"hardware": hw, "command": command, "jax": jax.__version__, "xla_flags": flags,
              "rows": rows}
    (out / f"bench_{kind}.json").write_text(json.dumps(record, indent=2))
    lines = [f"### {kind} — {hw}", "",
             f"`{command}` (jax {jax.__version__}; XLA_FLAGS: `{flags or 'none'}`)", "",
             frame_table(pd.DataFrame(rows), ",.1f")]
    (out / f"bench_{kind}.md").write_text("\n".join(lines))


def main(argv=None) -> None:
    """CLI: python -m multilift.bench [--teams 3 4 6] [--batches ...] [--out reports/bench]."""
    raw = sys.argv[1:] if argv is None else argv
    try:  # XLA reads its flags when the backend starts: before the first device call
        determinism.apply("--deterministic" in raw)
    except RuntimeError as err:
        sys.exit(f"multilift.bench: {err}")
    gpu = jax.devices()[0].platform != "cpu"
    p = argparse.ArgumentParser(description=__doc__, allow_abbrev=False)  # see --deterministic
    p.add_argument("--teams", type=int, nargs="*", default=[3, 4, 6])
    p.add_argument("--batches", type=int, nargs="+",
                   default=[1024, 4096, 16384] if gpu else [16, 64])
    p.add_argument("--steps", type=int, default=100 if gpu else 20)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--train-envs", type=int, nargs="*", default=[4096, 16384] if gpu else [])
    p.add_argument("--train-dtypes", nargs="+", default=["float32", "bfloat16"])
    p.add_argument("--train-filters", type=float, nargs="+", default=[0.5],
                   help="advantage-filter fractions (train.advantage_filter) to time")
    p.add_argument("--train-microbatches", type=int, nargs="+", default=[1],
                   help="train.microbatches values to time")
    p.add_argument("--memory-teams", type=int, nargs="*", default=[3, 4, 5, 6] if gpu else [],
                   help="team sizes whose paper training step's compiled memory is reported")
    p.add_argument("--memory-envs", type=int, default=4096)
    p.add_argument("--memory-microbatches", type=int, nargs="+", default=[1, 2, 4],
                   help="train.microbatches values to compile")
    p.add_argument("--seeds", type=int, nargs="*", default=[],
                   help="seed counts trained as one program (paper cell, 3 MAVs) to time, "
                        "e.g. 1 2 3 4; adds the single-seed rows of --seeds-single-envs")
    p.add_argument("--seeds-envs", type=int, default=4096, help="envs per seed of --seeds")
    p.add_argument("--seeds-single-envs", type=int, nargs="*", default=[4096, 16384],
                   help="num_envs of the one-seed (plain MAPPO) rows beside --seeds")
    p.add_argument("--seeds-dtype", default="float32",
                   help="train.network_dtype of the --seeds rows (float32, bfloat16)")
    p.add_argument("--seeds-microbatches", type=int, default=1,
                   help="train.microbatches of the --seeds rows (less GPU memory)")
    p.add_argument("--seeds-critic-samples", nargs="+", default=["per_agent"],
                   help="train.critic_samples values of the --seeds rows (per_agent, "
                        "per_state), each timed on every row")
    p.add_argument("--seeds-tiny", action="store_true",
                   help="conf/train/tiny.yaml's layout and network instead of the paper's "
                        "(CPU dry run)")
    p.add_argument("--deterministic", action="store_true",
                   help="XLA's deterministic GPU ops (train.deterministic) for every row; the "
                        "rows say so (time it with and without for its cost)")
    p.add_argument("--eval-seeds", type=int, nargs="*", default=[],
                   help="seed counts of one cell evaluated as one program and one by one "
                        "(random paper-network policies), e.g. 1 3")
    p.add_argument("--eval-scenario", default="setpoint", help="conf/scenario/ of --eval-seeds")
    p.add_argument("--eval-duration", type=float, default=20.0,
                   help="seconds of the --eval-seeds scenario (the ablations fly 20)")
    p.add_argument("--eval-repetitions", type=int, default=10,
                   help="repetitions per seed of --eval-seeds (the ablations' default)")
    p.add_argument("--out", type=Path, default=Path("reports/bench"))
    args = p.parse_args(argv)
    scenarios = sorted(f.stem for f in (Path(CONF_DIR) / "scenario").glob("*.yaml"))
    if args.eval_seeds and (args.eval_scenario not in scenarios or min(args.eval_seeds) < 1
                            or args.eval_repetitions < 1 or not args.eval_duration > 0):
        p.error(f"--eval-seeds {args.eval_seeds} (each >= 1), --eval-scenario "
                f"{args.eval_scenario!r} (one of {scenarios}), --eval-repetitions "
                f"{args.eval_repetitions} (>= 1), --eval-duration {args.eval_duration} (> 0)")
    if args.train_envs:  # bad --train-dtypes / --train-filters fail now, not after the env rows
        try:
            for dtype, fraction, count, envs in itertools.product(
                    args.train_dtypes, args.train_filters, args.train_microbatches,
                    args.train_envs):
                TrainConfig(num_envs=envs, network_dtype=dtype, advantage_filter=fraction,
                            microbatches=count).check_layout(3, 1)
        except ValueError as err:
            p.error(f"{err} (--train-envs / --train-dtypes / --train-filters / "
                    "--train-microbatches)")
    try:  # and bad --memory-* values
        for team in args.memory_teams:
            env_config(team=team)
            for count in args.memory_microbatches:
                TrainConfig(num_envs=args.memory_envs, microbatches=count).check_layout(team, 1)
    except ValueError as err:
        p.error(f"{err} (--memory-teams / --memory-envs / --memory-microbatches)")
    try:
        for envs in [args.seeds_envs, *args.seeds_single_envs] if args.seeds else []:
            layout = _tiny_train() if args.seeds_tiny else {}
            for samples in args.seeds_critic_samples:
                TrainConfig(num_envs=envs, network_dtype=args.seeds_dtype,
                            microbatches=args.seeds_microbatches, critic_samples=samples,
                            **layout).check_layout(3, 1)
        if any(count < 1 for count in args.seeds):
            raise ValueError(f"--seeds {args.seeds}: seed counts must be >= 1")
    except ValueError as err:
        p.error(f"{err} (--seeds / --seeds-envs / --seeds-single-envs / --seeds-dtype / "
                "--seeds-microbatches / --seeds-critic-samples)")
    if not os.environ.get("JAX_COMPILATION_CACHE_DIR"):
        jax.config.update("jax_compilation_cache_dir", str(Path.home() / ".cache/multilift_jax"))
    tag = "gpu" if gpu else "cpu"
    command = "python -m multilift.bench " + " ".join(argv if argv is not None else sys.argv[1:])
    if args.teams:
        rows = env_benchmark(args.teams, args.batches, args.steps, args.repeats)
        record(f"env_{tag}", rows, args.out, command)
    if args.train_envs:
        rows = train_benchmark(args.train_envs, args.train_dtypes, args.train_filters,
                               args.repeats, args.train_microbatches)
        record(f"train_{tag}", rows, args.out, command)
    if args.seeds:
        rows = seeds_benchmark(args.seeds, args.seeds_envs, args.seeds_single_envs,
                               args.repeats, args.seeds_tiny, args.seeds_dtype,
                               args.seeds_microbatches, args.seeds_critic_samples)
        suffix = "_deterministic" if args.deterministic else ""
        record(f"seeds_{tag}{suffix}", rows, args.out, command)
    if args.eval_seeds:
        rows = eval_benchmark(args.eval_seeds, args.eval_scenario, args.eval_duration,
                              args.eval_repetitions, args.repeats)
        record(f"eval_{tag}", rows, args.out, command)
    if args.memory_teams:
        rows = memory_benchmark(args.memory_teams, args.memory_envs, args.memory_microbatches)
        record(f"memory_{tag}", rows, args.out, command)


if __name__ == "__main__":
    main()
