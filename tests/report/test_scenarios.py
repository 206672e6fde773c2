"""The per-scenario table puts a policy, its baselines and the paper side by side."""

import json

import pandas as pd
import pytest

from multilift.eval import metrics as m
from multilift.markdown import unpadded
from multilift.report.scenarios import main


def _evaluation(folder, scenario, runs, terminations="physical"):
    """`folder/<scenario>/` as multilift.eval writes it, for per-repetition rows
    (pos RMSE, crash time or None)."""
    (folder / scenario).mkdir(parents=True)
    rows = [{m.POS_RMSE: float("nan") if t is not None else pos, m.ATT_RMSE: 20.0,
             m.CRASHED: float(t is not None), m.CRASH_TIME: float("nan") if t is None else t,
             "crash_cause": "mav_collision" if t is not None else ""} for pos, t in runs]
    pd.DataFrame(rows).to_csv(folder / scenario / "metrics.csv", index=False)
    numeric = [{k: v for k, v in r.items() if isinstance(v, float)} for r in rows]
    (folder / scenario / "summary.json").write_text(json.dumps({
        "repetitions": len(runs), "hardware": "CPU: test", **m.aggregate(numeric),
        "perturbations": {"terminations": terminations},
        "crash_causes": sorted({r["crash_cause"] for r in rows if r["crash_cause"]})}))


def _line(lines, scenario):
    return next(line for line in lines if line.startswith(f"| {scenario} "))


def test_table_rows_carry_policy_baseline_and_paper(tmp_path):
    policy, geo = tmp_path / "policy", tmp_path / "geo"
    _evaluation(policy, "setpoint", [(0.43, None), (0.45, None)])
    _evaluation(policy, "failure", [(0.1, 5.3), (0.2, 5.5)])
    _evaluation(policy, "failure_commands", [(0.6, None), (0.1, 8.0)])
    _evaluation(geo, "setpoint", [(0.52, None)])
    out = main(["--out", str(tmp_path / "t.md"), "--policy", str(policy),
                "--baseline", f"geometric={geo}"])
    lines = unpadded(out.read_text()).splitlines()
    setpoint = _line(lines, "setpoint")
    assert "0.44 ± 0.01 m / 20.0 ± 0.0 deg" in setpoint and "| 0.52 m / 20.0 deg |" in setpoint
    assert "0.52 m / 22.93 deg" in setpoint  # the paper's number
    failure = _line(lines, "failure")
    # No survivor: no RMSE at all, the crash time instead (its partial-window RMSE is not shown).
    assert failure.split("|")[2].strip() == "crashed at t = 5.4 ± 0.1 s"
    assert "100% (mav_collision)" in failure and "not run" in failure
    commanded = _line(lines, "failure_commands")
    assert "0.60 m / 20.0 deg (1 survivors; 1 crashed at t = 8.0 s)" in commanded
    assert "0.67 m / 50.31 deg" in commanded  # the paper's partial-observation number
    assert not any(line.startswith("| hover") for line in lines)  # not evaluated: no row
    assert "CPU: test" in lines[0] and "(eval.terminations): physical" in lines[0]


def test_older_rows_with_an_alive_window_rmse_are_not_pooled(tmp_path):
    """Rows written before the rule (a crashed repetition with an RMSE, no crash time)."""
    policy = tmp_path / "policy"
    (policy / "failure").mkdir(parents=True)
    pd.DataFrame([{m.POS_RMSE: 0.03, m.ATT_RMSE: 8.7, m.CRASHED: 1.0}]).to_csv(
        policy / "failure" / "metrics.csv", index=False)
    (policy / "failure" / "summary.json").write_text(json.dumps(
        {"repetitions": 1, "eval/crashed": 1.0, "crash_causes": ["termination/load_cable_angle"]}))
    lines = main(["--out", str(tmp_path / "t.md"), "--policy", str(policy)]).read_text()
    failure = _line(lines.splitlines(), "failure")
    assert "crashed (time not recorded)" in failure and "0.03" not in failure
    assert "(eval.terminations): training" in lines
    assert "Baselines: none." in lines  # none given: none shown beside it


def test_bad_baseline_argument_is_refused(tmp_path):
    with pytest.raises(SystemExit, match="NAME=FOLDER"):
        main(["--out", str(tmp_path / "t.md"), "--policy", str(tmp_path), "--baseline", "x"])


def test_seeds_column_gives_the_spread_over_the_sets_seeds(tmp_path):
    """Per seed its survivors' mean RMSE; over seeds their mean and t-interval (hand-computed:
    0.40, 0.50, 0.60 -> 0.50 +- t(0.975, 2) 0.1 / sqrt(3) = 0.50 +- 0.248); the crash rate over
    every repetition; a seed without survivors counts in the crash rate only."""
    seeds = [tmp_path / f"seed={s}" for s in range(3)]
    for folder, pos in zip(seeds, (0.40, 0.50, 0.60), strict=True):
        _evaluation(folder, "setpoint", [(pos - 0.01, None), (pos + 0.01, None)])
    _evaluation(seeds[0], "failure", [(0.3, None), (0.1, 6.0)])
    _evaluation(seeds[1], "failure", [(0.5, None), (0.5, None)])
    _evaluation(seeds[2], "failure", [(0.1, 7.0), (0.1, 7.5)])
    _evaluation(seeds[0], "hover", [(0.02, None)])
    out = main(["--out", str(tmp_path / "t.md"), "--policy", str(seeds[0]),
                "--seeds", *map(str, seeds)])
    lines = unpadded(out.read_text()).splitlines()
    assert "Seeds of the set (3)" in out.read_text()
    setpoint = _line(lines, "setpoint")
    assert ("0.50 [0.25, 0.75] m / 20.0 [20.0, 20.0] deg (3 seeds with survivors of 3; "
            "crash rate 0% of 6)") in setpoint
    failure = _line(lines, "failure")  # seed 2 has no survivor: 2 seeds' means, 3 of 6 crashed
    assert "0.40 [-0.87, 1.67] m" in failure
    assert "(2 seeds with survivors of 3; crash rate 50% of 6)" in failure
    assert "not run by every seed (1 of 3)" in _line(lines, "hover")
    with pytest.raises(SystemExit):
        main(["--out", str(tmp_path / "u.md"), "--policy", str(seeds[0]),
              "--seeds", str(tmp_path / "nowhere")])
