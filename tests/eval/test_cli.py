"""`python -m multilift.eval`: --help, --cfg job, the default output folder, the result line."""

import math
from pathlib import Path

import pytest

from multilift.eval.__main__ import cli_flags, main
from multilift.pipeline.evaluation import default_out, result_line


def test_help_lists_groups_and_keys(capsys):
    assert main(["--help"]) == {}
    out = capsys.readouterr().out
    assert "scenario: failure, failure_commands, figure_eight, heterogeneous" in out
    assert "controller: geometric, nmpc, policy" in out
    assert "eval: clean, gazebo_like, harsh" in out
    assert "repetitions: 10" in out  # the composed config


def test_cfg_job_prints_the_composed_config(capsys):
    assert main(["--cfg", "job", "repetitions=3", "eval=harsh"]) == {}
    out = capsys.readouterr().out
    assert "repetitions: 3" in out and "obs_latency_steps" in out


def test_unknown_flags_are_refused_by_name():
    with pytest.raises(ValueError, match="only `--cfg job`"):
        cli_flags(["--cfg", "hydra"])
    with pytest.raises(ValueError, match="unknown flag '--verbose'"):
        cli_flags(["--verbose"])
    assert cli_flags(["run=x", "-h"]) == ("help", ["run=x"])


def test_default_output_folder_holds_the_preset():
    """Two presets of one scenario no longer overwrite each other."""
    run = Path("runs/a")
    assert default_out(run, "policy", "harsh", "setpoint") == run / "eval/harsh/setpoint"
    assert default_out(run, "policy", "clean", "setpoint") == run / "eval/clean/setpoint"
    assert default_out(None, "geometric", "clean", "hover") == Path("runs/geometric/clean/hover")


def test_result_line_says_never_reached_instead_of_nan():
    summary = {"eval/pos_rmse_m": 0.25, "eval/pos_rmse_m_std": 0.05,
               "eval/time_to_target_s": math.nan, "eval/time_to_target_s_std": math.nan,
               "eval/final_pos_m": math.nan, "eval/final_pos_m_std": math.nan}
    line = result_line("setpoint x2", summary)
    assert line == ("[multilift.eval] setpoint x2: pos_rmse_m=0.250+-0.050, "
                    "final_pos_m=n/a (every repetition crashed), time_to_target_s=never reached")
    assert "nan" not in line
