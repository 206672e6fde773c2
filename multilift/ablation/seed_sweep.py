"""Seed a sweep folder with a report's committed cells of this code's task revision.

A report keeps the small files of its cells (`reports/<ablation>/cells/`), so a sweep on a fresh
machine skips what is done and evaluates what is trained. Cells of an older task revision stay
behind: they are retrained under the current definitions rather than mixed with them (and
the sweep's report, rebuilt from the sweep folder, then no longer lists them). So do cells of
another budget (`ablation.budget_env_steps`) where the sweep names its own (`--budget`): an
ablation whose returns still rise is retrained at a larger budget, its cells replacing the
committed ones as they finish. A cell already in the sweep folder is left as it is (it is the
live one, with its checkpoints).

    python -m multilift.ablation.seed_sweep reports/critic/cells runs/ablations/critic
    python -m multilift.ablation.seed_sweep reports/critic/cells runs/ablations/critic \
        --budget 301989888
"""

import argparse
import shutil
from pathlib import Path

from omegaconf import OmegaConf

from multilift.console import say
from multilift.envs.revision import TASK_REVISION, recorded_revision
from multilift.pipeline import layout


def recorded_budget(cell: Path) -> int | None:
    """The cell's `ablation.budget_env_steps` (its config.yaml), None where it records none."""
    path = Path(cell) / layout.CONFIG_FILE
    if not path.exists():
        return None
    budget = OmegaConf.select(OmegaConf.load(path), "ablation.budget_env_steps")
    return None if budget is None else int(budget)


def seed_sweep(cells_dir: Path, sweep_dir: Path,
               budget: int | None = None) -> tuple[list[str], list[str], list[str]]:
    """Copy the cell folders of cells_dir trained under TASK_REVISION (and, budget given, at
    that budget) into sweep_dir, those not there yet; returns (copied, left out as of an older
    revision, left out as of another budget), folder names."""
    copied, old, other = [], [], []
    sweep_dir = Path(sweep_dir)
    sweep_dir.mkdir(parents=True, exist_ok=True)
    for cell in layout.find_cells(cells_dir):  # none where cells_dir is absent
        if recorded_revision(cell) != TASK_REVISION:
            old.append(cell.name)
        elif budget is not None and recorded_budget(cell) != budget:
            other.append(cell.name)
        elif not (sweep_dir / cell.name).exists():
            shutil.copytree(cell, sweep_dir / cell.name)
            copied.append(cell.name)
    return copied, old, other


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    p.add_argument("cells_dir", type=Path, help="a report's cells/ folder")
    p.add_argument("sweep_dir", type=Path, help="the sweep folder (hydra.sweep.dir)")
    p.add_argument("--budget", type=int, default=None,
                   help="the sweep's ablation.budget_env_steps: cells of another are left out")
    args = p.parse_args(argv)
    if args.budget is not None and args.budget <= 0:
        p.error(f"--budget={args.budget}: must be a positive number of env steps")
    copied, old, other = seed_sweep(args.cells_dir, args.sweep_dir, args.budget)
    left = (f"; left out {len(old)} of an older task revision (retrained, not mixed)"
            if old else "")
    if other:
        left += (f"; left out {len(other)} of another budget (retrained at "
                 f"ablation.budget_env_steps={args.budget}, not mixed)")
    say(f"[multilift.ablation] {args.sweep_dir}: {len(copied)} committed cell(s) of task "
        f"revision {TASK_REVISION} from {args.cells_dir}{left}")


if __name__ == "__main__":
    main()
