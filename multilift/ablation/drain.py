"""Finish what is in flight, start nothing new: `<sweep>/drain` (layout.DRAIN_FILE).

A sweep whose time is nearly up (a lease of a GPU, a cluster allocation) should not start a
seed program it cannot finish: an interrupted program keeps its checkpoint only on the machine
that ran it. Making the file, `touch <sweep>/drain`, asks every process of that sweep to let
the program in flight train and evaluate, then start no other: `multilift.ablation.cell` checks
before each program group, and the job stops as a time limit's SIGINT stops it (`multilift.run`
prints how to go on). The next command into the sweep goes on where it stopped.

Only a file made after the process started counts, so a file left from an earlier command
asks nothing of a later one; remove it or not, as you like. `experiments/ablations.sh` makes
it at DRAIN_AT_S.
"""

import time
from pathlib import Path

from multilift.pipeline import layout

STARTED = time.time()  # this process's start, as near as importing this module


def requested(sweep_dir: Path, since: float = STARTED) -> bool:
    """Whether `<sweep_dir>/drain` exists and was made (last touched) at or after `since`."""
    path = Path(sweep_dir) / layout.DRAIN_FILE
    try:
        return path.stat().st_mtime >= since
    except FileNotFoundError:
        return False
