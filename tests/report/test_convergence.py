"""The convergence numbers (return change over the last 20 % of training, fall from the peak)
on synthetic cells."""

import math

import pandas as pd
import pytest

from multilift.pipeline.layout import find_cells
from multilift.report import convergence, results
from multilift.report.ablation import REPORTS
from tests.report.synthetic import make_cell

T_975_1 = 12.706205  # Student t, 0.975 quantile, 1 dof


def _returns(last_four: list[float]) -> list[float]:
    """20 logged iterations at 1000, 2000, ... 20000 env steps ending in last_four: the last
    window (> 18000) holds the last two, the one before (16000, 18000] the two before."""
    return [1.0] * 16 + last_four


def test_window_means_split_by_env_steps_and_skip_blank_rows():
    steps = [1000 * (i + 1) for i in range(20)]
    early, late = convergence.window_means(steps, _returns([10.0, 10.0, 12.0, 14.0]))
    assert (early, late) == (10.0, 13.0)
    early, late = convergence.window_means(steps, _returns([10.0, math.nan, math.nan, 14.0]))
    assert (early, late) == (10.0, 14.0)  # no episode ended: not a zero return
    assert convergence.change_percent(10.0, 13.0) == pytest.approx(30.0)
    assert convergence.change_percent(-10.0, -9.0) == pytest.approx(10.0)  # a rise, negative
    assert math.isnan(convergence.change_percent(0.0, 1.0))


def test_the_fall_from_the_peak_window_to_the_last_window():
    steps = [1000 * (i + 1) for i in range(20)]  # windows of 2000 env steps: two rows each
    collapse = [1.0] * 5 + [20.0, 30.0] + [1.0] * 11 + [5.0, 7.0]
    # Best window (5000, 7000] = 25; last (18000, 20000] = 6: 100 (6 - 25) / 25 = -76 %.
    assert convergence.peak_mean(steps, collapse) == 25.0
    rising = list(range(20))  # the last window is the best
    assert convergence.peak_mean(steps, rising) == 18.5
    # Full windows only: the first ends at 2000 (50 alone at 1000 is no window).
    assert convergence.peak_mean(steps, [50.0] + [1.0] * 19) == 25.5
    # A blank row is no value and ends no window: (4000, 6000] holds 1 and 40, (6000, 8000]
    # the 1 at 8000 alone.
    assert convergence.peak_mean(steps, [1.0] * 5 + [40.0, math.nan] + [1.0] * 13) == 20.5
    assert math.isnan(convergence.peak_mean(steps, [math.nan] * 20))
    curves = pd.DataFrame({"cell": "local", "seed": 0, convergence.STEPS: steps,
                           convergence.RETURN: collapse})
    row = convergence.seed_changes(curves).iloc[0]
    assert (row["peak"], row["late"], row["fall_percent"]) == pytest.approx((25.0, 6.0, -76.0))


def test_cell_change_over_seeds_and_the_still_rising_flag(tmp_path):
    make_cell(tmp_path, "critic", "local", 0, returns=_returns([10.0, 10.0, 12.0, 14.0]))
    make_cell(tmp_path, "critic", "local", 1, returns=_returns([10.0, 10.0, 10.0, 11.0]))
    make_cell(tmp_path, "critic", "centralized", 0, returns=_returns([10.0, 10.0, 10.0, 10.1]))
    curves = results.learning_curves(results.cell_rows(find_cells(tmp_path)))
    changes = convergence.seed_changes(curves)
    assert changes.set_index(["cell", "seed"])["change_percent"].to_dict() == pytest.approx(
        {("centralized", 0): 0.5, ("local", 0): 30.0, ("local", 1): 5.0})
    # Seeds +30 % and +5 %: mean 17.5, s = 17.678, s / sqrt(2) = 12.5, t(0.975, 1).
    local = convergence.cell_change(changes, "local")
    half = T_975_1 * 12.5
    assert (local.estimate, local.low, local.high) == pytest.approx(
        (17.5, 17.5 - half, 17.5 + half), abs=1e-4)
    assert convergence.still_rising(local)
    assert convergence.change_text(local) == "+17.5 ± 158.8 % (n = 2), **still rising**"
    flat = convergence.cell_change(changes, "centralized")
    assert not convergence.still_rising(flat)  # +0.5 %: under the 2 % threshold
    assert convergence.change_text(flat) == "+0.5 % (n = 1)"
    assert convergence.change_text(convergence.cell_change(changes, "absent")) == "—"
    assert convergence.seed_changes(pd.DataFrame()).empty


def test_every_ablation_draws_its_training_curves():
    """The figure whose seed band shows the spread that the return change summarises."""
    assert all("training_curves" in spec.figures for spec in REPORTS.values())
