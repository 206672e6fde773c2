"""Shared test helpers: quick-compiling jit for functions a test calls only a few times."""

import contextlib

import jax
import pytest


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
