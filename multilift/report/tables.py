"""Statistics over runs and seeds, and the text of their table cells (pandas only; the tables
themselves are written by multilift.markdown)."""

import math

import pandas as pd

from multilift.eval import metrics as m


def pooled(frame: pd.DataFrame, columns, by: str = "cell") -> pd.DataFrame:
    """Per group: mean, std (ddof 0) and count of each column over its rows, NaN left out.

    Columns of the result: `<col>`, `<col>_std`, `<col>_n`.
    """
    present = [c for c in columns if c in frame]
    if frame.empty or not present:
        return pd.DataFrame()
    groups = frame.groupby(by)
    out = {}
    for col in present:
        out[col] = groups[col].mean()
        out[f"{col}_std"] = groups[col].std(ddof=0)
        out[f"{col}_n"] = groups[col].count()
    return pd.DataFrame(out)


def value(stats: pd.DataFrame, cell: str, col: str) -> tuple[float, float, int]:
    """(mean, std, n) of one column of `pooled` output for one cell; (NaN, NaN, 0) if absent."""
    if cell not in stats.index or col not in stats:
        return math.nan, math.nan, 0
    row = stats.loc[cell]
    return float(row[col]), float(row[f"{col}_std"]), int(row[f"{col}_n"])


def fmt(mean: float, std: float, n: int, digits: int = 2, scale: float = 1.0) -> str:
    """`mean ± std` (std only from two values up), `—` when there is no value."""
    if n == 0 or math.isnan(mean):
        return "—"
    text = f"{mean * scale:.{digits}f}"
    return f"{text} ± {std * scale:.{digits}f}" if n > 1 else text


def survivors_only(runs: pd.DataFrame) -> pd.DataFrame:
    """Per-repetition rows with the RMSEs of crashed repetitions blanked (NaN): an RMSE is over
    the whole scenario, so only survivors have one (rows written before that rule carried an
    alive-window RMSE for a crash, which must not be pooled either)."""
    if runs.empty or m.CRASHED not in runs:
        return runs
    crashed = runs[m.CRASHED].fillna(0) > 0
    return runs.assign(**{c: runs[c].where(~crashed) for c in (m.POS_RMSE, m.ATT_RMSE)
                          if c in runs})


def crash_time_text(mean: float, std: float, n: int) -> str:
    """`crashed at t = 5.3 ± 0.2 s` from pooled crash times; without any recorded time (older
    evaluations) `crashed (time not recorded)`."""
    if n == 0 or math.isnan(mean):
        return "crashed (time not recorded)"
    return f"crashed at t = {fmt(mean, std, n, digits=1)} s"


def rmse_or_crash(pos, att, crashed, crash_time) -> str:
    """An RMSE cell: the survivors' whole-scenario position / attitude RMSE, and how many
    crashed when; `crashed at t = x s` alone if none survived.

    Each argument is a (mean, std, n) triple of `value` over repetitions (CRASHED's mean is the
    crash rate)."""
    rate, _, reps = crashed
    lost = round(rate * reps) if reps else 0
    if reps == 0 and pos[2] == 0:
        return "—"
    crash = crash_time_text(*crash_time)
    if pos[2] == 0:
        return crash if lost else "—"
    text = f"{fmt(*pos)} m / {fmt(*att, digits=1)} deg"
    return f"{text} ({pos[2]} survivors; {lost} {crash})" if lost else text
