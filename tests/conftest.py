"""Shared test helpers: a compilation cache for the whole run, quick-compiling jit.

Identical programs (the same env or trainer built again in another test, another xdist worker or
a CLI subprocess) compile once per machine: XLA's persistent cache is keyed by the program, so a
hit is the same executable. Set before jax is imported so subprocesses inherit it.
"""

import contextlib
import os
import tempfile
from pathlib import Path

os.environ.setdefault("JAX_COMPILATION_CACHE_DIR",
                      str(Path(tempfile.gettempdir()) / f"multilift-test-jax-cache-{os.getuid()}"))
os.environ.setdefault("JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS", "0")
os.environ.setdefault("JAX_PERSISTENT_CACHE_MIN_ENTRY_SIZE_BYTES", "0")
# XLA:CPU's loop emitters compile the MJX programs the tests are made of ~25 % faster than its
# fusion emitters (one 3-MAV reset-and-step program: 11-13 s against 15-17 s with most
# optimisations off, 15 s against 20 s with them on); the suite is compile-bound. Only the
# tests: `make run` keeps XLA's default, under which it trains ~1.3x faster for ~12 s more of
# compile (session 31, 393,216 env steps on the 2-core CPU, two runs each: 5,358-5,671 against
# 4,126-4,201 env steps/s after 81-85 s against 70-73 s of compile).
_EMITTERS = "--xla_cpu_use_fusion_emitters=false"
if "xla_cpu_use_fusion_emitters" not in os.environ.get("XLA_FLAGS", ""):
    os.environ["XLA_FLAGS"] = f"{os.environ.get('XLA_FLAGS', '')} {_EMITTERS}".strip()

import jax  # noqa: E402
import pytest  # noqa: E402


@contextlib.contextmanager
def fast_compile():
    """Compile with most XLA optimisations off: ~2x faster builds, fine for a handful of calls."""
    previous = jax.config.read("jax_disable_most_optimizations")
    jax.config.update("jax_disable_most_optimizations", True)
    try:
        yield
    finally:
        jax.config.update("jax_disable_most_optimizations", previous)


def quick_jit(fn, *args):
    """jit `fn`, compile it for `args` under `fast_compile`, return the compiled callable."""
    with fast_compile():
        return jax.jit(fn).lower(*args).compile()


@pytest.fixture(scope="session")
def key():
    return jax.random.PRNGKey(0)


def shipped_scenario(name: str, **changes):
    """conf/scenario/<name>.yaml as `python -m multilift.eval` composes it, with `changes`."""
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from multilift.eval.harness import Scenario
    from multilift.run import CONF_DIR

    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose(config_name="evaluate", overrides=[f"scenario={name}", "run=x"])
    return Scenario(**{**OmegaConf.to_container(cfg.scenario, resolve=True), **changes})
