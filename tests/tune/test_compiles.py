"""The compile log names each program and whether the persistent cache served it."""

import time

import jax
import jax.numpy as jnp

from multilift.tune.compiles import compile_log, summarize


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
