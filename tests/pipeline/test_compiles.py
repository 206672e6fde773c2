"""The compile log names each program and whether the persistent cache served it."""

import time

import jax
import jax.numpy as jnp

from multilift.pipeline.compiles import compile_log, enable_compilation_cache, summarize


def test_a_program_lowered_again_comes_from_the_persistent_cache():
    """conftest turns the persistent cache on; a constant new to it makes the first compile a
    miss, and the same function traced afresh (the same program) then a hit."""
    log = compile_log()
    start = len(log.compiles)
    fresh = float(time.time_ns() % 1_000_003)

    def build():
        def scaled_sum(x):
            return jnp.sum(x * fresh)
        return scaled_sum

    for _ in range(2):  # two function objects: no in-memory cache between them
        jax.jit(build())(jnp.ones(3)).block_until_ready()
    record = summarize(log.compiles[start:])
    mine = [c for c in record["compiles"] if c["program"] == "jit(scaled_sum)"]
    assert [c["cache_hit"] for c in mine] == [False, True]
    assert "jit(scaled_sum)" in record["compiled"] and record["cache_hits"] >= 1


def test_enabling_the_cache_in_another_folder_moves_it_there(tmp_path):
    """jax opens its cache once, at the first compile: enable_compilation_cache closes the one
    this process opened (conftest's) so that the new folder is used from the next compile."""
    before = jax.config.jax_compilation_cache_dir
    fresh = float(time.time_ns() % 1_000_003)
    jax.jit(lambda x: jnp.sum(x - fresh))(jnp.ones(2)).block_until_ready()  # cache opened
    try:
        enable_compilation_cache(tmp_path / "cache")
        jax.jit(lambda x: jnp.sum(x * fresh))(jnp.ones(2)).block_until_ready()
        assert any((tmp_path / "cache").iterdir())
    finally:
        enable_compilation_cache(before)
    assert jax.config.jax_compilation_cache_dir == before
