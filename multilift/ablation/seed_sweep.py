"""Seed a sweep folder with a report's committed cells of this code's task revision.

A report keeps the small files of its cells (`reports/<ablation>/cells/`), so a sweep on a fresh
machine skips what is done and evaluates what is trained. Cells of an older task revision stay
behind: they are retrained under the current definitions rather than mixed with them (and
the sweep's report, rebuilt from the sweep folder, then no longer lists them). A cell already
in the sweep folder is left as it is (it is the live one, with its checkpoints).

    python -m multilift.ablation.seed_sweep reports/critic/cells runs/ablations/critic
"""

import argparse
import shutil
from pathlib import Path

from multilift.console import say
from multilift.envs.revision import TASK_REVISION, recorded_revision
from multilift.pipeline import layout


def seed_sweep(cells_dir: Path, sweep_dir: Path) -> tuple[list[str], list[str]]:
    """Copy the cell folders of cells_dir trained under TASK_REVISION into sweep_dir (those
    not there yet); returns (copied, left out as of an older revision), folder names."""
    copied, old = [], []
    sweep_dir = Path(sweep_dir)
    sweep_dir.mkdir(parents=True, exist_ok=True)
    for cell in layout.find_cells(cells_dir):  # none where cells_dir is absent
        if recorded_revision(cell) != TASK_REVISION:
            old.append(cell.name)
        elif not (sweep_dir / cell.name).exists():
            shutil.copytree(cell, sweep_dir / cell.name)
            copied.append(cell.name)
    return copied, old


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    p.add_argument("cells_dir", type=Path, help="a report's cells/ folder")
    p.add_argument("sweep_dir", type=Path, help="the sweep folder (hydra.sweep.dir)")
    args = p.parse_args(argv)
    copied, old = seed_sweep(args.cells_dir, args.sweep_dir)
    left = (f"; left out {len(old)} of an older task revision (retrained, not mixed)"
            if old else "")
    say(f"[multilift.ablation] {args.sweep_dir}: {len(copied)} committed cell(s) of task "
        f"revision {TASK_REVISION} from {args.cells_dir}{left}")


if __name__ == "__main__":
    main()
