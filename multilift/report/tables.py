"""Statistics over runs and seeds, and the text of a markdown table (pandas only)."""

import math

import pandas as pd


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


def markdown(header: list[str], rows: list[list[str]]) -> str:
    """A GitHub markdown table."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines) + "\n"
