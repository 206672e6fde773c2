"""`python -m multilift.report <run folders ...>`: learning curves (PNG + CSV) per run folder."""

import sys
from pathlib import Path

from multilift.report.curves import learning_curve


def main(argv: list[str] | None = None) -> None:
    """Write each folder's learning curve; folders without metrics.csv are reported, not fatal."""
    folders = [Path(a) for a in (sys.argv[1:] if argv is None else argv)]
    if not folders:
        raise SystemExit("usage: python -m multilift.report <run folder> [...]")
    for folder in folders:
        if not (folder / "metrics.csv").exists():
            print(f"[multilift.report] skipped {folder}: no metrics.csv")
            continue
        for path in learning_curve(folder):
            print(f"[multilift.report] wrote {path}")


if __name__ == "__main__":
    main()
