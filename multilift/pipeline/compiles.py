"""Which XLA programs of this process came from the persistent compilation cache.

JAX reports through `jax.monitoring`: every backend compile ends with a duration event naming
its program, and a persistent-cache hit records an event inside that compile, before it ends.
A tuning trial (or an ablation job: one cell and its seeds) reads the compiles since it
started, to show (compilation.json) that they share their programs through the persistent
cache: only what the sampled values (the cell's setting) change should compile again.
The log also keeps the seconds JAX spent tracing programs to jaxprs and lowering them to
StableHLO: host work that a cache hit does not save.
"""

import json
import threading
import time
from pathlib import Path

from multilift.pipeline.layout import COMPILATION_FILE

_CACHE_HIT = "/jax/compilation_cache/cache_hits"
_BACKEND_COMPILE = "/jax/core/compile/backend_compile_duration"
_STAGES = {"/jax/core/compile/jaxpr_trace_duration": "trace",
           "/jax/core/compile/jaxpr_to_mlir_module_duration": "lower"}


class CompileLog:
    """Every backend compile of the process: {"program", "cache_hit", "seconds"}, in order;
    and every trace and lowering: {"stage": "trace" or "lower", "end": time.perf_counter() at
    its end, "seconds"} (traces may nest, e.g. an eager op run while a function traces:
    `stage_seconds` counts their overlap once)."""

    def __init__(self):
        import jax

        self.compiles: list[dict] = []
        self.stages: list[dict] = []
        self._hit = threading.local()  # a compile and its cache event share a thread
        jax.monitoring.register_event_listener(self._on_event)
        jax.monitoring.register_event_duration_secs_listener(self._on_duration)

    def _on_event(self, event: str, **_) -> None:
        if event == _CACHE_HIT:
            self._hit.value = True

    def _on_duration(self, event: str, duration_secs: float, **kwargs) -> None:
        if event == _BACKEND_COMPILE:
            self.compiles.append({"program": str(kwargs.get("fun_name", "")),
                                  "cache_hit": getattr(self._hit, "value", False),
                                  "seconds": float(duration_secs)})
            self._hit.value = False
        elif event in _STAGES:
            self.stages.append({"stage": _STAGES[event], "end": time.perf_counter(),
                                "seconds": float(duration_secs)})


def summarize(compiles: list[dict]) -> dict:
    """Counts, compile seconds and the programs compiled afresh (cache misses)."""
    missed = [c for c in compiles if not c["cache_hit"]]
    return {"programs": len(compiles), "cache_hits": len(compiles) - len(missed),
            "compiled": sorted({c["program"] for c in missed}),
            "compile_s": sum(c["seconds"] for c in missed),
            "cache_load_s": sum(c["seconds"] for c in compiles if c["cache_hit"]),
            "compiles": compiles}


def covered_seconds(intervals: list[tuple[float, float]]) -> float:
    """The length of the union of (start, end) intervals: nested or overlapping ones once."""
    total, reach = 0.0, float("-inf")
    for start, end in sorted(intervals):
        if end > reach:
            total += end - max(start, reach)
            reach = end
    return total


def stage_seconds(stages: list[dict]) -> dict:
    """{"trace_s", "lower_s"}: wall seconds spent tracing and lowering, each the union of its
    stage's intervals (an outer trace holds the inner ones)."""
    return {f"{name}_s": covered_seconds([(s["end"] - s["seconds"], s["end"])
                                          for s in stages if s["stage"] == name])
            for name in ("trace", "lower")}


def record_compiles(folders, compiles: list[dict]) -> dict:
    """Write `summarize(compiles)` to each folder's COMPILATION_FILE; returns it."""
    record = summarize(compiles)
    for folder in folders:
        (Path(folder) / COMPILATION_FILE).write_text(json.dumps(record, indent=2) + "\n")
    return record


def enable_compilation_cache(path) -> None:
    """Keep every program (however quick to compile) in XLA's persistent cache at `path`.

    A cache this process already opened elsewhere is closed first: jax reads the folder
    setting only when the cache opens, at the first compile."""
    import jax
    from jax.experimental.compilation_cache import compilation_cache

    if jax.config.jax_compilation_cache_dir != str(path):
        jax.config.update("jax_compilation_cache_dir", str(path))
        compilation_cache.reset_cache()
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0)
    jax.config.update("jax_persistent_cache_min_entry_size_bytes", -1)


_LOG: CompileLog | None = None


def compile_log() -> CompileLog:
    """The process's log (listeners cannot be removed, so there is one, started on first use)."""
    global _LOG
    if _LOG is None:
        _LOG = CompileLog()
    return _LOG
