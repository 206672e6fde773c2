"""The per-scenario table puts a policy, its baselines and the paper side by side."""

import json

import pytest

from multilift.report.scenarios import main


def _summary(folder, scenario, pos, crashed=0.0, reps=3):
    (folder / scenario).mkdir(parents=True)
    (folder / scenario / "summary.json").write_text(json.dumps({
        "repetitions": reps, "hardware": "CPU: test", "eval/pos_rmse_m": pos,
        "eval/pos_rmse_m_std": 0.01, "eval/att_rmse_deg": 20.0, "eval/att_rmse_deg_std": 1.0,
        "eval/crashed": crashed, "crash_causes": ["termination/ground"] if crashed else []}))


def test_table_rows_carry_policy_baseline_and_paper(tmp_path):
    policy, geo = tmp_path / "policy", tmp_path / "geo"
    _summary(policy, "setpoint", 0.44)
    _summary(policy, "failure", 0.08, crashed=1.0)
    _summary(geo, "setpoint", 0.52, reps=1)
    out = main(["--out", str(tmp_path / "t.md"), "--policy", str(policy),
                "--baseline", f"geometric={geo}"])
    lines = out.read_text().splitlines()
    setpoint = next(line for line in lines if line.startswith("| setpoint"))
    assert "0.44 ± 0.01" in setpoint and "0.52 m / 20.0 deg, crash 0%" in setpoint
    assert "0.52 m / 22.93 deg" in setpoint  # the paper's number
    failure = next(line for line in lines if line.startswith("| failure"))
    assert "100% (ground)" in failure and "not run" in failure
    assert not any(line.startswith("| hover") for line in lines)  # not evaluated: no row
    assert "CPU: test" in lines[0]


def test_bad_baseline_argument_is_refused(tmp_path):
    with pytest.raises(SystemExit, match="NAME=FOLDER"):
        main(["--out", str(tmp_path / "t.md"), "--policy", str(tmp_path), "--baseline", "x"])
