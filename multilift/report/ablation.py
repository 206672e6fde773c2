"""reports/<ablation>/: the table (markdown + CSV, ours beside the paper's) and the paper's figures.

Per-scenario numbers are mean ± std over every evaluated repetition of every finished seed;
held-out numbers (noise-free random goals after training, summary.json) over seeds. Baselines
(`--baseline NAME=FOLDER`, centralized controllers scored by `multilift.eval`) add one row each,
with their numbers on the table's scenarios where they ran under the cells' perturbations.
"""

import dataclasses
import shutil
from pathlib import Path

import pandas as pd

from multilift.counts import counted
from multilift.envs.revision import TASK_REVISION
from multilift.eval import metrics as m
from multilift.markdown import table as markdown
from multilift.pipeline import layout
from multilift.report import convergence, results, timing, verdicts
from multilift.report.baselines import Baseline, plant_of, same_plant
from multilift.report.figures import FIGURES, FigureData
from multilift.report.paper import SOURCE, paper_result
from multilift.report.tables import fmt, pooled, rmse_or_crash, survivors_only, value


@dataclasses.dataclass(frozen=True)
class AblationReport:
    """How one ablation is shown: the axis label, the cell order, the columns, the figures."""

    axis: str
    # Every cell of the ablation's sweep (conf/ablation/<name>.yaml), in the paper's order; the
    # table lists those without results as "not run". Other cells follow numerically.
    order: tuple[str, ...] = ()
    shown: tuple[str, ...] = ("rmse", "crash")  # per-scenario columns, keys of COLUMNS
    figures: tuple[str, ...] = ("training_curves", "error_vs_time")  # keys of FIGURES


REPORTS = {
    "action_space": AblationReport("action space", ("accbr", "ctbr", "acc", "vel"),
                                   ("rmse", "crash", "oscillation", "final")),
    "observation": AblationReport("observation", ("full", "augmented", "partial"),
                                  figures=("training_curves", "error_vs_time", "figure_eight")),
    "critic": AblationReport("critic", ("centralized", "local")),
    "history": AblationReport("H", ("1", "2", "3", "5", "10"), ("return", "rmse", "crash"),
                              ("training_curves", "test_reward", "error_vs_time")),
    "team_size": AblationReport("MAVs", ("3", "4", "5", "6")),
}
GENERIC = AblationReport("cell")
NOTES_FILE = "notes.md"  # reports/<ablation>/notes.md: where the results disagree with the paper


def _percent(stats, cell, col) -> str:
    mean, std, n = value(stats, cell, col)
    return f"{fmt(mean, std, n, digits=0, scale=100)} %" if n else "—"


def _rmse(stats, cell) -> str:
    return rmse_or_crash(*(value(stats, cell, k) for k in (m.POS_RMSE, m.ATT_RMSE, m.CRASHED,
                                                            m.CRASH_TIME)))


def _final(stats, cell) -> str:
    pos, att = value(stats, cell, m.FINAL_POS), value(stats, cell, m.FINAL_ATT)
    return f"{fmt(*pos)} m / {fmt(*att, digits=1)} deg" if pos[2] else "—"


# Per-scenario markdown columns: header -> text of one cell's pooled statistics.
COLUMNS = {
    "rmse": ("pos / att RMSE (whole scenario)", _rmse),
    "crash": ("crash rate", lambda s, c: _percent(s, c, m.CRASHED)),
    "oscillation": ("oscillation (m)", lambda s, c: fmt(*value(s, c, m.OSCILLATION), digits=3)),
    "final": ("final pos / att", _final),
    "return": ("return", lambda s, c: fmt(*value(s, c, m.RETURN), digits=1)),
}
CHANGE = "train/return_change_pct"  # table.csv: convergence.change_percent, mean over seeds
FALL = "train/fall_from_peak_pct"  # table.csv: the fall_percent of convergence.seed_changes
RUN_METRICS = (m.POS_RMSE, m.ATT_RMSE, m.FINAL_POS, m.FINAL_ATT, m.CRASHED, m.CRASH_TIME,
               m.OSCILLATION, m.TIME_TO_TARGET, m.GROUND_CONTACTS, m.RETURN)


def cell_order(cells, preferred: tuple[str, ...]) -> tuple[str, ...]:
    """The preferred order first, then the rest numerically (or alphabetically)."""
    rest = sorted(set(cells) - set(preferred),
                  key=lambda c: (0, float(c), c) if c.replace(".", "", 1).isdigit() else (1, 0, c))
    return tuple(c for c in preferred if c in set(cells)) + tuple(rest)


def _seeds_text(group: pd.DataFrame) -> str:
    if group.empty:
        return "not run"
    done = int((group["state"] == layout.DONE).sum())
    # A seed of the sweep that has no folder here (not started, or left on the machine that
    # trains it) counts as not run: 2 of 3 seeds read "2/3, 1 not run", not "2/2".
    asked = max([len(group), *(int(a) for a in group["seeds_asked"].dropna())])
    text = f"{done}/{asked}"
    failed = int((group["state"] == layout.FAILED).sum())
    unfinished = len(group) - done - failed
    text += f", {failed} failed" if failed else ""
    text += f", {unfinished} unfinished" if unfinished else ""
    text += f", {asked - len(group)} not run" if asked > len(group) else ""
    old = sorted({int(r) for r, state in zip(group["task_revision"], group["state"], strict=True)
                  if state == layout.DONE and int(r) < TASK_REVISION})
    return text + (f", old definitions (task revision {', '.join(map(str, old))})"
                   if old else "")


def _paper_csv(name: str, cell: str, scenarios) -> dict:
    out = {}
    for scenario in scenarios:
        p = paper_result(name, cell, scenario)
        if p is not None:
            out.update({f"paper/{scenario}/pos_rmse_m": p.pos_rmse_m,
                        f"paper/{scenario}/att_rmse_deg": p.att_rmse_deg,
                        f"paper/{scenario}/note": p.note})
    return out


@dataclasses.dataclass(frozen=True)
class _Pooled:
    """The pooled statistics of one ablation: held-out (over seeds), per scenario (over runs)."""

    held: pd.DataFrame
    scenarios: dict[str, pd.DataFrame]
    changes: pd.DataFrame  # convergence.seed_changes of the training return

    @classmethod
    def of(cls, done: pd.DataFrame, scenarios, baselines: list[Baseline]) -> "_Pooled":
        runs = {s: survivors_only(pd.concat([results.eval_runs(done, s),
                                             *(b.runs(s) for b in baselines)], ignore_index=True))
                for s in scenarios}
        return cls(pooled(done, results.HELD_OUT),
                   {s: pooled(frame, RUN_METRICS) for s, frame in runs.items()},
                   convergence.seed_changes(results.learning_curves(done)))


def _scenario_texts(stats: _Pooled, key: str, spec: AblationReport, with_paper,
                    paper=lambda s: None) -> list[str]:
    """The per-scenario markdown cells of one row (`key` in the pooled tables)."""
    row = []
    for s, table in stats.scenarios.items():
        row += [COLUMNS[k][1](table, key) for k in spec.shown]
        if s in with_paper:
            p = paper(s)
            row.append(p.text() if p else "—")
    return row


def _markdown_row(name: str, cell: str, group: pd.DataFrame, stats: _Pooled,
                  spec: AblationReport, with_paper) -> list[str]:
    steps = group["env_steps"].dropna()
    held_pos = value(stats.held, cell, m.FINAL_POS_ERR)
    row = [cell, _seeds_text(group), _steps_text(steps),
           convergence.change_text(convergence.cell_change(stats.changes, cell)),
           f"{fmt(*held_pos)} m / {fmt(*value(stats.held, cell, m.FINAL_ATT_ERR), digits=1)} "
           "deg" if held_pos[2] else "—", _percent(stats.held, cell, m.SURVIVAL)]
    row += _scenario_texts(stats, cell, spec, with_paper, lambda s: paper_result(name, cell, s))
    done = group[group["state"] == layout.DONE]
    row.append(timing.share_text(timing.value_seconds(done), len(done)))
    errors = sorted({e for e in group["error"] if e})
    if errors and not (group["state"] == layout.DONE).any():
        row[2] = "**failed**: " + "; ".join(errors).replace("|", "/")
    return row


def _steps_text(steps: pd.Series) -> str:
    """`201,326,592`, or `**mixed**: 201,326,592 / 301,989,888` where the seeds differ."""
    values = sorted({int(s) for s in steps})
    if not values:
        return "—"
    text = " / ".join(f"{s:,}" for s in values)
    return f"**mixed**: {text}" if len(values) > 1 else text


def _csv_row(name: str, cell: str, group: pd.DataFrame, stats: _Pooled) -> dict:
    steps = group["env_steps"].dropna()
    row = {"cell": cell, "seeds": len(group),
           "task_revisions": " ".join(map(str, sorted(set(group["task_revision"])))),
           "seeds_done": int((group["state"] == layout.DONE).sum()),
           "seeds_failed": int((group["state"] == layout.FAILED).sum()),
           "errors": "; ".join(sorted({e for e in group["error"] if e})),
           "env_steps": steps.max() if len(steps) else None,
           "env_steps_min": steps.min() if len(steps) else None,
           "trained_on": " + ".join(results.train_hardware(group)),
           "evaluated_on": " + ".join(results.eval_hardware(group))}
    change = convergence.cell_change(stats.changes, cell)
    for key, over in ((CHANGE, change),
                      (FALL, convergence.cell_change(stats.changes, cell, "fall_percent"))):
        row.update({key: over.estimate, f"{key}_low": over.low, f"{key}_high": over.high,
                    f"{key}_n": over.count})
    row["train/still_rising"] = convergence.still_rising(change)
    row.update(timing.value_seconds(group[group["state"] == layout.DONE]))
    row.update(_statistics(stats, cell, [("held_out", stats.held, results.HELD_OUT)]))
    return {**row, **_paper_csv(name, cell, stats.scenarios)}


def _statistics(stats: _Pooled, key: str, columns=()) -> dict:
    """`<prefix>/<metric>` mean, `_std` and `_n` of one row: the given columns, every scenario."""
    out = {}
    for prefix, table, names in [*columns, *((s, t, RUN_METRICS)
                                             for s, t in stats.scenarios.items())]:
        for col in names:
            mean, std, n = value(table, key, col)
            out.update({f"{prefix}/{col}": mean, f"{prefix}/{col}_std": std,
                        f"{prefix}/{col}_n": n})
    return out


def _baseline_csv_row(b: Baseline, stats: _Pooled) -> dict:
    sizes = b.team_sizes()
    return {"cell": b.key, "baseline_folder": str(b.folder),
            "num_mavs": sizes[0] if len(sizes) == 1 else None,
            "evaluated_on": " + ".join(b.hardware()), **_statistics(stats, b.key)}


def _baseline_line(b: Baseline, not_run: list[str], other: list[str]) -> str:
    """A markdown provenance line: folder, team, repetitions, hardware, what is missing."""
    reps = ", ".join(f"{s} {v.get('repetitions', '?')}" for s, v in b.summaries.items())
    facts = [f"N = {', '.join(map(str, b.team_sizes())) or '?'}", f"repetitions: {reps}",
             f"evaluated on: {', '.join(b.hardware()) or '—'}"] if b.summaries else []
    facts += [f"not run on: {', '.join(not_run)}"] if not_run else []
    facts += [f"left out on {', '.join(other)}: evaluated under other perturbations or "
              "scenario settings than the cells"] if other else []
    return f"- baseline {b.name}: `{b.folder}` ({'; '.join(facts)})"


def table_baselines(rows: pd.DataFrame, folders: dict[str, Path]) -> tuple[list[Baseline],
                                                                           list[str]]:
    """(the baselines that ran some of the table's scenarios under the cells' perturbations and
    scenario settings, those alone kept; a markdown provenance line per baseline given)."""
    scenarios = results.scenarios_of(rows)
    plants = {s: [plant_of(c) for c in results.eval_summaries(rows, s)] for s in scenarios}
    kept, lines = [], []
    for name, folder in folders.items():
        found = Baseline.read(name, folder, scenarios)
        other = [s for s, v in found.summaries.items()
                 if not all(same_plant(plant_of(v), p) for p in plants[s])]
        b = found.only([s for s in found.summaries if s not in other])
        lines.append(_baseline_line(b, [s for s in scenarios if s not in found.summaries], other))
        kept += [b] if b.summaries else []
    return kept, lines


def tables(name: str, rows: pd.DataFrame, spec: AblationReport,
           baselines: list[Baseline] = ()) -> tuple[str, pd.DataFrame]:
    """(markdown table, CSV frame) of one ablation: one row per cell value (every cell of the
    sweep, run or not), then per baseline."""
    scenarios = results.scenarios_of(rows)
    order = cell_order({*rows["cell"], *spec.order}, spec.order)
    stats = _Pooled.of(rows[rows["state"] == layout.DONE], scenarios, list(baselines))
    with_paper = [s for s in scenarios if any(paper_result(name, c, s) for c in order)]
    header = [spec.axis, "seeds", "env steps", "return change, last 20 % (± 95 % CI)",
              "held-out final err", "held-out survival"]
    for s in scenarios:
        header += [f"{s}: {COLUMNS[k][0]}" for k in spec.shown]
        header += [f"{s}: paper"] if s in with_paper else []
    header.append(timing.HEADER)
    groups = {cell: rows[rows["cell"] == cell] for cell in order}
    md = [_markdown_row(name, c, g, stats, spec, with_paper) for c, g in groups.items()]
    md += [[b.label(), "—", "—", "—", "—", "—", *_scenario_texts(stats, b.key, spec, with_paper),
            "—"] for b in baselines]
    csv = [_csv_row(name, c, g, stats) for c, g in groups.items()]
    csv += [_baseline_csv_row(b, stats) for b in baselines]
    return markdown(header, md), pd.DataFrame(csv)


def _provenance(name: str, rows: pd.DataFrame) -> tuple[str, str]:
    """(figure title: hardware, then commands; markdown lines: hardware, command, source)."""
    trained = results.train_hardware(rows)
    evaluated = results.eval_hardware(rows)
    # A resumed cell's command.txt has one line per launch: each line is one command.
    commands = list(dict.fromkeys(line for c in rows["command"] for line in c.splitlines()
                                  if line.strip()))
    more = f" and {len(commands) - 1} more (table.md)" if len(commands) > 1 else ""
    title = (f"{name} ablation — trained on {' + '.join(trained) or 'hardware not recorded'}; "
             f"evaluated on {' + '.join(evaluated) or '—'}\n"
             f"cells of `{commands[0] if commands else 'command not recorded'}`{more}; "
             "drawn by `python -m multilift.report` (make report)")
    # One row per trained seed: a cell of 3 seeds is 3 runs.
    runs = counted(len(rows), "seed run")
    lines = [f"- trained on: {', '.join(trained) or 'hardware not recorded'}",
             f"- evaluated on: {', '.join(evaluated) or '—'}",
             *[f"- command: `{c}`" for c in commands],
             f"- XLA deterministic ops (`train.deterministic`): on for "
             f"{int(rows['deterministic'].sum())} of {runs}",
             "- critic samples (`train.critic_samples`): " + ", ".join(
                 f"{value} for {count} of {runs}"
                 for value, count in sorted(rows["critic_samples"].value_counts().items())),
             *_reused_lines(rows),
             f"- paper: {SOURCE.get(name, 'no reported numbers')}"]
    return title, "\n".join(lines)


def _reused_lines(rows: pd.DataFrame) -> list[str]:
    """One line per cell copied from another ablation's cells (multilift.ablation.shared)."""
    reused = rows[rows["reused_from"] != ""] if "reused_from" in rows else rows.iloc[:0]
    lines = []
    for cell, group in reused.groupby("cell", sort=False):
        seeds = ", ".join(str(s) for s in sorted(group["seed"]))
        sources = ", ".join(f"`{s}`" for s in dict.fromkeys(  # a seed's: the same seed
            s.rsplit("seed=", 1)[0].rstrip(",") for s in group["reused_from"]))
        lines.append(f"- cell {cell} (seeds {seeds}): the same training and evaluation as "
                     f"{sources} (the same seeds), copied from there, not trained again")
    return lines


def copy_inputs(rows: pd.DataFrame, dest: Path) -> None:
    """Keep the small files a report is built from under dest/<cell folder> (no checkpoints,
    no policy), so `make report` rebuilds it from the repository alone; cells of dest that
    are not among the rows (an older task revision's, left out of a new sweep) are removed,
    so that dest holds exactly the table's cells."""
    folders = list(map(Path, rows["folder"]))
    for folder in folders:
        target = dest / folder.name
        if folder.resolve() != target.resolve():
            copy_small_files(folder, target)
    names = {folder.name for folder in folders}
    for stale in layout.find_cells(dest):
        if stale.name not in names:
            shutil.rmtree(stale)


def copy_small_files(folder: Path, target: Path, with_policy: bool = False) -> None:
    """Replace target with a run or cell folder's small files: its records (top-level JSON,
    CSV, text, YAML and log files: Hydra's run.log keeps every launch's compile and evaluation
    lines), its evaluations' JSON and CSV files, and policy/ if asked; no checkpoints, events,
    MCAP or video. No stale file (an old failed.json) survives."""
    shutil.rmtree(target, ignore_errors=True)
    for path in Path(folder).rglob("*"):
        rel = path.relative_to(folder)
        if path.is_file() and (_kept(rel) or with_policy and rel.parts[0] == layout.POLICY_DIR):
            (target / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(path, target / rel)


def _kept(rel: Path) -> bool:
    if rel.parts[0] == "eval":
        return rel.suffix in (".json", ".csv")
    return len(rel.parts) == 1 and rel.suffix in (".json", ".csv", ".txt", ".yaml", ".log")


def write_report(name: str, rows: pd.DataFrame, out_root: Path,
                 baselines: dict[str, Path] | None = None) -> list[Path]:
    """Write reports/<name>/ (table.md, table.csv, figures, cells/); returns the files written.

    baselines: {name: evaluation folder of <scenario>/summary.json}, a row each in the table."""
    spec = REPORTS.get(name, GENERIC)
    out = Path(out_root) / name
    out.mkdir(parents=True, exist_ok=True)
    copy_inputs(rows, out / "cells")
    order = cell_order(rows["cell"].unique(), spec.order)
    title, provenance = _provenance(name, rows)
    data = FigureData(rows, order, spec.axis, title, out)
    figures = [p for f in spec.figures for p in FIGURES[f](data)]
    kept, baseline_lines = table_baselines(rows, baselines or {})
    md, csv = tables(name, rows, spec, kept)
    csv.to_csv(out / "table.csv", index=False)
    verdict_files, verdict_md = verdicts.write_verdicts(name, rows, out)
    text = (f"# {name} ablation\n\n{provenance}\n" + "".join(f"{b}\n" for b in baseline_lines)
            + "\nPer scenario: mean ± std over every "
            f"evaluated repetition of every finished seed, under the `{rows['eval'].iloc[0]}` "
            "preset (n per number in table.csv). Held-out: median final error and survival on "
            "noise-free random goals after training, mean ± std over seeds. Baseline rows: a "
            "centralized controller on the same scenarios and perturbations, mean ± std over "
            "its repetitions (its team size N beside its name). A seeds entry marked 'old "
            f"definitions' was trained under an earlier task revision than this code's "
            f"({TASK_REVISION}; multilift/envs/revision.py lists the changes): it is to be "
            f"retrained, not compared with cells of the current one. {convergence.DEFINITION}"
            "\n\n" + md + "\n" + "".join(f"![{p.stem}]({p.name})\n" for p in figures)
            + verdict_md)
    notes = out / NOTES_FILE
    if notes.is_file():  # the reading of the results, written by hand; kept across rebuilds
        text += f"\n## Reading ({NOTES_FILE}, by hand)\n\n{notes.read_text().strip()}\n"
    (out / "table.md").write_text(text)
    return [out / "table.md", out / "table.csv", *verdict_files, *figures]
