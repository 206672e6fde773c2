"""The name of the machine jax runs on, for every table and figure that publishes a number."""

import platform
from pathlib import Path

import jax


def hardware() -> str:
    """Human-readable name of the accelerator (or CPU) jax runs on."""
    dev = jax.devices()[0]
    if dev.platform == "cpu":
        model = next((ln.split(":", 1)[1].strip() for ln in Path("/proc/cpuinfo").read_text()
                      .splitlines() if ln.startswith("model name")), platform.processor())
        return f"CPU: {model} ({jax.local_device_count()} jax device)"
    return f"{dev.platform.upper()}: {dev.device_kind} x{jax.local_device_count()}"
