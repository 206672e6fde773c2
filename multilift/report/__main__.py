"""`python -m multilift.report [--out reports] [--baseline NAME=FOLDER ...] <folders ...>`.

A folder of ablation cells (or one cell) becomes `<out>/<ablation>/` (multilift/report/ablation.py;
cells of one ablation from several folders are merged); each `--baseline` (an evaluation folder
of `<scenario>/summary.json`, `python -m multilift.eval controller=...`) adds a row to every
table with a scenario it ran. A plain run folder gets its learning curve (PNG + CSV) beside its
metrics.csv. A seed set (the folder of `multilift.run seed=[...]`) gets seeds.md / seeds.csv (each
seed's held-out numbers, their mean and 95 % interval) and its seeds' curves in one figure;
`--publish DEST` instead makes DEST the set's report folder: the median seed's run folder with
the others' numbers beside it (multilift/report/seed_set.py). A study folder gets its report/;
`--write-experiment` also writes its best trial as `conf/experiment/tuned_<study>.yaml` (or
`--experiment-dir`), never without the flag. Exits
non-zero, after building every other report, when a folder holds nothing to report or a file is
malformed (both named). Reads files only: importing this never imports jax.
"""

import argparse
import sys
from pathlib import Path

import pandas as pd

from multilift.pipeline.layout import METRICS_FILE, find_cells, seed_folders
from multilift.report.ablation import write_report
from multilift.report.baselines import parse_baselines
from multilift.report.csv_files import MalformedFile
from multilift.report.curves import compare_curves, learning_curve
from multilift.report.results import cell_rows
from multilift.report.seed_set import SeedSetError, report_seed_set
from multilift.report.study import EXPERIMENT_DIR, study_report
from multilift.tune.study import STUDY_FILE


def main(argv: list[str] | None = None) -> list[Path]:
    """Build every report the folders allow; returns the files written."""
    parser = argparse.ArgumentParser(prog="python -m multilift.report")
    parser.add_argument("folders", nargs="+", type=Path, help="sweep, study, cell or run folders")
    parser.add_argument("--out", type=Path, default=Path("reports"),
                        help="where <ablation>/ folders go (default: reports)")
    parser.add_argument("--compare", type=Path, metavar="PNG",
                        help="also draw the given run folders' curves in one figure (and CSV)")
    parser.add_argument("--baseline", action="append", default=[], metavar="NAME=FOLDER",
                        help="a baseline's folder of <scenario>/summary.json, a row in every "
                             "ablation table (repeatable)")
    parser.add_argument("--write-experiment", action="store_true",
                        help="also write each study's best trial as tuned_<study>.yaml into "
                             "--experiment-dir")
    parser.add_argument("--experiment-dir", type=Path, default=EXPERIMENT_DIR, metavar="DIR",
                        help="where --write-experiment writes (default: the package's "
                             "conf/experiment)")
    parser.add_argument("--publish", type=Path, metavar="DEST",
                        help="with one seed-set folder: make DEST its report folder (the median "
                             "seed's run folder, the other seeds' numbers beside it)")
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    if args.publish is not None and not (len(args.folders) == 1
                                         and seed_folders(args.folders[0])):
        parser.error(f"--publish {args.publish} needs exactly one seed-set folder (seed=<s>/ "
                     f"run folders inside); got {[str(f) for f in args.folders]}")
    baselines = parse_baselines(args.baseline)
    written, sweeps, runs, problems = [], [], [], []
    for folder in args.folders:
        try:
            if (folder / STUDY_FILE).exists():
                written += study_report(
                    folder, args.experiment_dir if args.write_experiment else None)
            elif cells := find_cells(folder):
                sweeps.append(cell_rows(cells))
            elif seed_folders(folder):
                written += report_seed_set(folder, args.publish)
            elif (folder / METRICS_FILE).exists():
                written += learning_curve(folder)
                runs.append(folder)
            else:
                why = ("no study, no ablation cells and no metrics.csv" if folder.is_dir()
                       else "no such folder")
                problems.append(f"{folder}: {why}")
        except (MalformedFile, SeedSetError) as err:
            problems.append(str(err))
    try:
        if args.compare is not None and runs:
            written += compare_curves(runs, args.compare)
        if sweeps:
            rows = pd.concat(sweeps, ignore_index=True)
            for name, group in rows.groupby("ablation", sort=False):
                written += write_report(name, group.reset_index(drop=True), args.out, baselines)
    except MalformedFile as err:
        problems.append(str(err))
    for path in written:
        print(f"[multilift.report] wrote {path}")
    if problems:
        raise SystemExit("[multilift.report] not reported:\n  " + "\n  ".join(problems))
    return written


if __name__ == "__main__":
    main()
