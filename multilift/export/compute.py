"""Compute study (`make bench`): decision time per agent of the exported policy versus the
centralized geometric baseline's time per control step, for N = 2..8 on one CPU core.

The policy is the committed paper actor's architecture (partial observation, H = 3: the input
is 3 (42 + N) wide, so only N one-hot entries change with N); at N = 3 its real weights, else
random weights of the same shape. Timed: the NumPy reference (`numpy_policy`, one observation,
batch 1) and, for scale, the same actor jitted in JAX. The baseline is the jitted geometric
controller on the `full` observation of N MAVs (its whole team per call). Every number is the
median of `calls` calls after warm-up. Run it pinned to one core (the Makefile does:
`taskset -c 0` and single-threaded BLAS / XLA).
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

from multilift.export.numpy_policy import NETWORK_FILE, load_numpy_policy
from multilift.hardware import hardware

POLICY = Path("reports/policies/paper_accbr_partial_h3/policy")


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
    from multilift.train.checkpoint import save_policy
    from multilift.train.networks import ActorSpec, make_actor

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


def geometric_step_s(n: int, calls: int) -> float:
    """Time of one centralized control step for N MAVs (jitted geometric cascade)."""
    from multilift.baselines.geometric import geometric_env_config, make_geometric_controller
    from multilift.envs import env_config
    from multilift.envs.env import MultiLiftEnv

    env = MultiLiftEnv(geometric_env_config(env_config(team=n)))
    state = jax.jit(env.reset)(jax.random.PRNGKey(0))
    return median_call_s(make_geometric_controller(env), state.obs["actor"], calls)


def study(teams, calls: int) -> list[dict]:
    """Rows of the compute table (milliseconds)."""
    from multilift.train.checkpoint import load_policy

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in teams:
            folder = policy_folder(n, Path(tmp))
            obs = np.zeros((1, load_numpy_policy(folder).kernels[0].shape[0]), np.float32)
            rows.append({
                "N": n, "policy_obs_size": obs.shape[1],
                "policy_numpy_ms": 1e3 * median_call_s(load_numpy_policy(folder), obs, calls),
                "policy_jax_ms": 1e3 * median_call_s(load_policy(folder), obs, calls),
                "geometric_step_ms": 1e3 * geometric_step_s(n, calls),
            })
            print(rows[-1], flush=True)
    return rows


def write(rows: list[dict], out: Path, command: str) -> None:
    """compute.json, compute.md (table) and compute.png under `out`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    cores = sorted(os.sched_getaffinity(0))
    host = f"{hardware()}, pinned to core(s) {cores} of {os.cpu_count()}"
    threads = {k: os.environ.get(k) for k in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS",
                                              "XLA_FLAGS")}
    (out / "compute.json").write_text(json.dumps(
        {"hardware": host, "threads": threads, "command": command, "jax": jax.__version__,
         "numpy": np.__version__, "rows": rows}, indent=2) + "\n")
    cols = list(rows[0])
    lines = [f"### Compute per decision — {host}", "", f"`{command}` (jax {jax.__version__}, "
             f"numpy {np.__version__}; {threads})", "",
             "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(f"{v:.3f}" if isinstance(v, float) else str(v)
                                for v in r.values()) + " |" for r in rows]
    (out / "compute.md").write_text("\n".join(lines) + "\n")
    n = [r["N"] for r in rows]
    fig, ax = plt.subplots(figsize=(6, 4))
    for key, label in [("policy_numpy_ms", "policy, NumPy (per agent)"),
                       ("policy_jax_ms", "policy, JAX jit (per agent)"),
                       ("geometric_step_ms", "geometric, JAX jit (whole team)")]:
        ax.plot(n, [r[key] for r in rows], "o-", label=label)
    ax.set(xlabel="team size N", ylabel="time per decision (ms)", yscale="log",
           title=host.split(",")[0][:60])
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "compute.png", dpi=120)


def main(argv=None) -> None:
    """CLI: python -m multilift.export.compute [--teams 2 .. 8] [--calls 2000] [--out ...]."""
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--teams", type=int, nargs="+", default=list(range(2, 9)))
    p.add_argument("--calls", type=int, default=2000)
    p.add_argument("--out", type=Path, default=Path("reports/compute"))
    args = p.parse_args(argv)
    command = "python -m multilift.export.compute " + " ".join(
        argv if argv is not None else sys.argv[1:])
    write(study(args.teams, args.calls), args.out, command)


if __name__ == "__main__":
    main()
