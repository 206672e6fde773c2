"""Which XLA programs of this process came from the persistent compilation cache.

JAX reports through `jax.monitoring`: every backend compile ends with a duration event naming
its program, and a persistent-cache hit records an event inside that compile, before it ends.
A tuning trial reads the compiles since it started, to show (compilation.json) that trials
share their programs: only what the sampled values change should compile again.
"""

import threading

_CACHE_HIT = "/jax/compilation_cache/cache_hits"
_BACKEND_COMPILE = "/jax/core/compile/backend_compile_duration"


class CompileLog:
    """Every backend compile of the process: {"program", "cache_hit", "seconds"}, in order."""

    def __init__(self):
        import jax

        self.compiles: list[dict] = []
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


def summarize(compiles: list[dict]) -> dict:
    """Counts, compile seconds and the programs compiled afresh (cache misses)."""
    missed = [c for c in compiles if not c["cache_hit"]]
    return {"programs": len(compiles), "cache_hits": len(compiles) - len(missed),
            "compiled": sorted({c["program"] for c in missed}),
            "compile_s": sum(c["seconds"] for c in missed),
            "cache_load_s": sum(c["seconds"] for c in compiles if c["cache_hit"]),
            "compiles": compiles}


_LOG: CompileLog | None = None


def compile_log() -> CompileLog:
    """The process's log (listeners cannot be removed, so there is one, started on first use)."""
    global _LOG
    if _LOG is None:
        _LOG = CompileLog()
    return _LOG
