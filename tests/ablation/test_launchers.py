"""Distributed sweeps for real: a two-cell tiny ablation through Hydra's submitit launcher (local
executor: each cell a process of its own) and, where its plugin is installed, Ray's launcher on
a local Ray instance; each ends with every cell trained, evaluated and in the report."""

import importlib.util
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from multilift.pipeline import layout
from multilift.report.__main__ import main as report_main
from tests.ablation.test_recipe import repo_env

ROOT = Path(__file__).resolve().parents[2]
TINY = ["+ablation=critic", "train=tiny", "ablation.seeds=1", "ablation.budget_env_steps=64",
        "ablation.repetitions=1", "ablation.scenario_duration_s=0.5", "ablation.video=false",
        "evaluation.episodes=1"]


def _sweep_and_report(sweep_dir: Path, out: Path, *launcher: str) -> list[Path]:
    env = repo_env(JAX_DISABLE_MOST_OPTIMIZATIONS="1")  # tiny shapes: compile fast
    proc = subprocess.run([sys.executable, "-m", "multilift.run", *TINY, *launcher,
                           f"hydra.sweep.dir={sweep_dir}"], capture_output=True, text=True,
                          timeout=1500, cwd=ROOT, env=env)
    assert proc.returncode == 0, (proc.stdout + proc.stderr)[-4000:]
    cells = layout.find_cells(sweep_dir)
    assert [c.name for c in cells] == [f"critic={c},evaluation.episodes=1,seed=0"
                                       for c in ("centralized", "local")]
    for cell in cells:
        assert layout.cell_state(cell, "gazebo_like", ["setpoint"]) == layout.DONE, cell
        assert layout.read_json(cell / layout.CELL_FILE)["outcome"] == "trained"
    assert "2 cells in" in (sweep_dir / "status.txt").read_text()
    report_main([str(sweep_dir), "--out", str(out)])
    table = pd.read_csv(out / "critic" / "table.csv").set_index("cell")
    assert list(table["seeds_done"]) == [1, 1] and set(table.index) == {"centralized", "local"}
    return cells


@pytest.mark.slow
def test_a_tiny_sweep_through_the_submitit_local_launcher(tmp_path):
    _sweep_and_report(tmp_path / "critic", tmp_path / "report",
                      "hydra/launcher=submitit_local", "hydra.launcher.timeout_min=30")
    results = list((tmp_path / "critic" / ".submitit").rglob("*_result.pkl"))
    assert len(results) == 2  # one submitit job (a process of its own) per cell


@pytest.mark.slow
@pytest.mark.skipif(importlib.util.find_spec("hydra_plugins.hydra_ray_launcher") is None,
                    reason='Ray\'s launcher is the optional extra: pip install -e ".[ray]"')
def test_a_tiny_sweep_through_the_ray_launcher_on_a_local_ray(tmp_path):
    _sweep_and_report(tmp_path / "critic", tmp_path / "report", "hydra/launcher=ray",
                      "+hydra.launcher.ray.init.num_cpus=2")
