"""The compact time series reports draw from: per-step error statistics over repetitions.

`timeseries.csv` (beside metrics.csv) holds every STRIDE-th policy step: the time, how many
repetitions are still flying, the mean and std over those of the position and attitude errors,
and the load and reference positions of repetition 0 (for top views). Pure numpy/pandas.
"""

import numpy as np
import pandas as pd

from multilift.eval.metrics import attitude_error_deg, position_error

TIMESERIES_FILE = "timeseries.csv"
STRIDE = 4  # 25 Hz of the 100 Hz policy: smooth enough to plot, a quarter of the size
# column -> (series key suffix, error of load vs goal)
ERRORS = {"pos_err_m": ("pos", position_error), "att_err_deg": ("quat", attitude_error_deg)}
# 7 significant digits: the states are float32 (~7 digits), so more would print only the
# float64 arithmetic of the statistics. A third smaller than full precision.
FLOAT_FORMAT = "%.7g"


def _masked_stats(values: np.ndarray, alive: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mean and std over axis 0 of values [R, T] where alive [R, T]; NaN where none is."""
    n = alive.sum(0)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(alive, values, 0.0).sum(0) / n
        var = np.where(alive, (values - mean) ** 2, 0.0).sum(0) / n
    return mean, np.sqrt(var)


def error_series(series: dict, stride: int = STRIDE) -> pd.DataFrame:
    """Rows every `stride` steps of a scenario's series.

    Args:
      series: `t` [T] (s); `load_pos`, `goal_pos` [R, T, 3]; `load_quat`, `goal_quat`
        [R, T, 4]; `alive` [R, T] (> 0 while the repetition flies).
    Returns:
      columns t_s, repetitions, alive, <error>_mean, <error>_std for pos_err_m and att_err_deg
      (over the repetitions alive at that step), load_<x|y|z>_m and goal_<x|y|z>_m of
      repetition 0.
    """
    alive = np.asarray(series["alive"]) > 0
    table = {"t_s": np.asarray(series["t"], float), "repetitions": np.full(alive.shape[1],
                                                                           alive.shape[0]),
             "alive": alive.sum(0)}
    for name, (kind, error) in ERRORS.items():
        values = error(series[f"load_{kind}"], series[f"goal_{kind}"])
        table[f"{name}_mean"], table[f"{name}_std"] = _masked_stats(values, alive)
    for body in ("load", "goal"):
        for axis, name in enumerate("xyz"):
            table[f"{body}_{name}_m"] = np.asarray(series[f"{body}_pos"])[0, :, axis]
    return pd.DataFrame(table).iloc[::stride].reset_index(drop=True)


def write_error_series(series: dict, path) -> None:
    """`error_series(series)` as the csv at path (timeseries.csv), to FLOAT_FORMAT."""
    error_series(series).to_csv(path, index=False, float_format=FLOAT_FORMAT)
