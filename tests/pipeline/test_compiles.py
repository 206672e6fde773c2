"""The compile log names each program and whether the persistent cache served it."""

import time

import jax
import jax.numpy as jnp

from multilift.pipeline.compiles import (
    compile_log,
    covered_seconds,
    enable_compilation_cache,
    stage_seconds,
    summarize,
)
from multilift.pipeline.timing import Stopwatch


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


def test_covered_seconds_counts_nested_and_overlapping_intervals_once():
    """[1, 3] holds [1.5, 2.5]; [2.5, 3.5] overlaps [1, 3] by 0.5; [4, 5] stands alone: 2.5 +
    1 = 3.5 s. Order does not matter; nothing covers nothing."""
    intervals = [(4.0, 5.0), (1.5, 2.5), (1.0, 3.0), (2.5, 3.5)]
    assert covered_seconds(intervals) == 3.5
    assert covered_seconds(intervals[::-1]) == 3.5
    assert covered_seconds([]) == 0.0


def test_stage_seconds_keep_trace_and_lowering_apart():
    stages = [{"stage": "trace", "end": 2.0, "seconds": 1.0},
              {"stage": "trace", "end": 3.0, "seconds": 2.5},  # holds the first: [0.5, 3]
              {"stage": "lower", "end": 4.0, "seconds": 0.75}]
    assert stage_seconds(stages) == {"trace_s": 2.5, "lower_s": 0.75}


def test_a_stopwatch_counts_the_tracing_a_cache_hit_does_not_save():
    """A jitted function that calls another jitted one, traced afresh: the stopwatch sees its
    trace (the sleep inside it) and its lowering, within its wall time."""
    fresh = float(time.time_ns() % 1_000_003)

    @jax.jit
    def inner(x):
        return jnp.cumsum(x) * fresh

    def outer(x):
        time.sleep(0.05)  # the outer trace takes at least this long
        return jnp.sum(inner(x) ** 2)

    with Stopwatch() as watch:
        jax.jit(outer)(jnp.ones(4)).block_until_ready()
    record = watch.record()
    assert record["trace_s"] >= 0.05
    assert record["lower_s"] > 0
    assert record["trace_s"] + record["lower_s"] <= record["wall_s"]
