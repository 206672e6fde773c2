"""`python -m multilift.report <run or study folders ...>`.

A run folder gets its learning curve (PNG + CSV); an Optuna study folder (multilift.tune) its
report: best trials (md + csv), optimisation history, parameter importances and the best
configuration as conf/experiment/tuned_<study>.yaml.
"""

import sys
from pathlib import Path

from multilift.report.curves import learning_curve
from multilift.report.study import study_report
from multilift.tune.study import STUDY_FILE


def main(argv: list[str] | None = None) -> None:
    """Report each folder; folders that are neither run nor study are reported, not fatal."""
    folders = [Path(a) for a in (sys.argv[1:] if argv is None else argv)]
    if not folders:
        raise SystemExit("usage: python -m multilift.report <run or study folder> [...]")
    for folder in folders:
        if (folder / STUDY_FILE).exists():
            for path in study_report(folder):
                print(f"[multilift.report] wrote {path}")
            continue
        if not (folder / "metrics.csv").exists():
            print(f"[multilift.report] skipped {folder}: no metrics.csv")
            continue
        for path in learning_curve(folder):
            print(f"[multilift.report] wrote {path}")


if __name__ == "__main__":
    main()
