"""Learning curves from a run folder's metrics.csv (pandas + matplotlib only, no JAX)."""

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from multilift.pipeline.layout import (  # noqa: E402
    COMMAND_FILE,
    HARDWARE_FILE,
    METRICS_FILE,
    SUMMARY_FILE,
)
from multilift.report.csv_files import read_csv  # noqa: E402
from multilift.report.titles import fitted  # noqa: E402

CURVE_COLUMNS = ("charts/env_steps", "episode/return", "episode/length", "reward/pos",
                 "reward/ori", "charts/sps")


def hardware_of(run_dir: Path) -> str:
    """The hardware a run names in hardware.txt, or 'hardware not recorded'."""
    path = Path(run_dir) / HARDWARE_FILE
    return path.read_text().strip() if path.exists() else "hardware not recorded"


def commands_of(run_dir: Path) -> str:
    """The launches of a run (command.txt, one line each) joined by '; ', or 'command not
    recorded'."""
    path = Path(run_dir) / COMMAND_FILE
    text = path.read_text() if path.exists() else ""
    lines = [line for line in text.splitlines() if line.strip()]
    return "; ".join(f"`{line}`" for line in lines) or "command not recorded"


def learning_curve(run_dir: Path) -> tuple[Path, Path]:
    """Write learning_curve.csv and learning_curve.png into run_dir; return their paths."""
    run_dir = Path(run_dir)
    metrics = read_csv(run_dir / METRICS_FILE)
    curve = metrics[[c for c in CURVE_COLUMNS if c in metrics]]
    csv_path, png_path = run_dir / "learning_curve.csv", run_dir / "learning_curve.png"
    curve.to_csv(csv_path, index=False)
    steps = curve["charts/env_steps"] / 1e6
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    panels = (("episode/return", "episode return"), ("episode/length", "episode length (steps)"),
              ("reward/pos", "position reward per step"))
    for ax, (col, label) in zip(axes, panels, strict=True):
        if col in curve:
            ax.plot(steps, curve[col], lw=0.8, alpha=0.4, color="C0")
            ax.plot(steps, curve[col].rolling(10, min_periods=1).mean(), lw=1.8, color="C0")
        ax.set_xlabel("env steps (M)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    fig.suptitle(fitted(f"{run_dir.name} — {hardware_of(run_dir)}\n{commands_of(run_dir)}",
                        fig.get_figwidth(), points=10), fontsize=10)
    fig.tight_layout()
    fig.savefig(png_path, dpi=120)
    plt.close(fig)
    return csv_path, png_path


COMPARED = (("episode/return", "episode return (training)"),
            ("eval/final_pos_err_m", "held-out median final position error (m)"),
            ("eval/final_att_err_deg", "held-out median final attitude error (deg)"))


def run_labels(names: list[str]) -> list[str]:
    """The folder names without the comma-separated parts every one of them shares, so that
    sweep cells (`a=x,b=y,seed=0`) are told apart by what differs; a name left empty (or a
    single name) stays whole."""
    parts = [name.split(",") for name in names]
    shared = set.intersection(*map(set, parts)) if len(parts) > 1 else set()
    return [",".join(p for p in ps if p not in shared) or name
            for name, ps in zip(names, parts, strict=True)]


def compare_curves(run_dirs: list[Path], out_png: Path) -> tuple[Path, Path]:
    """One figure (and its CSV) of several runs against env steps: training return and, where
    logged (`evaluation.every`), the periodic held-out errors. Each run is labelled with what
    differs between the folder names (`run_labels`) and its hardware; the CSV keeps the whole
    folder names. Returns (csv, png)."""
    out_png = Path(out_png)
    frames = []
    for run_dir in map(Path, run_dirs):
        metrics = read_csv(run_dir / METRICS_FILE)
        summary = run_dir / SUMMARY_FILE
        if summary.exists():  # the final policy's evaluation is in the summary, not the rows
            final = json.loads(summary.read_text())
            point = {k: final[k] for k, _ in COMPARED[1:] if k in final}
            if point:
                point["charts/env_steps"] = final["env_steps"]
                point["charts/wall_time_s"] = final.get("wall_time_s")
                metrics = pd.concat([metrics, pd.DataFrame([point])], ignore_index=True)
        cols = ["charts/env_steps", "charts/wall_time_s", *(c for c, _ in COMPARED if c in metrics)]
        frames.append(metrics[cols].assign(run=run_dir.name, hardware=hardware_of(run_dir)))
    table = pd.concat(frames, ignore_index=True)
    csv_path = out_png.with_suffix(".csv")
    out_png.parent.mkdir(parents=True, exist_ok=True)
    table.to_csv(csv_path, index=False)
    fig, axes = plt.subplots(1, len(COMPARED), figsize=(5 * len(COMPARED), 3.8))
    groups = list(table.groupby("run", sort=False))
    labels = run_labels([name for name, _ in groups])
    for i, ((_, frame), short) in enumerate(zip(groups, labels, strict=True)):
        label = f"{short} ({frame['hardware'].iloc[0].split(',')[0]})"
        steps = frame["charts/env_steps"] / 1e6
        for ax, (col, ylabel) in zip(axes, COMPARED, strict=True):
            values = frame[col] if col in frame else None
            if values is None or values.isna().all():
                continue
            if col == "episode/return":
                ax.plot(steps, values.rolling(10, min_periods=1).mean(), color=f"C{i}",
                        label=label)
            else:
                kept = values.notna()
                ax.plot(steps[kept], values[kept], "o-", color=f"C{i}", label=label)
            ax.set_xlabel("env steps (M)")
            ax.set_ylabel(ylabel, fontsize=9)
            ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out_png, dpi=120)
    plt.close(fig)
    return csv_path, out_png
