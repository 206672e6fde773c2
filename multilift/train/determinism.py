"""`train.deterministic=true`: the same seed on the same GPU model gives the same metrics.

XLA:GPU is run to run non-deterministic in two places: atomics-based scatters and reductions
(whose summation order depends on thread scheduling) and autotuning (timing picks the GEMM and
fusion kernels, so two processes can compile different kernels). `--xla_gpu_deterministic_ops`
switches the former to deterministic implementations and turns autotuning off. The PRNG
(threefry, JAX's default `jax_default_prng_impl`) is deterministic already; the CPU backend is
too. XLA reads its flags once, when JAX initialises the backend: `apply` must run before that
(`multilift.pipeline.config.configure` calls it before it touches a device).
"""

import os

XLA_FLAG = "--xla_gpu_deterministic_ops=true"


def flag_set() -> bool:
    """Whether this process's XLA_FLAGS ask for deterministic GPU ops."""
    return XLA_FLAG in os.environ.get("XLA_FLAGS", "").split()


def apply(deterministic: bool) -> None:
    """Add XLA_FLAG to XLA_FLAGS if `deterministic` (no-op if there already).

    Raises RuntimeError when the backend is already initialised without it (too late), or
    when deterministic is off but the flag is set (a run would be recorded wrongly).
    """
    from jax._src import xla_bridge

    if deterministic == flag_set():
        return
    if not deterministic:
        raise RuntimeError(f"XLA_FLAGS holds {XLA_FLAG} but train.deterministic=false; set "
                           "train.deterministic=true so the run folder says so, or unset it")
    if xla_bridge.backends_are_initialized():
        raise RuntimeError("train.deterministic=true must be applied before JAX initialises its "
                           f"backend: start the process with XLA_FLAGS={XLA_FLAG}, or apply it "
                           "before the first device call")
    os.environ["XLA_FLAGS"] = " ".join([os.environ.get("XLA_FLAGS", ""), XLA_FLAG]).strip()
