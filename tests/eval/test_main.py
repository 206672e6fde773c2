"""`python -m multilift.eval`: an output folder that cannot be written is refused before the
rollouts start."""

import time
from pathlib import Path

import pytest

from multilift.eval.__main__ import main

COMMITTED = Path(__file__).resolve().parents[2] / "reports/policies/paper_accbr_partial_h3"


def test_unwritable_output_is_refused_before_the_rollouts(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder\n")
    start = time.perf_counter()
    with pytest.raises(SystemExit, match=f"{blocker / 'out'} cannot be written"):
        main([f"run={COMMITTED}", "scenario=hover", "eval=clean", "repetitions=1",
              "mcap=false", "video=false", f"out={blocker / 'out'}"])
    assert time.perf_counter() - start < 10.0  # no env built, nothing compiled
