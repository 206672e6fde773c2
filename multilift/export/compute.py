"""Compute study (`make bench`): decision time per agent of the exported policy versus the
centralized baselines' time per control step (geometric cascade, NMPC), for N = 2..8 on one
CPU core.

The policy is the committed paper actor's architecture (partial observation, H = 3: the input
is 3 (42 + N) wide, so only N one-hot entries change with N); at N = 3 its real weights, else
random weights of the same shape. Timed: the NumPy reference (`numpy_policy`, one observation,
batch 1), its ONNX graph in onnxruntime (`onnx_policy`, one thread: the deployment path) and,
for scale, the same actor jitted in JAX. The baseline is the jitted geometric
controller on the `full` observation of N MAVs (its whole team per call). Each of these is
timed as the median of `calls` calls after warm-up, in `rounds` interleaved rounds (every N
once a round); a row gives the median of its round medians, compute.json keeps them all.
The NMPC (default settings, `NmpcConfig`) is timed in closed loop on the clean plant, a
0.5 m / 30 deg yaw setpoint from hover, warm-started as in an evaluation: median (and 90th
percentile) over `nmpc_steps` control steps after the first (cold) solve, each the whole
`NmpcController` call (read-out, IPOPT, action); compute.json keeps every step. The paper's
claims on computation against team size are then read from these samples
(multilift.report.compute_claims). Run it pinned to one core (the Makefile does: `taskset -c
0` and single-threaded BLAS / XLA).
"""

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import jax
import numpy as np
import pandas as pd

import multilift.quiet  # noqa: F401  (third-party start-up noise off)
from multilift.baselines.geometric import full_team_env_config, make_geometric_controller
from multilift.baselines.nmpc import NmpcController
from multilift.envs import env_config
from multilift.envs.env import MultiLiftEnv
from multilift.eval.episodes import rollout
from multilift.eval.references import setpoint
from multilift.export.numpy_policy import NETWORK_FILE, load_numpy_policy
from multilift.export.onnx_policy import OnnxPolicy, export_onnx
from multilift.hardware import hardware
from multilift.markdown import frame_table
from multilift.report import compute_claims
from multilift.train.checkpoint import load_policy, save_policy
from multilift.train.networks import ActorSpec, make_actor

POLICY = Path("reports/policies/paper_accbr_partial_h3/policy")
PAPER_NMPC_MS = {3: 78.0, 5: 174.0, 6: 267.0}  # the paper (docs/evaluation.md)


def median_call_s(fn, arg, calls: int) -> float:
    """Median wall time (s) of fn(arg), outputs waited for, after 20 warm-up calls."""
    for _ in range(20):
        jax.block_until_ready(fn(arg))
    times = []
    for _ in range(calls):
        start = time.perf_counter()
        jax.block_until_ready(fn(arg))
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def policy_folder(n: int, tmp: Path) -> Path:
    """The committed actor for N = 3; the same architecture with random weights otherwise."""
    spec = ActorSpec.from_dict(json.loads((POLICY / NETWORK_FILE).read_text()))
    if n == spec.num_agents:
        return POLICY
    obs_size = spec.obs_size // (42 + spec.num_agents) * (42 + n)  # H (42 + N), partial
    spec = ActorSpec(**{**spec.to_dict(), "hidden": tuple(spec.hidden), "obs_size": obs_size,
                        "num_agents": n})
    folder = tmp / f"n{n}"
    save_policy(folder, spec, make_actor(spec).init(jax.random.PRNGKey(n)),
                np.zeros(obs_size), np.ones(obs_size))
    return folder


SETPOINT_M, SETPOINT_YAW_DEG = (0.5, 0.0, 0.0), 30.0


def nmpc_step_s(n: int, steps: int) -> tuple[np.ndarray, float]:
    """(seconds of each control step [steps], fallback fraction) of the NMPC for N MAVs over
    `steps` closed-loop steps of a setpoint from hover (the cold first solve left out)."""
    env = MultiLiftEnv(full_team_env_config(env_config(team=n, sampling={
        "spawn_xy_m": 0.0, "spawn_z_m": (1.0, 1.0), "spawn_yaw_deg": 0.0})))
    controller = NmpcController(env)
    pos, quat = setpoint((0.0, 0.0, 1.0), np.zeros(steps + 1), SETPOINT_M,
                         (0.0, 0.0, SETPOINT_YAW_DEG))
    rollout(env, controller, jax.random.PRNGKey(0)[None], steps + 1,
            {"pos": pos.astype(np.float32), "quat": quat.astype(np.float32)}, record=False)
    times = np.array([r["step_s"] for r in controller.stats[1:]])  # the first one is cold
    fallback = np.mean([r["fallback"] for r in controller.stats[1:]])
    return times, float(fallback)


def timed_calls(teams, tmp: Path) -> dict:
    """{N: {timing key: (fn, arg)}}: the per-agent policy in NumPy, onnxruntime and JAX, and
    the geometric team controller, each built once."""
    built = {}
    for n in teams:
        folder = policy_folder(n, tmp)
        obs = np.zeros((1, load_numpy_policy(folder).kernels[0].shape[0]), np.float32)
        env = MultiLiftEnv(full_team_env_config(env_config(team=n)))
        state = jax.jit(env.reset)(jax.random.PRNGKey(0))
        built[n] = {
            "policy_numpy_ms": (load_numpy_policy(folder), obs),
            "policy_onnx_ms": (OnnxPolicy(export_onnx(folder, tmp / f"n{n}.onnx"), threads=1),
                               obs),
            "policy_jax_ms": (load_policy(folder), obs),
            "geometric_step_ms": (make_geometric_controller(env), state.obs["actor"]),
        }
    return built


def study(teams, calls: int, nmpc_steps: int, rounds: int) -> tuple[list[dict], dict]:
    """(rows of the compute table in milliseconds, samples {N: {key: [ms]}}).

    The policy and geometric timings run in `rounds` interleaved rounds, every team size once
    a round (a row: the median of the round medians; samples: the round medians), so that the
    host's drift falls on every N alike; the NMPC runs once per N (samples: its control steps).
    """
    with tempfile.TemporaryDirectory() as tmp:
        built = timed_calls(teams, Path(tmp))
        samples = {n: {key: [] for key in built[n]} for n in teams}
        for r in range(rounds):
            for n in teams:
                for key, (fn, arg) in built[n].items():
                    samples[n][key].append(1e3 * median_call_s(fn, arg, calls))
            print(f"round {r + 1} of {rounds} timed", flush=True)
    rows = []
    for n in teams:
        obs_size = built[n]["policy_numpy_ms"][1].shape[1]
        rows.append({"N": n, "policy_obs_size": obs_size,
                     **{key: statistics.median(v) for key, v in samples[n].items()}})
        if nmpc_steps:
            times, fallback = nmpc_step_s(n, nmpc_steps)
            samples[n]["nmpc_step_ms"] = (1e3 * times).tolist()
            rows[-1].update(nmpc_step_ms=1e3 * float(np.median(times)),
                            nmpc_step_p90_ms=1e3 * float(np.percentile(times, 90)),
                            nmpc_fallback=fallback)
        print(rows[-1], flush=True)
    return rows, {str(n): v for n, v in samples.items()}


def write(rows: list[dict], samples: dict, out: Path, command: str) -> None:
    """compute.json (rows and samples), compute.md (table, then the verdicts of the paper's
    claims on computation, multilift.report.compute_claims) and compute.png under `out`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    cores = sorted(os.sched_getaffinity(0))
    host = f"{hardware()}, pinned to core(s) {cores} of {os.cpu_count()}"
    threads = {k: os.environ.get(k) for k in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS",
                                              "XLA_FLAGS")}
    (out / compute_claims.COMPUTE_FILE).write_text(json.dumps(
        {"hardware": host, "threads": threads, "command": command, "jax": jax.__version__,
         "numpy": np.__version__, "rows": rows, "samples": samples}, indent=2) + "\n")
    lines = [f"### Compute per decision — {host}", "", f"`{command}` (jax {jax.__version__}, "
             f"numpy {np.__version__}; {threads})", "", frame_table(pd.DataFrame(rows), ".3f")]
    (out / compute_claims.COMPUTE_TABLE).write_text("\n".join(lines))
    n = [r["N"] for r in rows]
    fig, ax = plt.subplots(figsize=(6, 4))
    for key, label in [("policy_numpy_ms", "policy, NumPy (per agent)"),
                       ("policy_onnx_ms", "policy, onnxruntime (per agent)"),
                       ("policy_jax_ms", "policy, JAX jit (per agent)"),
                       ("geometric_step_ms", "geometric, JAX jit (whole team)"),
                       ("nmpc_step_ms", "NMPC, CasADi + IPOPT (whole team, median)")]:
        if key in rows[0]:
            ax.plot(n, [r[key] for r in rows], "o-", label=label)
    if "nmpc_step_ms" in rows[0]:
        ax.plot(list(PAPER_NMPC_MS), list(PAPER_NMPC_MS.values()), "k*", ms=10,
                label="paper NMPC, Raspberry Pi 5")
    ax.set(xlabel="team size N", ylabel="time per decision (ms)", yscale="log",
           title=host.split(",")[0][:60])
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "compute.png", dpi=120)
    compute_claims.write_verdicts(out)


def main(argv=None) -> None:
    """CLI: python -m multilift.export.compute [--teams 2 .. 8] [--calls 2000]
    [--nmpc-steps 100] [--rounds 10] [--out ...]."""
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--teams", type=int, nargs="+", default=list(range(2, 9)))
    p.add_argument("--calls", type=int, default=2000)
    p.add_argument("--nmpc-steps", type=int, default=100, help="0 skips the NMPC")
    p.add_argument("--rounds", type=int, default=10,
                   help="interleaved rounds of the policy and geometric timings")
    p.add_argument("--out", type=Path, default=Path("reports/compute"))
    args = p.parse_args(argv)
    for key in ("calls", "rounds"):
        if getattr(args, key) < 1:
            p.error(f"--{key} {getattr(args, key)}: must be >= 1")
    if args.nmpc_steps < 0 or not args.teams or min(args.teams) < 2:
        p.error(f"--nmpc-steps {args.nmpc_steps} (>= 0), --teams {args.teams} (each >= 2)")
    command = "python -m multilift.export.compute " + " ".join(
        argv if argv is not None else sys.argv[1:])
    write(*study(args.teams, args.calls, args.nmpc_steps, args.rounds), args.out, command)


if __name__ == "__main__":
    main()
