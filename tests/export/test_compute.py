"""The compute study (`make bench`'s second line): its options, its rounds and its files."""

import json
import re

import pandas as pd
import pytest

from multilift.export import compute


@pytest.mark.parametrize("argv, message", [
    (["--rounds", "0"], "--rounds 0: must be >= 1"),
    (["--calls", "0"], "--calls 0: must be >= 1"),
    (["--teams", "1", "3"], r"--teams \[1, 3\] \(each >= 2\)"),
    (["--nmpc-steps", "-1"], r"--nmpc-steps -1 \(>= 0\)"),
])
def test_bad_options_are_refused_by_name(argv, message, capsys):
    with pytest.raises(SystemExit):
        compute.main(argv)
    assert re.search(message, capsys.readouterr().err)


@pytest.mark.slow
def test_the_study_keeps_every_round_and_reads_the_claims(tmp_path):
    compute.main(["--teams", "2", "3", "--calls", "3", "--rounds", "2", "--nmpc-steps", "0",
                  "--out", str(tmp_path)])
    study = json.loads((tmp_path / "compute.json").read_text())
    assert [r["N"] for r in study["rows"]] == [2, 3]
    for n in ("2", "3"):
        assert set(study["samples"][n]) == {"policy_numpy_ms", "policy_onnx_ms",
                                            "policy_jax_ms", "geometric_step_ms"}
        assert all(len(v) == 2 and min(v) > 0 for v in study["samples"][n].values())
    verdicts = pd.read_csv(tmp_path / "verdicts.csv")
    assert list(verdicts["verdict"]) == ["inconclusive"] * 4  # 5 and 6 MAVs not timed
    assert verdicts["reasons"].str.startswith("not timed").all()
    assert "## Verdicts (verdicts.csv)" in (tmp_path / "compute.md").read_text()
