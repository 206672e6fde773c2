"""Learning curves from a run folder's metrics.csv (pandas + matplotlib only, no JAX)."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

CURVE_COLUMNS = ("charts/env_steps", "episode/return", "episode/length", "reward/pos",
                 "reward/ori", "charts/sps")


def hardware_of(run_dir: Path) -> str:
    """The hardware a run names in hardware.txt, or 'hardware not recorded'."""
    path = Path(run_dir) / "hardware.txt"
    return path.read_text().strip() if path.exists() else "hardware not recorded"


def learning_curve(run_dir: Path) -> tuple[Path, Path]:
    """Write learning_curve.csv and learning_curve.png into run_dir; return their paths."""
    run_dir = Path(run_dir)
    metrics = pd.read_csv(run_dir / "metrics.csv")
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
    fig.suptitle(f"{run_dir.name} — {hardware_of(run_dir)}", fontsize=10)
    fig.tight_layout()
    fig.savefig(png_path, dpi=120)
    plt.close(fig)
    return csv_path, png_path
