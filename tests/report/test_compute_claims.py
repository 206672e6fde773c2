"""The paper's claims on computation against team size, read from compute study samples."""

import json

import numpy as np
import pytest

from multilift.report import compute_claims as cc
from multilift.report.verdicts import readme_section

CONSTANT_6, GROWS_6 = cc.COMPUTE_CLAIMS[1], cc.COMPUTE_CLAIMS[3]


def study(policy: dict | None = None, nmpc: dict | None = None) -> dict:
    """compute.json's content with samples {N: [ms]} of the policy and the NMPC."""
    samples = {}
    for key, values in (("policy_onnx_ms", policy or {}), ("nmpc_step_ms", nmpc or {})):
        for n, v in values.items():
            samples.setdefault(str(n), {})[key] = list(v)
    return {"hardware": "CPU: test", "rows": [], "samples": samples}


def test_rounds_pair_and_give_a_t_interval():
    # differences 0, 0.2, 0.1: mean 0.1, std 0.1; t(0.975, 2) = 4.303 -> ±0.2484
    found = cc.round_difference([1.0, 1.2, 1.1], [1.0, 1.0, 1.0])
    assert found.estimate == pytest.approx(0.1)
    assert (found.low, found.high) == pytest.approx((0.1 - 0.24843, 0.1 + 0.24843), abs=1e-4)
    assert found.n == "3 round pairs" and found.method == cc.PAIRED_ROUNDS
    with pytest.raises(ValueError, match="3 rounds against 2"):
        cc.round_difference([1, 2, 3], [1, 2])


def test_medians_of_control_steps_and_their_bootstrap():
    found = cc.median_difference([2.0] * 25, [1.0] * 25)
    assert (found.estimate, found.low, found.high) == (1.0, 1.0, 1.0)
    spread = cc.median_difference(np.arange(30.0) + 100, np.arange(30.0))
    assert spread.estimate == pytest.approx(100.0) and spread.low < 100 < spread.high
    assert spread.n == "30 + 30 control steps"


@pytest.mark.parametrize("scale, verdict", [(1.02, "reproduced"), (1.5, "contradicted"),
                                            (1.1, "inconclusive")])
def test_constant_time_reads_the_rounds_against_a_10_percent_margin(scale, verdict):
    base = np.array([0.140, 0.142, 0.141, 0.139, 0.143])
    row = cc.claim_row(CONSTANT_6, study({3: base, 6: base * scale}))
    assert row["verdict"] == verdict, row
    assert row["margin"] == pytest.approx(0.1 * 0.141)
    assert row["contrast"] == "6 MAVs - 3 MAVs" and "CPU: test" in row["note"]


def test_growth_reads_the_bootstrap_against_0():
    rng = np.random.default_rng(1)
    three, six = 30 + rng.random(40), 80 + rng.random(40)
    assert cc.claim_row(GROWS_6, study(nmpc={3: three, 6: six}))["verdict"] == "reproduced"
    assert cc.claim_row(GROWS_6, study(nmpc={3: six, 6: three}))["verdict"] == "contradicted"


def test_too_few_samples_or_a_missing_team_size_are_inconclusive():
    row = cc.claim_row(CONSTANT_6, study({3: [0.14, 0.14], 6: [0.14, 0.14]}))
    assert (row["verdict"], row["reasons"]) == ("inconclusive", "2 rounds")
    row = cc.claim_row(GROWS_6, study(nmpc={3: [30.0] * 5, 6: [80.0] * 5}))
    assert (row["verdict"], row["reasons"]) == ("inconclusive", "5 control steps")
    row = cc.claim_row(GROWS_6, study(nmpc={3: [30.0] * 25}))
    assert (row["verdict"], row["reasons"]) == ("inconclusive", "not timed: 6 MAVs")
    assert row["effect_text"] == "—"


def test_a_claim_names_its_allowed_values():
    with pytest.raises(ValueError, match="timing='gpu_ms': allowed policy_onnx_ms, nmpc_step_ms"):
        cc.ComputeClaim("q", "gpu_ms", 6, 3, "equal", "")
    with pytest.raises(ValueError, match="direction='less': allowed equal, greater"):
        cc.ComputeClaim("q", "nmpc_step_ms", 6, 3, "less", "")


def test_the_verdicts_file_the_table_section_and_the_readme(tmp_path):
    folder = tmp_path / "compute"
    with pytest.raises(SystemExit, match="compute.json: no compute study"):
        cc.write_verdicts(folder)
    folder.mkdir()
    flat = [0.14] * 5
    (folder / cc.COMPUTE_FILE).write_text(json.dumps(study(
        {3: flat, 5: flat, 6: flat}, {n: [10.0 * n] * 25 for n in (3, 5, 6)})))
    (folder / "compute.md").write_text("### Compute per decision\n\n| N |\n")
    cc.write_verdicts(folder)
    cc.write_verdicts(folder)  # again: one section, replaced
    text = (folder / "compute.md").read_text()
    assert text.startswith("### Compute per decision\n\n| N |\n\n## Verdicts (verdicts.csv)")
    assert text.count("## Verdicts") == 1 and text.count("| **reproduced** |") == 4
    readme = readme_section(tmp_path)
    assert "| compute " in readme and "NMPC's computation time grows" in readme
