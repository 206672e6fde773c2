"""The device scripts refuse a bad setting, by name, before they start anything, and their
dry runs show each session command's sweeps with settings that compose and validate."""

import os
import subprocess
from pathlib import Path

import pytest

from multilift.run import configure
from tests.ablation.test_config import compose_config, swept

REPO = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("script, env, message", [
    ("ablations_gpu.sh", {"MAX_JOBS": "three"}, "MAX_JOBS=three must be a positive integer"),
    ("ablations_gpu.sh", {"SEEDS": "0"}, "SEEDS=0 must be a positive integer"),
    ("ablations_gpu.sh", {"PARALLEL": "yes"}, "PARALLEL=yes must be true or false"),
    ("ablations_gpu.sh", {"SNAPSHOT_S": "-1"}, "SNAPSHOT_S=-1 must be a positive integer"),
    ("ablations_gpu.sh", {"SEEDS_critic": "0"}, "SEEDS_critic=0 must be a positive integer"),
    ("ablations_gpu.sh", {"ABLATIONS": "critic teamsize"},
     "ABLATIONS: 'teamsize' is not one of: action_space critic history observation team_size"),
    ("ablations_gpu.sh", {"EXTRA_teamsize": "train.microbatches=2"},
     "EXTRA_teamsize names an ablation: 'teamsize' is not one of: action_space critic"),
    ("tune_gpu.sh", {"TUNE_LIMIT_S": "9m"}, "TUNE_LIMIT_S=9m must be a positive integer"),
    ("gpu_session9.sh resume", {"LIMIT_S": "9m", "DRY_RUN": "true"},
     "LIMIT_S=9m must be a positive integer"),
    ("gpu_session7.sh first", {"LIMIT_S": "abc", "DRY_RUN": "true"},
     "LIMIT_S=abc must be a positive integer"),
])
def test_bad_settings_fail_before_anything_runs(script, env, message, tmp_path):
    out = tmp_path / "out"
    proc = subprocess.run(["bash", *f"experiments/{script}".split()], cwd=REPO,
                          capture_output=True, text=True, timeout=60,
                          env={**os.environ, "OUT": str(out), **env})
    assert proc.returncode == 2
    assert message in proc.stderr
    assert not out.exists()  # nothing started: no output folder, no hardware probe


@pytest.mark.parametrize("script, usage", [("gpu_session5.sh", "sweeps|shared|team"),
                                           ("gpu_session9.sh", "first|resume|finish|next")])
def test_session_script_names_its_commands_on_a_bad_one(script, usage):
    proc = subprocess.run(["bash", f"experiments/{script}", "all"], cwd=REPO,
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert usage in proc.stderr


def _dry_run(command: str, script: str = "gpu_session7.sh") -> dict[str, list[str]]:
    """{ablation: its other overrides} of a session command's sweeps, from DRY_RUN=true
    (nothing runs)."""
    proc = subprocess.run(["bash", f"experiments/{script}", command], cwd=REPO,
                          capture_output=True, text=True, timeout=60,
                          env={**os.environ, "DRY_RUN": "true"})
    assert proc.returncode == 0, proc.stderr
    sweeps = {}
    for line in proc.stdout.splitlines():
        head, overrides = line.split(" -m multilift.run ")
        assert head == "python3"
        ablation, *args = overrides.split()
        sweeps[ablation.removeprefix("+ablation=")] = args
    return sweeps


def _tree(folder: Path) -> set[Path]:
    return set(folder.rglob("*")) if folder.exists() else set()


def test_session_commands_send_each_setting_to_its_own_sweep():
    before = _tree(REPO / "runs")  # `make run` may have written runs/ already
    first = _dry_run("first")
    assert list(first) == ["team_size", "critic", "observation"]
    assert "ablation.seeds=1" in first["team_size"] and "train.microbatches=2" in first["team_size"]
    for other in ("critic", "observation"):
        assert "ablation.seeds=2" in first[other] and "train.microbatches=2" not in first[other]
    six = _dry_run("six")
    assert list(six) == ["team_size"] and "ablation.seeds=1" in six["team_size"]
    assert "train.microbatches=2" not in six["team_size"]
    assert list(_dry_run("second")) == ["history", "observation", "action_space"]
    assert _dry_run("first", "gpu_session9.sh") == first  # session 9 ran session 7's first
    assert list(_dry_run("resume", "gpu_session9.sh")) == ["critic", "observation", "history"]
    assert list(_dry_run("finish", "gpu_session9.sh")) == ["history", "observation"]
    upcoming = _dry_run("next", "gpu_session9.sh")
    assert list(upcoming) == ["history", "action_space", "team_size"]
    assert all("ablation.seeds=2" in args for args in upcoming.values())
    assert "train.microbatches=2" in upcoming["team_size"]
    assert "train.microbatches=2" not in upcoming["action_space"]
    assert _tree(REPO / "runs") == before  # a dry run starts nothing


SESSION_COMMANDS = [("gpu_session7.sh", c) for c in ("first", "team", "six", "second")] + [
    ("gpu_session9.sh", c) for c in ("resume", "finish", "next")]


@pytest.mark.parametrize("script, command", SESSION_COMMANDS)
def test_session_command_lines_compose_and_validate_for_every_cell(script, command, tmp_path):
    for ablation, args in _dry_run(command, script).items():
        kept = [a for a in args if not a.startswith("hydra.")]
        axis, values = swept(ablation, *kept)
        for value in values:  # configure refuses a bad key or value by name
            cell = compose_config([f"+ablation={ablation}", *kept, f"{axis}={value}"])
            configure(cell, tmp_path)
