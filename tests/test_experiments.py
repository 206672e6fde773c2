"""The device scripts refuse a bad setting, by name, before they start anything."""

import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("script, env, message", [
    ("ablations_gpu.sh", {"MAX_JOBS": "three"}, "MAX_JOBS=three must be a positive integer"),
    ("ablations_gpu.sh", {"SEEDS": "0"}, "SEEDS=0 must be a positive integer"),
    ("ablations_gpu.sh", {"PARALLEL": "yes"}, "PARALLEL=yes must be true or false"),
    ("ablations_gpu.sh", {"SNAPSHOT_S": "-1"}, "SNAPSHOT_S=-1 must be a positive integer"),
    ("ablations_gpu.sh", {"ABLATIONS": "critic teamsize"},
     "ABLATIONS: 'teamsize' is not one of: action_space critic history observation team_size"),
    ("ablations_gpu.sh", {"EXTRA_teamsize": "train.microbatches=2"},
     "EXTRA_teamsize names an ablation: 'teamsize' is not one of: action_space critic"),
    ("tune_gpu.sh", {"TUNE_LIMIT_S": "9m"}, "TUNE_LIMIT_S=9m must be a positive integer"),
])
def test_bad_settings_fail_before_anything_runs(script, env, message, tmp_path):
    out = tmp_path / "out"
    proc = subprocess.run(["bash", f"experiments/{script}"], cwd=REPO, capture_output=True,
                          text=True, timeout=60, env={**os.environ, "OUT": str(out), **env})
    assert proc.returncode == 2
    assert message in proc.stderr
    assert not out.exists()  # nothing started: no output folder, no hardware probe


def test_session_script_names_its_commands_on_a_bad_one():
    proc = subprocess.run(["bash", "experiments/gpu_session5.sh", "all"], cwd=REPO,
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert "sweeps|shared|team" in proc.stderr
