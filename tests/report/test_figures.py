"""The test-time reward bars (multilift.report.figures.seed_bars): seeds, not repetitions."""

import math

import pandas as pd
import pytest

from multilift.eval import metrics as m
from multilift.report.figures import seed_bars


def test_bars_are_over_seed_means_with_a_t_interval():
    runs = pd.DataFrame({"cell": ["1"] * 5 + ["2"] * 2, "seed": [0, 0, 1, 2, 2, 0, 0],
                         m.RETURN: [80.0, 82.0, 84.0, 78.0, 78.0, 70.0, 72.0]})
    bars = seed_bars(runs, m.RETURN, ["3", "1", "2"]).set_index("cell")
    assert list(bars.index) == ["1", "2"]  # the order given, cells without data left out
    # seed means 81, 84, 78: mean 81, std 3; t(0.975, 2) = 4.303 -> ±7.453
    one = bars.loc["1"]
    assert one["seeds"] == [81.0, 84.0, 78.0] and one["n"] == 3
    assert (one["mean"], one["low"], one["high"]) == pytest.approx((81.0, 73.547, 88.453),
                                                                   abs=1e-3)
    two = bars.loc["2"]  # one seed: its mean, no interval
    assert two["mean"] == 71.0 and two["n"] == 1 and math.isnan(two["low"])
