"""Report of an Optuna study folder: best trials, history, importances, the best config.

Reads the study through its storage (study.json names it); pandas, matplotlib and Optuna only,
no JAX. Parameter importances use Optuna's PED-ANOVA evaluator, which needs no scikit-learn
(Optuna's default fANOVA evaluator does).
"""

import math
import textwrap
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import optuna  # noqa: E402
import pandas as pd  # noqa: E402
import yaml  # noqa: E402

from multilift.pipeline.layout import CONF_DIR, HARDWARE_FILE  # noqa: E402
from multilift.report.curves import hardware_of  # noqa: E402
from multilift.tune.study import read_study_file  # noqa: E402

REPORT_DIR = "report"
EXPERIMENT_DIR = Path(CONF_DIR) / "experiment"
BEST_ROWS = 10  # rows of the best-trials table (single objective)
MIN_TRIALS_FOR_IMPORTANCE = 4


def trials_table(study: optuna.Study, objective: list[str]) -> pd.DataFrame:
    """One row per trial: number, state, objective values, sampled params, run folder."""
    rows = []
    for t in study.trials:
        values = t.values or [math.nan] * len(objective)
        rows.append({"trial": t.number, "state": t.state.name,
                     **dict(zip(objective, values, strict=True)),
                     **t.params, "run_dir": t.user_attrs.get("run_dir", "")})
    return pd.DataFrame(rows)


def best_trials(study: optuna.Study, table: pd.DataFrame, objective: list[str]) -> pd.DataFrame:
    """The best completed trials: the top rows of one objective, or the Pareto front."""
    done = table[table["state"] == "COMPLETE"]
    if len(objective) > 1:
        front = {t.number for t in study.best_trials}
        return done[done["trial"].isin(front)].sort_values(objective[0])
    ascending = study.direction == optuna.study.StudyDirection.MINIMIZE
    return done.sort_values(objective[0], ascending=ascending).head(BEST_ROWS)


def _markdown(frame: pd.DataFrame) -> str:
    cols = [c for c in frame.columns if c != "run_dir"]
    cell = lambda v: f"{v:.4g}" if isinstance(v, float) else str(v)  # noqa: E731
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(cell(row[c]) for c in cols) + " |" for _, row in frame.iterrows()]
    return "\n".join(lines)


def trial_hardware(study_dir: Path, table: pd.DataFrame) -> list[str]:
    """The machines the trials ran on (each trial folder's hardware.txt), first-seen order.

    A trial's run_dir is where it ran; its folder is looked up by name under study_dir, so a
    study copied off the machine it ran on still names that machine."""
    names = [Path(d).name for d in table["run_dir"] if d]
    return list(dict.fromkeys(line for n in names if (study_dir / n / HARDWARE_FILE).exists()
                              for line in hardware_of(study_dir / n).splitlines()))


def history_plot(table: pd.DataFrame, objective: list[str], directions: list[str],
                 path: Path, title: str) -> Path:
    """Each objective per completed trial, with the best value so far."""
    done = table[table["state"] == "COMPLETE"]
    fig, axes = plt.subplots(1, len(objective), figsize=(5 * len(objective), 3.6), squeeze=False)
    for ax, name, direction in zip(axes[0], objective, directions, strict=True):
        best = done[name].cummin() if direction == "minimize" else done[name].cummax()
        ax.plot(done["trial"], done[name], "o", ms=4, alpha=0.6, label="trial")
        ax.step(done["trial"], best, where="post", color="C3", label="best so far")
        ax.set_xlabel("trial")
        ax.set_ylabel(f"{name} ({direction})")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(textwrap.fill(title, 12 * len(objective) + 48), fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


IMPORTANCE_DECIMALS = 6


def importances(study: optuna.Study, objective: list[str]) -> pd.DataFrame | None:
    """PED-ANOVA importance of each parameter per objective (None: too few completed trials)."""
    done = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
    if len(done) < MIN_TRIALS_FOR_IMPORTANCE:
        return None
    evaluator = optuna.importance.PedAnovaImportanceEvaluator()
    columns = {}
    for i, (name, direction) in enumerate(zip(objective, study.directions, strict=True)):
        # PED-ANOVA ranks what it takes to reach *low* targets: negate maximised objectives.
        sign = 1.0 if direction == optuna.study.StudyDirection.MINIMIZE else -1.0
        columns[name] = optuna.importance.get_param_importances(
            study, evaluator=evaluator, target=lambda t, i=i, sign=sign: sign * t.values[i])
    return pd.DataFrame(columns).rename_axis("param")


def importance_plot(frame: pd.DataFrame, path: Path, title: str) -> Path:
    """Horizontal bars of the importances (one group of bars per objective)."""
    fig, ax = plt.subplots(figsize=(6.5, 0.45 * len(frame) + 1.5))
    frame.iloc[::-1].plot.barh(ax=ax)
    ax.set_xlabel("importance (PED-ANOVA, normalised)")
    ax.grid(alpha=0.3, axis="x")
    ax.set_title(textwrap.fill(title, 60), fontsize=10)  # fits the figure's width
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def experiment_config(overrides: list[str], groups: set[str]) -> dict:
    """A `# @package _global_` experiment body from a trial's override strings.

    `group=option` for a config group becomes `defaults: [override /group: option]`; every other
    `key=value` a nested value. The study's own selection (`+tune=...`) and `hydra.*` are left out.
    """
    defaults, values = [], {}
    for item in overrides:
        key, _, text = item.partition("=")
        key = key.lstrip("+")
        if key == "tune" or key.startswith("hydra."):
            continue
        if key in groups:
            defaults.append({f"override /{key}": text})
            continue
        node = values
        *parents, leaf = key.split(".")
        for part in parents:
            node = node.setdefault(part, {})
        node[leaf] = yaml.safe_load(text)
    return {"defaults": [*defaults, "_self_"], **values} if defaults else values


def best_trial(study: optuna.Study) -> optuna.trial.FrozenTrial:
    """The best trial; of a Pareto front, the best of the first objective."""
    if len(study.directions) == 1:
        return study.best_trial
    sign = 1.0 if study.directions[0] == optuna.study.StudyDirection.MINIMIZE else -1.0
    return min(study.best_trials, key=lambda t: sign * t.values[0])


def write_experiment(study: optuna.Study, info: dict, experiment_dir: Path) -> Path:
    """conf/experiment/tuned_<study>.yaml of the best trial: `+experiment=tuned_<study>`."""
    trial = best_trial(study)
    groups = {p.name for p in Path(CONF_DIR).iterdir() if p.is_dir()}
    body = experiment_config(trial.user_attrs["overrides"], groups)
    name = f"tuned_{info['study_name']}"
    values = ", ".join(f"{n}={v:.4g}" for n, v in zip(info["objective"], trial.values,
                                                      strict=True))
    header = (f"# @package _global_\n# Best trial {trial.number} of Optuna study "
              f"{info['study_name']!r} ({values}), written by `python -m multilift.report`.\n"
              f"# Use: python -m multilift.run +experiment={name}\n")
    experiment_dir.mkdir(parents=True, exist_ok=True)
    path = experiment_dir / f"{name}.yaml"
    path.write_text(header + yaml.safe_dump(body, sort_keys=False))
    return path


def study_report(study_dir: Path, experiment_dir: Path | None = None) -> list[Path]:
    """Write <study>/report/ (tables and plots); with experiment_dir, also the best trial's
    experiment config there (e.g. EXPERIMENT_DIR, the package's tracked configs)."""
    study_dir = Path(study_dir)
    info = read_study_file(study_dir)
    study = optuna.load_study(study_name=info["study_name"], storage=info["storage"])
    objective, directions = info["objective"], info["directions"]
    out = study_dir / REPORT_DIR
    out.mkdir(parents=True, exist_ok=True)
    table = trials_table(study, objective)
    best = best_trials(study, table, objective)
    table.to_csv(out / "trials.csv", index=False)
    best.to_csv(out / "best_trials.csv", index=False)
    states = table["state"].value_counts().to_dict()
    hardware = ", ".join(trial_hardware(study_dir, table)) or "hardware not recorded"
    title = (f"study {info['study_name']!r}: {len(table)} trials (" + ", ".join(
        f"{n} {s.lower()}" for s, n in sorted(states.items())) + f") on {hardware}")
    (out / "best_trials.md").write_text(f"# Best trials, {title}\n\nObjective: " + ", ".join(
        f"{n} ({d})" for n, d in zip(objective, directions, strict=True)) + "\n\n"
        + _markdown(best) + "\n")
    paths = [out / "trials.csv", out / "best_trials.csv", out / "best_trials.md",
             history_plot(table, objective, directions, out / "history.png", title)]
    imp = importances(study, objective)
    if imp is not None:
        # Rounded: PED-ANOVA's sums differ at 1e-16 between runs; the file must not.
        imp.round(IMPORTANCE_DECIMALS).to_csv(out / "importance.csv")
        paths += [out / "importance.csv", importance_plot(imp, out / "importance.png", title)]
    if experiment_dir is not None and not best.empty:
        paths.append(write_experiment(study, info, experiment_dir))
    return paths
