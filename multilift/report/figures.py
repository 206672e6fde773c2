"""The paper's ablation figures from sweep data (matplotlib only); each names its hardware.

Every figure function takes a `FigureData` and returns the paths it wrote (none when the sweep
holds no data for it); `FIGURES` is the registry the ablation reports pick from.
"""

import dataclasses
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from multilift.counts import counted  # noqa: E402
from multilift.eval import metrics as m  # noqa: E402
from multilift.report import results  # noqa: E402
from multilift.report.intervals import t_interval  # noqa: E402
from multilift.report.titles import fitted  # noqa: E402

ERROR_PANELS = (("pos_err_m", "position error (m)"), ("att_err_deg", "attitude error (deg)"))


@dataclasses.dataclass(frozen=True)
class FigureData:
    """What a figure needs: the cell rows, their order and label, the hardware line, a folder."""

    rows: pd.DataFrame  # results.cell_rows
    order: tuple[str, ...]  # cell values, in the order drawn
    axis: str  # what the cells vary, e.g. "action space"
    title: str  # ablation name, hardware and commands, shown on every figure
    out: Path

    @property
    def scenarios(self) -> list[str]:
        return results.scenarios_of(self.rows)


def _save(fig, path: Path, title: str) -> Path:
    fig.suptitle(fitted(title, fig.get_figwidth()), fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def pooled_series(series: pd.DataFrame, name: str) -> pd.DataFrame:
    """Mean and std over every flying repetition of every seed, per time: t_s, mean, std, alive.

    Pools the per-seed means and stds of `name` weighted by their alive counts (exact for
    population statistics); `alive` is the flying fraction of all repetitions.
    """
    n = series["alive"]
    mean, std = series[f"{name}_mean"].fillna(0.0), series[f"{name}_std"].fillna(0.0)
    parts = series.assign(w=n, wm=n * mean, wq=n * (std**2 + mean**2)).groupby("t_s")
    total = parts["w"].sum()
    with np.errstate(invalid="ignore", divide="ignore"):
        mu = parts["wm"].sum() / total
        var = (parts["wq"].sum() / total - mu**2).clip(lower=0.0)
    alive = total / parts["repetitions"].sum()
    return pd.DataFrame({"mean": mu, "std": np.sqrt(var), "alive": alive}).reset_index()


def _error_panels(axes, series: pd.DataFrame, order, label) -> None:
    """Position and attitude error (mean ± std band) and flying fraction vs time, per cell."""
    for i, cell in enumerate(order):
        one = series[series["cell"] == cell]
        if one.empty:
            continue
        for ax, (name, _) in zip(axes, ERROR_PANELS, strict=False):
            p = pooled_series(one, name)
            ax.plot(p["t_s"], p["mean"], color=f"C{i}", label=f"{label} {cell}")
            ax.fill_between(p["t_s"], p["mean"] - p["std"], p["mean"] + p["std"],
                            color=f"C{i}", alpha=0.2)
        if len(axes) > len(ERROR_PANELS):
            axes[-1].plot(p["t_s"], 100 * p["alive"], color=f"C{i}")
    for ax, (_, ylabel) in zip(axes, ERROR_PANELS, strict=False):
        ax.set_ylabel(ylabel)
    if len(axes) > len(ERROR_PANELS):
        axes[-1].set_ylabel("repetitions still flying (%)")
        axes[-1].set_ylim(-5, 105)
    for ax in axes:
        ax.set_xlabel("time (s)")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)


def training_curves(data: FigureData) -> list[Path]:
    """Episode return and length vs env steps: mean over seeds, band ± std over seeds."""
    curves = results.learning_curves(data.rows)
    if curves.empty:
        return []
    fig, axes = plt.subplots(1, 2, figsize=(12, 4))
    team = results.TEAM_RETURN in curves and curves[results.TEAM_RETURN].notna().all()
    # The paper's scale: the authors' skrl logging sums the agents' rewards.
    panels = (((results.TEAM_RETURN, "episode return, sum over the N agents\n(the paper's scale)")
               if team
               else ("episode/return", "episode return (one agent's)")),
              ("episode/length", "episode length (steps)"))
    for i, cell in enumerate(data.order):
        one = curves[curves["cell"] == cell]
        for ax, (col, ylabel) in zip(axes, panels, strict=True):
            if one.empty or col not in one:
                continue
            seeds = one.pivot_table(index="charts/env_steps", columns="seed", values=col)
            seeds = seeds.rolling(5, min_periods=1).mean()
            mean, std = seeds.mean(axis=1), seeds.std(axis=1, ddof=0)
            x = seeds.index.to_numpy() / 1e6
            label = f"{data.axis} {cell} ({counted(seeds.shape[1], 'seed')})"
            ax.plot(x, mean, color=f"C{i}", label=label)
            ax.fill_between(x, mean - std, mean + std, color=f"C{i}", alpha=0.2)
            ax.set_ylabel(ylabel)
    for ax in axes:
        ax.set_xlabel("env steps (M)")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    return [_save(fig, data.out / "training_curves.png", data.title)]


def error_vs_time(data: FigureData) -> list[Path]:
    """Per scenario (but the figure eight): errors and flying fraction vs time, per cell."""
    written = []
    for scenario in data.scenarios:
        series = results.scenario_series(data.rows, scenario)
        if scenario == "figure_eight" or series.empty:
            continue
        fig, axes = plt.subplots(1, 3, figsize=(15, 3.8))
        _error_panels(axes, series, data.order, data.axis)
        roll = results.failure_roll(data.rows, scenario)
        if roll is not None:  # a level goal: the error of a load at rest, the failed MAV
            # hanging free (less where it stands on the floor, more or less while it swings)
            axes[1].axhline(roll, color="0.3", ls="--", lw=1,
                            label=f"at rest, failed MAV hanging ({roll:.1f} deg)")
            axes[1].legend(fontsize=8)
        path = data.out / f"error_vs_time_{scenario}.png"
        written.append(_save(fig, path, f"{scenario} — {data.title}"))
    return written


def figure_eight(data: FigureData) -> list[Path]:
    """Top view of the reference and of each cell's load path (first seed, repetition 0),
    beside the position error vs time."""
    series = results.scenario_series(data.rows, "figure_eight")
    if series.empty:
        return []
    fig, (top, err) = plt.subplots(1, 2, figsize=(12, 4.8), width_ratios=(1, 1.4))
    first = series[series["seed"] == series["seed"].min()]
    ref = first[first["cell"] == first["cell"].iloc[0]]
    top.plot(ref["goal_x_m"], ref["goal_y_m"], "k--", lw=1.2, label="reference")
    for i, cell in enumerate(data.order):
        one = first[first["cell"] == cell]
        if not one.empty:
            top.plot(one["load_x_m"], one["load_y_m"], color=f"C{i}", label=f"{data.axis} {cell}")
    top.set_xlabel("x (m)")
    top.set_ylabel("y (m)")
    top.set_aspect("equal", adjustable="datalim")
    top.grid(alpha=0.3)
    top.legend(fontsize=8)
    _error_panels([err], series, data.order, data.axis)
    return [_save(fig, data.out / "figure_eight.png", f"figure eight — {data.title}")]


def seed_bars(runs: pd.DataFrame, metric: str, order) -> pd.DataFrame:
    """Per cell (in `order`, those with data): the mean over seeds of each seed's mean over
    its repetitions, its 95 % t-interval over seeds (low, high; NaN with one seed), n seeds and
    the seed means themselves (`seeds`, a list)."""
    means = runs.groupby(["cell", "seed"])[metric].mean().dropna()
    out = []
    for cell in order:
        if cell not in means.index.get_level_values("cell"):
            continue
        seeds = means.loc[cell].to_numpy(float)
        found = t_interval(seeds)
        out.append({"cell": cell, "mean": found.estimate, "low": found.low, "high": found.high,
                    "n": seeds.size, "seeds": list(seeds)})
    return pd.DataFrame(out, columns=["cell", "mean", "low", "high", "n", "seeds"])


def test_reward(data: FigureData) -> list[Path]:
    """Bar chart of the test-time return (random goals under the preset): the mean over seeds
    of their mean over repetitions, its 95 % t-interval over seeds and each seed as a dot."""
    runs = results.eval_runs(data.rows, "random_goals")
    if runs.empty or m.RETURN not in runs:
        return []
    bars = seed_bars(runs, m.RETURN, data.order)
    if bars.empty:
        return []
    x = np.arange(len(bars))
    fig, ax = plt.subplots(figsize=(1.4 * len(bars) + 3, 3.8))
    whiskers = np.stack([bars["mean"] - bars["low"], bars["high"] - bars["mean"]])
    ax.bar(x, bars["mean"], yerr=np.nan_to_num(whiskers), capsize=4, alpha=0.8,
           color=[f"C{i}" for i in x])
    for i, seeds in zip(x, bars["seeds"], strict=True):
        ax.plot(np.full(len(seeds), i), seeds, "k.", ms=6)
    ticks = zip(bars["cell"], bars["n"], strict=True)
    ax.set_xticks(x, [f"{data.axis} {c}\n({counted(n, 'seed')})" for c, n in ticks])
    ax.set_ylabel("test-time return, one agent's\n(random goals)")
    ax.set_title("bars: mean over seeds; whiskers: 95 % t-interval over seeds; dots: seeds",
                 fontsize=8)
    ax.grid(alpha=0.3, axis="y")
    return [_save(fig, data.out / "test_reward.png", data.title)]


FIGURES = {"training_curves": training_curves, "error_vs_time": error_vs_time,
           "figure_eight": figure_eight, "test_reward": test_reward}
