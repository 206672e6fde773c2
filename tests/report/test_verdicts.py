"""Verdict rows: each rule, the numbers of a synthetic sweep, the committed README and tables."""

import dataclasses
import json
import shutil
from pathlib import Path

import pandas as pd
import pytest

from multilift.markdown import unpadded
from multilift.report import verdicts
from multilift.report.__main__ import main as report_main
from multilift.report.claims import CLAIMS, FAILS_TO_FLY, FAILS_TO_TRACK, Claim
from multilift.report.compute_claims import COMPUTE_CLAIMS
from multilift.report.compute_claims import verdict_frame as compute_verdicts
from multilift.report.intervals import Interval
from multilift.report.verdicts import CONTRADICTED, INCONCLUSIVE, REPRODUCED, Evidence, decide
from tests.report.synthetic import make_cell, run

REPORTS = Path(__file__).resolve().parents[2] / "reports"
T_975_2 = 4.302653  # Student t, 0.975 quantile, 2 dof
LESS = Claim("critic", "q", "s", "training", "reward/pos", "local", "centralized", "less", "p")
GREATER = Claim("critic", "q", "s", "training", "reward/pos", "local", "centralized", "greater",
                "p")
EQUAL = Claim("critic", "q", "s", "training", "reward/pos", "local", "centralized", "equal", "p",
              margin_percent=10.0)
FALL = Claim("critic", "q", "s", "fall", "reward/pos", "local", "centralized", "less", "p")
FAILS = Claim("action_space", "q", "s", "eval", "eval/crashed", "ctbr", "accbr", "greater", "p",
              "setpoint", size=FAILS_TO_FLY)
TRACKS = Claim("action_space", "q", "s", "eval", "eval/att_rmse_deg", "acc", "accbr", "greater",
               "p", "setpoint", size_percent=FAILS_TO_TRACK)
SEEDS = {"local": 3, "centralized": 3}


def _evidence(low, high, seeds=SEEDS, **flags) -> Evidence:
    return Evidence(Interval((low + high) / 2, low, high), seeds, **flags)


@pytest.mark.parametrize("claim, low, high, verdict", [
    (LESS, -2.0, -1.0, REPRODUCED), (LESS, 1.0, 2.0, CONTRADICTED), (LESS, -1.0, 1.0, None),
    (GREATER, 1.0, 2.0, REPRODUCED), (GREATER, -2.0, -1.0, CONTRADICTED),
    (GREATER, -1.0, 0.5, None)])
def test_the_interval_decides_a_directional_claim(claim, low, high, verdict):
    found, reasons = decide(claim, _evidence(low, high))
    if verdict is None:
        assert (found, reasons) == (INCONCLUSIVE, ["interval: contains 0"])
    else:
        assert (found, reasons) == (verdict, [])


@pytest.mark.parametrize("low, high, verdict, reasons", [
    (0.6, 1.0, REPRODUCED, []),  # crashes in most flights where the other flies
    (0.0, 0.0, CONTRADICTED, []),  # flies as well as the other: not "not able to take off"
    (0.1, 0.4, CONTRADICTED, []),  # crashes more often, but in fewer than half the flights
    (0.2, 0.8, INCONCLUSIVE, ["interval: contains the claimed size"])])
def test_a_claim_that_a_cell_fails_to_fly_reads_the_interval_against_its_size(low, high,
                                                                              verdict, reasons):
    assert FAILS_TO_FLY == 0.5
    assert decide(FAILS, _evidence(low, high)) == (verdict, reasons)
    assert verdicts.claimed_text(FAILS, float("nan")) == "> +50"
    less = dataclasses.replace(FAILS, direction="less")  # the mirror image
    assert decide(less, _evidence(-high, -low)) == (verdict, reasons)
    assert verdicts.claimed_text(less, float("nan")) == "< -50"
    assert verdicts.claimed_text(GREATER, float("nan")) == "> 0"


@pytest.mark.parametrize("low, high, verdict, reasons", [
    (10.0, 20.0, REPRODUCED, []),  # over half again ACCBR's attitude RMSE
    (-2.0, 3.0, CONTRADICTED, []),  # tracks about as well: not "fails to track"
    (1.0, 4.0, CONTRADICTED, []),  # a little worse, far from failing
    (5.0, 12.0, INCONCLUSIVE, ["interval: contains the claimed size"])])
def test_a_claim_that_a_cell_fails_to_track_reads_the_interval_against_a_share_of_b(
        low, high, verdict, reasons):
    assert FAILS_TO_TRACK == 50.0
    size = 8.75  # 50 % of ACCBR's 17.5 deg
    assert decide(TRACKS, _evidence(low, high, size=size)) == (verdict, reasons)
    assert verdicts.claimed_text(TRACKS, float("nan"), size) == "> +8.75 (50 % of accbr)"
    assert verdicts.claimed_text(TRACKS, float("nan")) == "> +50 % of accbr"
    less = dataclasses.replace(TRACKS, direction="less")  # the mirror image
    assert decide(less, _evidence(-high, -low, size=size)) == (verdict, reasons)
    assert verdicts.claimed_text(less, float("nan"), size) == "< -8.75 (50 % of accbr)"
    # Without b's mean there is no size to read against.
    assert verdicts.claim_reading(TRACKS, _evidence(10.0, 20.0)) == "no interval"


def test_the_paper_s_failures_are_claims_with_a_size():
    sized = {(c.ablation, c.a, c.b) for c in CLAIMS if c.size}
    assert sized == {("action_space", "ctbr", "accbr"), ("observation", "full", "partial")}
    assert {c.metric for c in CLAIMS if c.size} == {"eval/crashed"}
    shared = {(c.ablation, c.a, c.metric) for c in CLAIMS if c.size_percent}
    assert shared == {("action_space", "acc", "eval/att_rmse_deg"),
                      ("critic", "local", "reward/pos"), ("critic", "local", "reward/ori")}
    assert {c.size_percent for c in CLAIMS if c.size_percent} == {FAILS_TO_TRACK}


@pytest.mark.parametrize("low, high, verdict, reasons", [
    (-0.5, 0.5, REPRODUCED, []), (1.5, 2.0, CONTRADICTED, []), (-2.0, -1.5, CONTRADICTED, []),
    (0.5, 1.5, INCONCLUSIVE, ["interval: overlaps the margin"])])
def test_a_claim_of_no_difference_reads_the_interval_against_its_margin(low, high, verdict,
                                                                        reasons):
    assert decide(EQUAL, _evidence(low, high, margin=1.0)) == (verdict, reasons)


def test_too_few_seeds_old_definitions_and_rising_cells_are_inconclusive():
    assert decide(LESS, _evidence(-2, -1, {"local": 3, "centralized": 2})) == (
        INCONCLUSIVE, ["2 seeds"])
    assert decide(LESS, _evidence(-2, -1, {"local": 1, "centralized": 3})) == (
        INCONCLUSIVE, ["1 seed"])
    assert decide(LESS, _evidence(-2, -1, old=("local",))) == (INCONCLUSIVE, ["old definitions"])
    assert decide(LESS, _evidence(-2, -1, rising=("centralized",))) == (
        INCONCLUSIVE, ["still rising: centralized"])
    # A claim about the curve's shape is not undone by a rise at its end.
    assert decide(FALL, _evidence(-8.0, -2.0, rising=("local",))) == (REPRODUCED, [])
    empty = Evidence(Interval(float("nan")), {"local": 0, "centralized": 3},
                     missing={"local": "no survivors"})
    assert decide(LESS, empty) == (INCONCLUSIVE, ["no survivors: local"])


def test_each_reason_of_an_inconclusive_verdict_has_one_kind():
    """`holds` names the kinds of decide's (and compute_claims') reasons in their order, each
    once; a label list after `still rising:` is not read as reasons of its own."""
    assert verdicts.holds([]) == ""
    assert verdicts.holds(["2 seeds", "interval: contains 0"]) == "samples; interval"
    assert verdicts.holds(["still rising: local, centralized",
                           "interval: contains the claimed size"]) == "rising; interval"
    assert verdicts.holds(["no survivors: local", "not evaluated on setpoint: 4 MAVs"]) == \
        "results"
    assert verdicts.holds(["old definitions", "budgets differ (local 1; centralized 2)",
                           "5 control steps"]) == "old; budgets; samples"
    assert verdicts.holds(["not timed: 6 MAVs"]) == "results"


def test_the_count_line_says_what_holds_the_inconclusive_rows():
    assert verdicts.held_text(["", "", ""]) == ""
    text = verdicts.held_text(["rising; interval", "", "interval", "samples"])
    assert text == (" What holds the 3 inconclusive rows (a row can name several): fewer than 3"
                    " seeds with data, or too few timings (1), a cell still rising (1), an"
                    " interval that does not decide (2).")


def test_a_claim_names_its_allowed_values():
    with pytest.raises(ValueError, match="direction='lower': allowed less, greater, equal"):
        Claim("critic", "q", "s", "training", "reward/pos", "local", "centralized", "lower", "p")
    with pytest.raises(ValueError, match="an eval claim needs a scenario"):
        Claim("critic", "q", "s", "eval", "reward/pos", "local", "centralized", "less", "p")
    with pytest.raises(ValueError, match="needs a margin"):
        Claim("critic", "q", "s", "training", "reward/pos", "local", "centralized", "equal", "p")
    with pytest.raises(ValueError, match="size=-0.5: a 'less' or 'greater' claim may state"):
        dataclasses.replace(FAILS, size=-0.5)
    with pytest.raises(ValueError, match="an 'equal' claim none"):
        dataclasses.replace(EQUAL, size=0.5)
    with pytest.raises(ValueError, match="size_percent=-5.0: a 'less' or 'greater' claim"):
        dataclasses.replace(TRACKS, size_percent=-5.0)
    with pytest.raises(ValueError, match="size_percent=5.0: a 'less' or 'greater' claim may "
                                         "state a size >= 0, an 'equal' claim none"):
        dataclasses.replace(EQUAL, size_percent=5.0)
    with pytest.raises(ValueError, match="size=0.5, size_percent=50.0: state one of them"):
        dataclasses.replace(TRACKS, size=0.5)


def _action_space_sweep(root: Path) -> None:
    """accbr and vel (3 seeds, converged), ctbr crashing, acc under the old definitions."""
    flat = [1.0] * 16 + [10.0] * 4  # no rise over the last 20 %
    for seed in range(3):
        accbr = 0.6 + 0.1 * seed  # seed means 0.6, 0.7, 0.8
        make_cell(root, "action_space", "accbr", seed,
                  {"setpoint": [run(accbr - 0.1, 30), run(accbr + 0.1, 30)]}, returns=flat)
        vel = (0.3, 0.5, 0.4)[seed]  # vel - accbr = -0.3, -0.2, -0.4
        make_cell(root, "action_space", "vel", seed,  # a crash's RMSE is not the survivors'
                  {"setpoint": [run(vel, 20), run(9.9, 99, crashed=1.0)]}, returns=flat)
        make_cell(root, "action_space", "ctbr", seed,  # 30 crashes in 30, against 0 in 6:
                  {"setpoint": [run(1.0, 90, crashed=1.0)] * 10}, returns=flat)  # > 50 pp
        make_cell(root, "action_space", "acc", seed, {"setpoint": [run(0.5, 80)] * 2},
                  returns=flat, task_revision=1)


def test_verdict_rows_of_a_sweep_in_the_table_csv_and_readme(tmp_path):
    _action_space_sweep(tmp_path / "sweep")
    out = tmp_path / "reports"
    report_main([str(tmp_path / "sweep"), "--out", str(out)])
    rows = pd.read_csv(out / "action_space" / verdicts.VERDICTS_FILE)
    assert len(rows) == sum(c.ablation == "action_space" for c in CLAIMS)
    pos = rows[rows["quantity"] == "setpoint: pos RMSE (m)"].iloc[0]
    # Paired over seeds 0-2: d = (-0.3, -0.2, -0.4), mean -0.3, s = 0.1, s / sqrt(3).
    half = T_975_2 * 0.1 / 3 ** 0.5
    assert (pos["effect"], pos["low"], pos["high"]) == pytest.approx((-0.3, -0.3 - half,
                                                                      -0.3 + half))
    assert (pos["n"], pos["method"], pos["verdict"]) == ("3 seed pairs", "paired t", REPRODUCED)
    assert pos["effect_text"] == "-0.30 [-0.55, -0.05]"
    assert pos["note"] == "survivors only; crash rate vel 50 %, accbr 0 %"
    crash = rows[rows["contrast"] == "ctbr - accbr"].iloc[0]
    assert (crash["effect"], crash["verdict"]) == (1.0, REPRODUCED)  # +100 pp in every seed
    # Every seed agrees, so the paired t has no width: the bound is Newcombe's for 30/30 -
    # 0/6, 1 - hypot(1 - 0.8865, 0.3903 - 0) = 0.594 (the Wilson bounds of 30/30 and 0/6).
    assert (crash["low"], crash["high"]) == pytest.approx((0.5935, 1.0), abs=5e-4)
    assert crash["method"] == "paired t, widened to Newcombe score, repetitions pooled"
    acc = rows[rows["contrast"] == "acc - accbr"].iloc[0]
    assert (acc["verdict"], acc["reasons"]) == (INCONCLUSIVE, "old definitions")
    # Its size is half ACCBR's attitude RMSE (30 deg in every seed): +50 deg lies beyond it.
    assert (acc["claimed"], acc["reading"]) == ("> +15 (50 % of accbr)", "as claimed")
    table = pd.read_csv(out / "action_space" / "table.csv").set_index("cell")
    assert table.loc["accbr", "train/return_change_pct"] == 0.0
    assert table.loc["accbr", "train/return_change_pct_n"] == 3
    assert not table.loc["accbr", "train/still_rising"]
    text = unpadded((out / "action_space" / "table.md").read_text())
    assert "| accbr | 3/3 | 20,000 | +0.0 ± 0.0 % (n = 3) |" in text
    assert "## Verdicts (verdicts.csv)" in text
    assert "| -0.30 [-0.55, -0.05] | < 0 | 3 seed pairs (paired t) | as claimed | " \
           "**reproduced** |" in text
    readme = out / "README.md"
    readme.write_text(f"# Reports\n\n{verdicts.BEGIN}\nstale\n{verdicts.END}\n\nrest\n")
    verdicts.write_readme(readme)
    written = unpadded(readme.read_text())
    assert "stale" not in written and written.endswith(f"{verdicts.END}\n\nrest\n")
    assert "| action_space | ACC fails to track the load orientation accurately | acc - accbr, " \
           "setpoint: att RMSE (deg) |" in written
    assert "| -0.30 [-0.55, -0.05] | < 0 | 3 seed pairs | **reproduced** |" in written
    assert "| observation | not reported |" in written
    assert f"{len(CLAIMS) - len(rows)} claims" not in written  # counts only reported ones
    assert f"{len(rows)} claims: 3 reproduced" in written


def test_cells_trained_for_different_env_steps_are_not_compared(tmp_path):
    """A vel seed trained longer (30,000 env steps against 20,000, as a retrain at a larger
    budget copied in beside the old seeds): the table says its cell is mixed and every claim
    on vel is inconclusive, naming each cell's budgets; the others still decide."""
    _action_space_sweep(tmp_path / "sweep")
    longer = tmp_path / "sweep" / "action_space=vel,seed=2"
    shutil.rmtree(longer)
    make_cell(tmp_path / "sweep", "action_space", "vel", 2,
              {"setpoint": [run(0.4, 20), run(9.9, 99, crashed=1.0)]}, returns=[1.0] * 30)
    out = tmp_path / "reports"
    report_main([str(tmp_path / "sweep"), "--out", str(out)])
    rows = pd.read_csv(out / "action_space" / verdicts.VERDICTS_FILE, keep_default_na=False)
    for _, row in rows[rows["contrast"] == "vel - accbr"].iterrows():
        assert row["verdict"] == INCONCLUSIVE
        assert "budgets differ (vel 20,000 / 30,000; accbr 20,000)" in row["reasons"]
    crash = rows[rows["contrast"] == "ctbr - accbr"].iloc[0]
    assert (crash["verdict"], crash["reasons"]) == (REPRODUCED, "")
    text = unpadded((out / "action_space" / "table.md").read_text())
    assert "| vel | 3/3 | **mixed**: 20,000 / 30,000 |" in text
    assert "| accbr | 3/3 | 20,000 |" in text
    table = pd.read_csv(out / "action_space" / "table.csv").set_index("cell")
    assert (table.loc["vel", "env_steps_min"], table.loc["vel", "env_steps"]) == (20000, 30000)


def test_a_collapse_is_the_fall_from_the_peak_against_the_control(tmp_path):
    """The local critic's return peaks mid-training and falls; the centralized one's does not.
    Its last 10 % against the 10 % before is flat, so only the fall from the peak sees it."""
    falls = {}
    for seed in range(3):
        peak = 20.0 + 5 * seed  # 20, 25, 30 over (5000, 7000]
        local = [1.0] * 5 + [peak, peak] + [2.0] * 13  # last window 2: -90, -92, -93.3 %
        make_cell(tmp_path / "sweep", "critic", "local", seed, returns=local)
        falls[seed] = 100 * (2.0 - peak) / peak
        make_cell(tmp_path / "sweep", "critic", "centralized", seed,
                  returns=[float(i) for i in range(20)])  # rising: falls 0 %
    out = tmp_path / "reports"
    report_main([str(tmp_path / "sweep"), "--out", str(out)])
    rows = pd.read_csv(out / "critic" / verdicts.VERDICTS_FILE).set_index("claim")
    row = rows.loc["and even collapses at the end"]
    d = list(falls.values())
    half = T_975_2 * pd.Series(d).std() / 3 ** 0.5
    assert (row["effect"], row["low"], row["high"]) == pytest.approx(
        (sum(d) / 3, sum(d) / 3 - half, sum(d) / 3 + half))
    assert (row["contrast"], row["n"], row["verdict"]) == ("local - centralized", "3 seed pairs",
                                                          REPRODUCED)
    assert row["quantity"] == ("training return (team): fall from the best 10 % window to "
                               "the last (% of the peak)")
    table = pd.read_csv(out / "critic" / "table.csv").set_index("cell")
    assert table.loc["local", "train/fall_from_peak_pct"] == pytest.approx(sum(d) / 3)
    assert table.loc["centralized", "train/fall_from_peak_pct"] == 0.0
    assert table.loc["local", "train/fall_from_peak_pct_n"] == 3
    # The centralized cell still rises, which leaves the other critic claims open.
    converge = rows.loc["the setup with the local critic fails to converge to the same "
                        "performance as with the centralized critic"]
    assert (converge["verdict"], converge["reasons"]) == (INCONCLUSIVE,
                                                          "still rising: centralized")


def test_a_readme_without_the_markers_is_refused(tmp_path):
    (tmp_path / "README.md").write_text("# Reports\n")
    with pytest.raises(SystemExit, match="no verdict section"):
        verdicts.write_readme(tmp_path / "README.md")


def test_committed_readme_and_tables_agree():
    """reports/README.md's Verdicts section is what the committed verdicts.csv files give,
    and every claim has its row there: rerun `make report` when this fails."""
    text = (REPORTS / "README.md").read_text()
    section = text[text.index(verdicts.BEGIN):text.index(verdicts.END) + len(verdicts.END)]
    assert section == verdicts.readme_section(REPORTS)
    for name in dict.fromkeys(c.ablation for c in CLAIMS):
        rows = pd.read_csv(REPORTS / name / verdicts.VERDICTS_FILE)
        claims = [c for c in CLAIMS if c.ablation == name]
        assert list(rows["claim"]) == [c.quote for c in claims], name
        assert list(rows["section"]) == [c.section for c in claims], name
        assert list(rows["contrast"]) == [c.contrast for c in claims], name
        assert list(rows["quantity"]) == [verdicts.quantity(c) for c in claims], name
        table = unpadded((REPORTS / name / "table.md").read_text())
        assert all(f"| {t} |" in table for t in rows["effect_text"]), name
    rows = pd.read_csv(REPORTS / verdicts.COMPUTE_FOLDER / verdicts.VERDICTS_FILE)
    assert list(rows["claim"]) == [c.quote for c in COMPUTE_CLAIMS]
    assert list(rows["contrast"]) == [c.contrast for c in COMPUTE_CLAIMS]
    fresh = compute_verdicts(json.loads((REPORTS / "compute" / "compute.json").read_text()))
    for column in ("effect_text", "verdict", "reasons"):
        assert list(rows[column].fillna("")) == list(fresh[column]), column
