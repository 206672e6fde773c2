"""Whether a cell's training return still rose at the end of training (docs/metrics.md).

Per seed: the mean logged `episode/return` over the last WINDOW of training (by env steps)
against the mean over the WINDOW before it, as a percentage of the earlier one. The team return
the training curves plot is N times it, so the percentage is the same. Per cell: mean and 95 %
t-interval over its seeds; a cell whose mean rise exceeds RISING_PERCENT is "still rising".

The fall from the peak tests a collapse wherever in training it came: per seed, the mean over
the last WINDOW against the best mean over any WINDOW of training (a window ending at each
logged step, the last one included), in % of that peak, so 0 or below.
"""

import math

import numpy as np
import pandas as pd

from multilift.report.intervals import Interval, t_interval
from multilift.train.logger import ENV_STEPS, EPISODE_RETURN

WINDOW = 0.1  # fraction of a run's env steps in each of the two compared windows
RISING_PERCENT = 2.0  # a cell whose mean rise over the last window exceeds this is still rising
RETURN, STEPS = EPISODE_RETURN, ENV_STEPS  # the trainer's metrics.csv columns
DEFINITION = (f"Return change: the mean training return over the last {100 * WINDOW:.0f} % of "
              f"training (env steps) against the {100 * WINDOW:.0f} % before, in % of the "
              f"latter (mean ± 95 % t-interval over seeds, n seeds); **still rising** above "
              f"+{RISING_PERCENT:g} %.")


def window_means(steps, values) -> tuple[float, float]:
    """(mean over the window before, mean over the last window) of values [I] logged at env
    steps [I]: steps in (1 - 2 WINDOW, 1 - WINDOW] and (1 - WINDOW, 1] of the last logged
    step. Blank values (no episode ended in that iteration) are left out; NaN for an empty
    window."""
    steps, values = np.asarray(steps, float), np.asarray(values, float)
    keep = ~np.isnan(values)
    steps, values = steps[keep], values[keep]
    if steps.size == 0:
        return math.nan, math.nan
    total = steps.max()
    late = steps > (1 - WINDOW) * total
    early = (steps > (1 - 2 * WINDOW) * total) & ~late
    return _mean(values, early), _mean(values, late)


def peak_mean(steps, values) -> float:
    """The largest mean of values [I] logged at env steps [I] over a window of WINDOW of the
    last logged step, one window (s - WINDOW * last, s] ending at each step s with a value at
    or after WINDOW * last (full windows only; the last window is one of them). Blank values
    are left out and end no window; NaN when none is left."""
    steps, values = np.asarray(steps, float), np.asarray(values, float)
    keep = ~np.isnan(values)
    steps, values = steps[keep], values[keep]
    if steps.size == 0:
        return math.nan
    width = WINDOW * steps.max()
    ends = steps[steps >= width]
    return max(_mean(values, (steps > end - width) & (steps <= end)) for end in ends)


def _mean(values: np.ndarray, mask: np.ndarray) -> float:
    return float(values[mask].mean()) if mask.any() else math.nan


def change_percent(early: float, late: float) -> float:
    """100 (late - early) / |early|; NaN where early is 0 or missing."""
    if math.isnan(early) or math.isnan(late) or early == 0:
        return math.nan
    return 100 * (late - early) / abs(early)


def seed_changes(curves: pd.DataFrame, column: str = RETURN) -> pd.DataFrame:
    """One row per (cell, seed) of learning curves (`results.learning_curves`): the column's
    means over the two windows (`early`, `late`) and `change_percent`; its `peak` window mean
    and `fall_percent`, the late mean against the peak (`peak_mean`)."""
    rows = []
    if not curves.empty and column in curves:
        for (cell, seed), run in curves.groupby(["cell", "seed"], sort=True):
            early, late = window_means(run[STEPS], run[column])
            peak = peak_mean(run[STEPS], run[column])
            rows.append({"cell": cell, "seed": seed, "early": early, "late": late,
                         "change_percent": change_percent(early, late), "peak": peak,
                         "fall_percent": change_percent(peak, late)})
    return pd.DataFrame(rows, columns=["cell", "seed", "early", "late", "change_percent",
                                       "peak", "fall_percent"])


def cell_change(changes: pd.DataFrame, cell: str, column: str = "change_percent") -> Interval:
    """Mean and 95 % t-interval over the cell's seeds of change_percent (or fall_percent) of
    `seed_changes`."""
    return t_interval(changes.loc[changes["cell"] == cell, column])


def still_rising(change: Interval) -> bool:
    """Whether the mean rise over the last window exceeds RISING_PERCENT."""
    return not math.isnan(change.estimate) and change.estimate > RISING_PERCENT


def change_text(change: Interval) -> str:
    """`+6.7 ± 3.6 % (n = 2), still rising`: mean ± the 95 % half-width over seeds."""
    if math.isnan(change.estimate):
        return "—"
    text = f"{change.estimate:+.1f}"
    if change.bounded:
        text += f" ± {(change.high - change.low) / 2:.1f}"
    return f"{text} % (n = {change.count})" + (", **still rising**" if still_rising(change) else "")
