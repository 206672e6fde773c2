"""train.deterministic: XLA's deterministic GPU ops, set before the backend starts."""

import csv
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import jax
import pytest

from multilift.train import determinism
from multilift.train.config import TrainConfig
from multilift.train.logger import TIMING_METRICS

REPO = Path(__file__).resolve().parents[2]


def test_too_late_is_refused_by_name(monkeypatch):
    """Once JAX has started, turning it on must fail, not be ignored."""
    jax.devices()
    monkeypatch.setenv("XLA_FLAGS", "--xla_force_host_platform_device_count=1")
    determinism.apply(False)
    with pytest.raises(RuntimeError, match="train.deterministic=true must be applied before"):
        determinism.apply(True)
    monkeypatch.setenv("XLA_FLAGS", determinism.XLA_FLAG)
    determinism.apply(True)  # already there: nothing to do
    with pytest.raises(RuntimeError, match="train.deterministic=false"):
        determinism.apply(False)
    with pytest.raises(ValueError, match="train.deterministic='yes' must be true or false"):
        TrainConfig(deterministic="yes")


_RUN = textwrap.dedent("""
    import os, sys
    from multilift.train.runner import train
    from multilift.train import determinism
    from tests.train.conftest import tiny
    from tests.train.toy_env import make_toy_env

    determinism.apply(True)  # before the first device call, as multilift.run does
    import jax
    jax.devices()
    assert determinism.flag_set(), os.environ.get("XLA_FLAGS")
    cfg = tiny(deterministic=True, total_env_steps=2 * tiny().steps_per_iteration)
    train(make_toy_env(16), cfg, sys.argv[1], progress=False)
""")


_IMPORT_ALL = textwrap.dedent("""
    import importlib, pkgutil
    import multilift
    from jax._src import xla_bridge

    for module in pkgutil.walk_packages(multilift.__path__, "multilift."):
        if not module.name.endswith("__main__"):
            importlib.import_module(module.name)
            assert not xla_bridge.backends_are_initialized(), module.name
""")


def test_importing_the_package_starts_no_backend():
    """determinism.apply must still be possible after any import: `python -m multilift.bench
    --deterministic` applies it after its imports, and a module-level jnp.array there (the
    env's gravity) had started the backend, so every --deterministic row was refused."""
    env = {**os.environ, "JAX_PLATFORMS": "cpu", "PYTHONPATH": str(REPO)}
    proc = subprocess.run([sys.executable, "-c", _IMPORT_ALL], env=env, cwd=REPO,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]


def _metrics(run_dir: Path) -> list[dict]:
    with (run_dir / "metrics.csv").open(newline="") as f:
        return [{k: v for k, v in r.items() if k not in TIMING_METRICS}
                for r in csv.DictReader(f)]


@pytest.mark.slow
def test_two_deterministic_runs_give_identical_metrics(tmp_path):
    env = {**os.environ, "JAX_PLATFORMS": "cpu", "PYTHONPATH": str(REPO)}
    env.pop("XLA_FLAGS", None)
    for name in ("a", "b"):
        proc = subprocess.run([sys.executable, "-c", _RUN, str(tmp_path / name)], env=env,
                              cwd=REPO, capture_output=True, text=True, timeout=300)
        assert proc.returncode == 0, proc.stderr[-3000:]
    first = _metrics(tmp_path / "a")
    assert len(first) == 2 and first == _metrics(tmp_path / "b")
    assert json.loads((tmp_path / "a" / "train_config.json").read_text())["deterministic"]
