"""Time-series figures of one scenario (matplotlib only)."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from multilift.eval.metrics import attitude_error_deg, position_error  # noqa: E402


def plot_scenario(series: dict, path: Path, title: str) -> None:
    """Load position vs reference (repetition 0) and the errors of every repetition."""
    t = series["t"]
    fig, axes = plt.subplots(1, 3, figsize=(14, 3.8))
    for i, name in enumerate("xyz"):
        axes[0].plot(t, series["load_pos"][0, :, i], color=f"C{i}", label=f"load {name}")
        axes[0].plot(t, series["goal_pos"][0, :, i], color=f"C{i}", ls="--", lw=1)
    axes[0].set_ylabel("position (m); dashed: reference")
    axes[0].legend(fontsize=8)
    for r in range(series["load_pos"].shape[0]):
        alive = series["alive"][r] > 0
        pos = np.where(alive, position_error(series["load_pos"][r], series["goal_pos"][r]), np.nan)
        att = np.where(alive, attitude_error_deg(series["load_quat"][r], series["goal_quat"][r]),
                       np.nan)
        axes[1].plot(t, pos, color="C0", alpha=0.5, lw=1)
        axes[2].plot(t, att, color="C3", alpha=0.5, lw=1)
    axes[1].set_ylabel("position error (m)")
    axes[2].set_ylabel("attitude error (deg)")
    for ax in axes:
        ax.set_xlabel("time (s)")
        ax.grid(alpha=0.3)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
