"""Committed cells copied from another ablation's (multilift.ablation.shared) still are that
cell: the same training summary and the same evaluations, so a retrained source cannot leave
a stale copy behind."""

from pathlib import Path

import pytest

from multilift.ablation.shared import REUSED_FROM
from multilift.pipeline import layout

REPORTS = Path(__file__).resolve().parents[2] / "reports"
COPIES = [cell for cells in sorted(REPORTS.glob("*/cells")) for cell in layout.find_cells(cells)
          if REUSED_FROM in (layout.read_json(cell / layout.CELL_FILE) or {})]


def test_the_team_sizes_copy_their_3_mav_cell():
    assert sorted(c.name.rsplit("seed=", 1)[1] for c in COPIES
                  if c.parent.parent.name == "team_size") == ["0", "1", "2"]


@pytest.mark.parametrize("copy", COPIES, ids=lambda c: f"{c.parent.parent.name}/{c.name}")
def test_a_copied_cell_is_its_source(copy):
    info = layout.read_json(copy / layout.CELL_FILE)
    source = REPORTS / info[REUSED_FROM]
    assert source.is_dir(), f"{copy} names {source}, which reports/ no longer has"
    for name in (layout.SUMMARY_FILE, layout.METRICS_FILE, layout.TRAIN_CONFIG_FILE):
        assert (copy / name).read_bytes() == (source / name).read_bytes(), name
    for scenario in info["scenarios"]:
        ours, theirs = (layout.eval_dir(c, info["eval"], scenario) for c in (copy, source))
        for path in theirs.iterdir():
            assert (ours / path.name).read_bytes() == path.read_bytes(), f"{scenario}/{path.name}"
