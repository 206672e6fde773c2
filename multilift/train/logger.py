"""Training outputs: metrics.csv, TensorBoard events (run_dir/tb), optionally Weights & Biases
(run_dir/wandb), and a tqdm progress bar."""

import csv
import json
import math
import secrets
from pathlib import Path

from tensorboardX import SummaryWriter
from tqdm import tqdm

from multilift.train.run_folder import METRICS_FILE, SUMMARY_FILE, TB_DIR

ITERATION = "charts/iteration"
ENV_STEPS = "charts/env_steps"
SPS = "charts/sps"
WALL_TIME = "charts/wall_time_s"
EPISODE_RETURN = "episode/return"
EPISODE_LENGTH = "episode/length"
EPISODE_COUNT = "episode/count"
HELD_OUT_PREFIX = "eval/"  # the held-out evaluation's columns (periodic rows, the summary)

# Fixed column order; env terms (reward/<term>, termination/<cause>) follow, sorted by name.
FIXED_METRICS = (
    ITERATION, ENV_STEPS, SPS, WALL_TIME,
    EPISODE_RETURN, EPISODE_LENGTH, EPISODE_COUNT, "rollout/reward",
    "losses/policy", "losses/value", "losses/entropy", "losses/approx_kl",
    "losses/clip_fraction", "losses/grad_norm_actor", "losses/grad_norm_critic",
    "losses/explained_variance", "policy/action_std",
)
# Columns that measure the machine, not the run: they differ between identical runs.
TIMING_METRICS = (SPS, WALL_TIME)

WANDB_ID_FILE = "wandb_id.txt"  # a resumed run continues the same W&B run


def _format(value: float | None) -> str:
    if value is None:
        return ""
    return str(value) if isinstance(value, int) else repr(float(value))


def _parse(text: str) -> float | None:
    return None if text == "" else float(text)


def _finite(metrics: dict[str, float | None]) -> dict[str, float]:
    return {k: v for k, v in metrics.items() if v is not None and math.isfinite(v)}


class WandbWriter:
    """Weights & Biases run of one run folder: each metrics row at its iteration."""

    def __init__(self, run_dir: Path, mode: str, project: str, config: dict):
        """mode "offline" (files under run_dir/wandb, `wandb sync` later) or "online"."""
        import wandb

        id_file = Path(run_dir) / WANDB_ID_FILE
        run_id = id_file.read_text().strip() if id_file.exists() else secrets.token_hex(4)
        id_file.write_text(run_id + "\n")
        self.run = wandb.init(project=project, dir=str(run_dir), mode=mode, id=run_id,
                              resume="allow", name=Path(run_dir).name, config=config,
                              settings=wandb.Settings(console="off", silent=True))

    def log(self, metrics: dict[str, float | None], step: int) -> None:
        """Log the finite values of one row at `step` (the iteration)."""
        self.run.log(_finite(metrics), step=step)

    def close(self) -> None:
        """Finish the run (offline: flush its files)."""
        self.run.finish()


class MetricsLogger:
    """Appends one row per logged iteration to metrics.csv and mirrors it to TensorBoard."""

    def __init__(self, run_dir: Path, total_steps: int, resume_from: int | None = None,
                 progress: bool = True, wandb: WandbWriter | None = None):
        """Start fresh, or (resume_from = iteration of the checkpoint) keep rows up to it;
        `wandb` also receives every row. A run that finished at resume_from and trains on
        keeps its final held-out evaluation (summary.json, which the new end replaces) in that
        iteration's row, as a periodic evaluation."""
        self.path = Path(run_dir) / METRICS_FILE
        self.columns: list[str] | None = None
        self.last: dict[str, float | None] = {}
        self.last_defined: dict[str, float] = {}  # per column, its latest non-empty value
        start_steps = 0
        kept: dict[str, float] = {}  # the final evaluation moved into the resume row
        if resume_from is not None and self.path.exists():
            with self.path.open(newline="") as f:
                reader = csv.DictReader(f)
                self.columns = list(reader.fieldnames or []) or None
                rows = [r for r in reader if int(float(r[ITERATION])) <= resume_from]
            if rows and int(float(rows[-1][ITERATION])) == resume_from:
                kept = self._keep_final_evaluation(Path(run_dir) / SUMMARY_FILE, rows[-1])
            self._rewrite(rows)
            for row in rows:
                self.last_defined.update({k: _parse(v) for k, v in row.items() if v != ""})
            if rows:
                self.last = {k: _parse(v) for k, v in rows[-1].items()}
                start_steps = int(self.last[ENV_STEPS])
        elif self.path.exists():
            self.path.unlink()
        self.wandb = wandb
        purge = None if resume_from is None else resume_from + 1
        self.writer = SummaryWriter(str(Path(run_dir) / TB_DIR), purge_step=purge)
        for name, value in _finite(kept).items():
            self.writer.add_scalar(name, value, global_step=resume_from)
        self.bar = tqdm(total=total_steps, initial=start_steps, unit="step", unit_scale=True,
                        disable=not progress, dynamic_ncols=True)

    def _keep_final_evaluation(self, summary_path: Path, row: dict) -> dict[str, float]:
        """Fill row's empty held-out columns from the summary of the run that ended at row's
        iteration (nothing if the summary is of another iteration, or absent); returns what
        it filled."""
        if not summary_path.exists():
            return {}
        summary = json.loads(summary_path.read_text())
        if int(summary.get(ITERATION, -1)) != int(float(row[ITERATION])):
            return {}
        held_out = {k: float(v) for k, v in summary.items()
                    if k.startswith(HELD_OUT_PREFIX) and not row.get(k)}
        self._widen(held_out)
        row.update({k: _format(v) for k, v in held_out.items()})
        return held_out

    def _widen(self, keys) -> None:
        """Append the keys the columns lack, sorted by name (metrics.csv is rewritten after)."""
        self.columns = list(self.columns or []) + sorted(set(keys) - set(self.columns or []))

    def _rewrite(self, rows: list[dict]) -> None:
        with self.path.open("w", newline="") as f:
            if self.columns:
                writer = csv.DictWriter(f, fieldnames=self.columns)
                writer.writeheader()
                writer.writerows(rows)

    def log(self, metrics: dict[str, float | None]) -> None:
        """Write one row (None = no value this iteration, e.g. no episode ended)."""
        if self.columns is None:
            extra = sorted(k for k in metrics if k not in FIXED_METRICS)
            self.columns = [k for k in FIXED_METRICS if k in metrics] + extra
            self._rewrite([])
        elif set(metrics) - set(self.columns):  # e.g. the first periodic evaluation: widen
            with self.path.open(newline="") as f:
                rows = list(csv.DictReader(f))
            self._widen(metrics)
            self._rewrite(rows)
        with self.path.open("a", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=self.columns, extrasaction="ignore")
            writer.writerow({k: _format(metrics.get(k)) for k in self.columns})
        step = int(metrics[ITERATION])
        for name, value in _finite(metrics).items():
            self.writer.add_scalar(name, value, global_step=step)
        if self.wandb is not None:
            self.wandb.log(metrics, step)
        self.last = dict(metrics)
        self.last_defined.update({k: v for k, v in metrics.items() if v is not None})

    def progress(self, env_steps: int, sps: float, episode_return: float | None) -> None:
        """Advance the bar to env_steps and show throughput and the latest return."""
        self.bar.update(env_steps - self.bar.n)
        postfix = {"sps": f"{sps:,.0f}"}
        if episode_return is not None:
            postfix["return"] = f"{episode_return:.3g}"
        self.bar.set_postfix(postfix, refresh=False)

    def close(self) -> None:
        """Flush and close the TensorBoard writer, the W&B run and the bar."""
        self.writer.close()
        if self.wandb is not None:
            self.wandb.close()
        self.bar.close()
