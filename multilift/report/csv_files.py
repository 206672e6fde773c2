"""Reading the CSV files runs and evaluations write, refusing a cut or malformed one by name.

pandas fills a row cut mid-write with NaN and reads on; a report built from it would be silently
wrong. Every writer here ends each row with a newline and writes the header's number of fields.
"""

import csv
import io
from pathlib import Path

import pandas as pd


class MalformedFile(ValueError):
    """A results file cannot be read as written (its path and line are in the message)."""


def read_csv(path: Path) -> pd.DataFrame:
    """The CSV at path as a DataFrame; MalformedFile when a row has another field count than
    the header or the last row has no newline (a file cut mid-write)."""
    path = Path(path)
    text = path.read_text()
    if text and not text.endswith("\n"):
        raise MalformedFile(f"{path}: the last line has no newline (the file was cut "
                            "mid-write); rerun or resume what wrote it")
    rows = csv.reader(io.StringIO(text, newline=""))
    header = next(rows, None)
    for number, row in enumerate(rows, start=2):
        if len(row) != len(header):
            raise MalformedFile(f"{path}: row {number} has {len(row)} fields, the header "
                                f"{len(header)}")
    return pd.read_csv(path) if header is not None else pd.DataFrame()
