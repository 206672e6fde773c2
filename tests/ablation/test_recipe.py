"""The README's tiny CPU ablation, run as written (its folders moved under tmp_path): two cells
trained and evaluated without videos, folder names without the train preset, one
compilation.json per cell, and the report of the sweep."""

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from multilift.pipeline import layout

ROOT = Path(__file__).resolve().parents[2]


def repo_env(**extra: str) -> dict:
    """This process's environment with the repository first on PYTHONPATH."""
    path = [str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])]
    return {**os.environ, "PYTHONPATH": os.pathsep.join(path), **extra}


def readme_recipe(document: str = "README.md") -> list[list[str]]:
    """The commands of the document's code block that runs `+ablation=... train=tiny`."""
    blocks = re.findall(r"```bash\n(.*?)```", (ROOT / document).read_text(), re.S)
    (block,) = [b for b in blocks if "+ablation=" in b and "train=tiny" in b]
    lines = block.replace("\\\n", " ").strip().splitlines()
    return [shlex.split(line, comments=True) for line in lines]


def test_the_recipe_is_the_sweep_then_its_report_in_the_readme_and_the_docs():
    sweep, report = readme_recipe()
    assert sweep[:3] == ["python", "-m", "multilift.run"] and "ablation.video=false" in sweep
    assert report[:3] == ["python", "-m", "multilift.report"]
    assert readme_recipe("docs/ablations.md") == [sweep, report]


@pytest.mark.slow
def test_the_readme_tiny_ablation_runs_and_reports(tmp_path):
    commands = [[sys.executable, *words[1:]] for words in readme_recipe()]
    commands = [[w.replace("runs/", f"{tmp_path}/") for w in c] for c in commands]
    for command in commands:
        proc = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=1200,
                              env=repo_env())
        assert proc.returncode == 0, proc.stderr[-4000:]
    sweep_dir = tmp_path / "ablations" / "action_space_tiny"
    cells = layout.find_cells(sweep_dir)
    assert [c.name for c in cells] == ["action_space=acc,seed=0", "action_space=vel,seed=0"]
    for cell in cells:
        assert layout.cell_state(cell, "gazebo_like", ["setpoint"]) == layout.DONE
        evaluated = layout.eval_dir(cell, "gazebo_like", "setpoint")
        assert (evaluated / "summary.json").exists() and not list(evaluated.glob("*.mp4"))
        assert (cell / "compilation.json").exists()
    assert (sweep_dir / layout.COMPILATION_CACHE_DIR).is_dir()
    out = tmp_path / "ablation_reports" / "action_space"
    table = pd.read_csv(out / "table.csv")
    assert set(table["cell"]) >= {"acc", "vel"}
    assert (out / "training_curves.png").stat().st_size > 5000
