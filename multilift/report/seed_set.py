"""A seed set's report, and the headline policy from it: the median seed, the others beside it.

A seed set is the output folder of `python -m multilift.run seed=[0,1,2] ...`: one run folder
per seed, `seed=<s>/`. `seed_table` lists each seed's held-out numbers (the end-of-training
evaluation in its summary.json) with the mean and its 95 % t-interval over the finished seeds.
`publish` makes a report folder of the set: the median seed's small files and policy (a plain
run folder, which `make report` draws the learning curve of), every other seed's small files
under `seeds/seed=<s>/` (numbers, no weights), the table as seeds.md + seeds.csv, and the
seeds' curves in one figure.

The median seed is the one at the middle of the finished seeds ranked by held-out return
(RANK_BY, the quantity training maximises; ties by seed number); of an even count, the lower
of the two middle ones. A seed that failed (failed.json) or never finished is listed, never
chosen.
"""

import json
import math
from pathlib import Path

import pandas as pd

from multilift.eval import metrics as m
from multilift.markdown import table
from multilift.pipeline import layout
from multilift.report.ablation import copy_small_files
from multilift.report.curves import compare_curves
from multilift.report.intervals import t_interval
from multilift.train.run_folder import SUMMARY_FILE

RANK_BY = m.RETURN
# Held-out columns of the table: (summary key, header, digits, scale).
HELD_OUT = ((m.FINAL_POS_ERR, "median final pos (m)", 3, 1.0),
            (m.FINAL_ATT_ERR, "median final att (deg)", 1, 1.0),
            (m.SURVIVAL, "survival (%)", 0, 100.0),
            (m.RETURN, "return", 1, 1.0))
SEEDS_DIR = "seeds"  # the other seeds' small files, under the published folder
SEEDS_TABLE = "seeds"  # seeds.md and seeds.csv
CURVES_FILE = "seeds_learning_curves.png"
STATUS_FINISHED, STATUS_FAILED, STATUS_UNFINISHED = "finished", "failed", "not finished"


class SeedSetError(ValueError):
    """A folder is not a seed set, or no seed of it finished (named in the message)."""


def _seed(folder: Path) -> int:
    return int(folder.name.split("=", 1)[1])


def seed_rows(run: Path) -> pd.DataFrame:
    """One row per seed folder: seed, status, env_steps, wall_time_s and the HELD_OUT keys
    (NaN where not finished), sorted by seed."""
    folders = layout.seed_folders(run)
    if not folders:
        raise SeedSetError(f"{run}: no seed folders ({layout.SEED_FOLDER.format('<s>')}/ holding "
                           f"{layout.CONFIG_FILE}): not the output of a run with seed=[...]")
    rows = []
    for folder in folders:
        summary = layout.read_json(folder / SUMMARY_FILE)
        if (folder / layout.FAILED_FILE).exists():
            status = STATUS_FAILED
        else:
            status = STATUS_FINISHED if summary is not None else STATUS_UNFINISHED
        summary = summary or {}
        row = {"seed": _seed(folder), "status": status, "folder": str(folder),
               "env_steps": summary.get("env_steps", math.nan),
               "wall_time_s": summary.get("wall_time_s", math.nan)}
        row.update({key: float(summary.get(key, math.nan)) for key, *_ in HELD_OUT})
        rows.append(row)
    return pd.DataFrame(rows).sort_values("seed", ignore_index=True)


def median_seed(rows: pd.DataFrame) -> int:
    """The median finished seed by RANK_BY (the lower middle one of an even count)."""
    done = rows[(rows["status"] == STATUS_FINISHED) & rows[RANK_BY].notna()]
    if done.empty:
        raise SeedSetError(f"no seed finished with a held-out {RANK_BY} (statuses: "
                           f"{dict(zip(rows['seed'], rows['status'], strict=True))})")
    ranked = done.sort_values([RANK_BY, "seed"], ignore_index=True)
    return int(ranked.loc[(len(ranked) - 1) // 2, "seed"])


def seeds_markdown(rows: pd.DataFrame, chosen: int) -> str:
    """The table: a row per seed (the chosen one marked), then mean [95 % interval] (n)."""
    header = ["seed", "status", "env steps", *[h for _, h, *_ in HELD_OUT]]
    lines = []
    for _, r in rows.iterrows():
        name = f"**{r['seed']}** (committed: median by {RANK_BY})" if r["seed"] == chosen \
            else str(r["seed"])
        steps = f"{r['env_steps']:,.0f}" if not math.isnan(r["env_steps"]) else "—"
        lines.append([name, r["status"], steps,
                      *["—" if math.isnan(r[k]) else f"{r[k] * s:.{d}f}"
                        for k, _, d, s in HELD_OUT]])
    done = rows[rows["status"] == STATUS_FINISHED]
    spread = []
    for key, _, digits, scale in HELD_OUT:
        iv = t_interval(done[key].to_numpy())
        text = iv.text(digits, scale, signed=False)
        one_seed = not (iv.bounded or math.isnan(iv.estimate))
        spread.append(f"{text} (one seed: no interval)" if one_seed else text)
    lines.append([f"mean [95 % t-interval] (n = {len(done)} finished)", "", "", *spread])
    return table(header, lines)


def publish(run: Path, dest: Path) -> list[Path]:
    """Make dest the report folder of the seed set in run (see the module text); returns the
    files written beside the copies (the table and the figure). dest is replaced."""
    run, dest = Path(run), Path(dest)
    rows = seed_rows(run)
    chosen = median_seed(rows)
    if dest.resolve() in {Path(f).resolve() for f in rows["folder"]} | {run.resolve()}:
        raise SeedSetError(f"--publish {dest} is inside the seed set {run}: choose another folder")
    folders = dict(zip(rows["seed"], map(Path, rows["folder"]), strict=True))
    copy_small_files(folders[chosen], dest, with_policy=True)
    for seed, folder in folders.items():
        if seed != chosen:
            copy_small_files(folder, dest / SEEDS_DIR / layout.SEED_FOLDER.format(seed))
    written = write_seed_table(rows, chosen, dest)
    finished = [folders[s] for s in rows.loc[rows["status"] == STATUS_FINISHED, "seed"]]
    written += list(compare_curves(finished, dest / CURVES_FILE))
    (dest / "seed_set.json").write_text(json.dumps(
        {"source": str(run), "committed_seed": chosen, "ranked_by": RANK_BY,
         "seeds": [int(s) for s in rows["seed"]]}, indent=2) + "\n")
    return [*written, dest / "seed_set.json"]


def report_seed_set(run: Path, publish_to: Path | None = None) -> list[Path]:
    """publish(run, publish_to), or without a destination the set's own report: seeds.md,
    seeds.csv and the seeds' curves in run; returns the files written."""
    if publish_to is not None:
        return publish(run, publish_to)
    rows = seed_rows(run)
    finished = [Path(f) for f in rows.loc[rows["status"] == STATUS_FINISHED, "folder"]]
    written = write_seed_table(rows, median_seed(rows), Path(run))
    return written + list(compare_curves(finished, Path(run) / CURVES_FILE))


def write_seed_table(rows: pd.DataFrame, chosen: int, dest: Path) -> list[Path]:
    """seeds.md and seeds.csv into dest; returns their paths."""
    dest.mkdir(parents=True, exist_ok=True)
    md, csv = dest / f"{SEEDS_TABLE}.md", dest / f"{SEEDS_TABLE}.csv"
    md.write_text(f"# Seeds of this policy's set (held-out, end of training)\n\n"
                  f"Committed: seed {chosen}, the median of the finished seeds by {RANK_BY}. "
                  f"Interval: mean ± t(0.975, n - 1) s / sqrt(n) over the finished seeds.\n\n"
                  + seeds_markdown(rows, chosen))
    rows.drop(columns="folder").assign(committed=rows["seed"] == chosen).to_csv(csv, index=False)
    return [md, csv]
