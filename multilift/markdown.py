"""The one writer of markdown tables: pandas' `DataFrame.to_markdown` (tabulate underneath).

Every table multilift writes (ablation, scenario, verdict, study, benchmark and compute tables)
goes through `table`, so they share one format: GitHub pipe tables, columns padded to their
widest cell, cells written exactly as given (no re-parsing of numbers: `0.150` stays `0.150`),
a `|` inside a cell escaped so that it cannot split the row.
"""

import re

import pandas as pd

FORMAT = "github"
SEPARATOR = re.compile(r"\|(-+\|)+")


def cell_text(value) -> str:
    """A cell as it is written: its text with `|` escaped."""
    return str(value).replace("|", "\\|")


def table(header: list[str], rows: list[list]) -> str:
    """A GitHub markdown table of rows under header, ending in a newline."""
    if any(len(row) != len(header) for row in rows):
        raise ValueError(f"every row needs {len(header)} cells ({header}); got "
                         f"{sorted({len(row) for row in rows})}")
    frame = pd.DataFrame([[cell_text(c) for c in row] for row in rows],
                         columns=[cell_text(h) for h in header], dtype=object)
    return frame.to_markdown(index=False, tablefmt=FORMAT, disable_numparse=True) + "\n"


def frame_table(frame: pd.DataFrame, number_format: str) -> str:
    """A markdown table of a DataFrame's columns, floats written with number_format (e.g.
    `.3f`), other values as text."""
    rows = [[format(v, number_format) if isinstance(v, float) else v for v in row]
            for row in frame.itertuples(index=False)]
    return table([str(c) for c in frame.columns], rows)


def cells(line: str) -> list[str]:
    """The cells of one table row, as written (escaped `|` kept), stripped of padding."""
    parts = re.split(r"(?<!\\)\|", line.strip())
    return [p.strip() for p in parts[1:-1]]


def unpadded(text: str) -> str:
    """text with every table row written without column padding (`| a | b |`): what does not
    depend on the widest cell of a column, for comparing rows."""
    lines = [("| " + " | ".join(cells(line)) + " |"
              if line.startswith("|") and not SEPARATOR.fullmatch(line.strip()) else line)
             for line in text.split("\n")]
    return "\n".join(lines)
