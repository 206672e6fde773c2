"""Report of an Optuna study folder: best trials, history, importances, the best config.

Reads the study through its storage (study.json names it); pandas, matplotlib and Optuna only,
no JAX. The figures are Optuna's own (optuna.visualization.matplotlib). Parameter importances
use Optuna's PED-ANOVA evaluator, which needs no scikit-learn (Optuna's default fANOVA
evaluator does).
"""

import contextlib
import math
import re
import warnings
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import optuna  # noqa: E402
import pandas as pd  # noqa: E402
import yaml  # noqa: E402
from optuna.visualization.matplotlib import (  # noqa: E402
    plot_optimization_history,
    plot_param_importances,
)

from multilift.markdown import frame_table  # noqa: E402
from multilift.pipeline.layout import CONF_DIR, HARDWARE_FILE  # noqa: E402
from multilift.report.curves import hardware_of  # noqa: E402
from multilift.report.titles import fitted  # noqa: E402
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


def trial_hardware(study_dir: Path, table: pd.DataFrame) -> list[str]:
    """The machines the trials ran on (each trial folder's hardware.txt), first-seen order.

    A trial's run_dir is where it ran; its folder is looked up by name under study_dir, so a
    study copied off the machine it ran on still names that machine."""
    names = [Path(d).name for d in table["run_dir"] if d]
    return list(dict.fromkeys(line for n in names if (study_dir / n / HARDWARE_FILE).exists()
                              for line in hardware_of(study_dir / n).splitlines()))


def _signed_target(study: optuna.Study, i: int):
    """Objective i as an importance target, negated where maximised (PED-ANOVA ranks what it
    takes to reach *low* targets)."""
    sign = 1.0 if study.directions[i] == optuna.study.StudyDirection.MINIMIZE else -1.0
    return lambda t: sign * t.values[i]


def figure_name(stem: str, objective: list[str], name: str) -> str:
    """`<stem>.png` of a single-objective study, else `<stem>_<objective>.png` per objective."""
    if len(objective) == 1:
        return f"{stem}.png"
    return f"{stem}_{re.sub(r'[^0-9A-Za-z]+', '_', name).strip('_')}.png"


def _save_optuna(ax, path: Path, title: str) -> Path:
    """Save an Optuna figure under the study's title (in place of Optuna's own)."""
    for loc in ("left", "right"):
        ax.set_title("", loc=loc)
    width_in = ax.figure.get_figwidth() * ax.get_position().width
    ax.set_title(fitted(title, width_in, points=10), fontsize=10)
    ax.figure.savefig(path, dpi=120, bbox_inches="tight")  # Optuna's legend sits outside
    plt.close(ax.figure)
    return path


def history_plots(study: optuna.Study, objective: list[str], out: Path, title: str
                  ) -> list[Path]:
    """Optuna's optimization history of each objective: every trial and, of a single-objective
    study, the best value so far (Optuna draws none for one objective of several)."""
    paths = []
    for i, name in enumerate(objective):
        target = None if len(objective) == 1 else (lambda t, i=i: t.values[i])
        direction = study.directions[i].name.lower()
        with _optuna_quiet():
            ax = plot_optimization_history(study, target=target,
                                           target_name=f"{name} ({direction})")
        paths.append(_save_optuna(ax, out / figure_name("history", objective, name), title))
    return paths


@contextlib.contextmanager
def _optuna_quiet():
    """Without the warnings Optuna gives on every call: optuna.visualization.matplotlib is
    experimental; PED-ANOVA ranks low targets (_signed_target negates maximised ones)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        warnings.filterwarnings("ignore", "PedAnovaImportanceEvaluator computes the importan")
        yield


IMPORTANCE_DECIMALS = 6


def importances(study: optuna.Study, objective: list[str]) -> pd.DataFrame | None:
    """PED-ANOVA importance of each parameter per objective (None: too few completed trials)."""
    done = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
    if len(done) < MIN_TRIALS_FOR_IMPORTANCE:
        return None
    evaluator = optuna.importance.PedAnovaImportanceEvaluator()
    with _optuna_quiet():
        columns = {name: optuna.importance.get_param_importances(
            study, evaluator=evaluator, target=_signed_target(study, i))
            for i, name in enumerate(objective)}
    return pd.DataFrame(columns).rename_axis("param")


def importance_plots(study: optuna.Study, objective: list[str], out: Path, title: str
                     ) -> list[Path]:
    """Optuna's bars of the PED-ANOVA importances of each objective (those of importances())."""
    paths = []
    for i, name in enumerate(objective):
        with _optuna_quiet():
            ax = plot_param_importances(
                study, evaluator=optuna.importance.PedAnovaImportanceEvaluator(),
                target=_signed_target(study, i), target_name=name)
        paths.append(_save_optuna(ax, out / figure_name("importance", objective, name), title))
    return paths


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
        + frame_table(best.drop(columns="run_dir", errors="ignore"), ".4g"))
    paths = [out / "trials.csv", out / "best_trials.csv", out / "best_trials.md",
             *history_plots(study, objective, out, title)]
    imp = importances(study, objective)
    if imp is not None:
        # Rounded: PED-ANOVA's sums differ at 1e-16 between runs; the file must not.
        imp.round(IMPORTANCE_DECIMALS).to_csv(out / "importance.csv")
        paths += [out / "importance.csv", *importance_plots(study, objective, out, title)]
    if experiment_dir is not None and not best.empty:
        paths.append(write_experiment(study, info, experiment_dir))
    return paths
