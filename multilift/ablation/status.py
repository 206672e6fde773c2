"""Sweep progress (`cell k of n` as each cell starts) and the end-of-sweep status: one line per
cell folder (Hydra callback; reads files only)."""

from pathlib import Path

from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.experimental.callback import Callback
from omegaconf import OmegaConf

from multilift.ablation.config import SWEEP_GROUPS
from multilift.console import say
from multilift.eval import metrics as m
from multilift.pipeline import layout

STATUS_FILE = "status.txt"


def _scores(cell_dir: Path, preset: str, scenarios) -> str:
    parts = []
    for scenario in scenarios:
        s = layout.read_json(layout.eval_dir(cell_dir, preset, scenario) / layout.SUMMARY_FILE)
        if s is not None:
            parts.append(f"{scenario} {s[m.POS_RMSE]:.2f} m / {s[m.ATT_RMSE]:.1f} deg, "
                         f"crash {100 * s[m.CRASHED]:.0f} %")
    return "; ".join(parts)


def cell_line(cell_dir: Path) -> tuple[str, str]:
    """(state, `<folder>  <state>  <details>  (last: <outcome>)`) of one cell folder."""
    cell_dir = Path(cell_dir)
    info = layout.read_json(cell_dir / layout.CELL_FILE) or {}
    preset, scenarios = info.get("eval") or "", info.get("scenarios") or []
    state = layout.cell_state(cell_dir, preset, scenarios)
    if state == layout.FAILED:
        failure = layout.read_json(cell_dir / layout.FAILED_FILE)
        detail = f"at {failure['stage']}: {failure['type']}: {failure['error']}".splitlines()[0]
    elif state == layout.INTERRUPTED:
        it = layout.latest_checkpoint(cell_dir)
        detail = f"resumes from iteration {it}" if it is not None else "restarts (no checkpoint)"
        if (cell_dir / layout.SUMMARY_FILE).exists():
            detail += "; trained before, but its policy is not here to evaluate"
    else:
        summary = layout.read_json(cell_dir / layout.SUMMARY_FILE) or {}
        detail = f"{summary.get('env_steps', 0):,} env steps"
        scores = _scores(cell_dir, preset, scenarios)
        detail += f" | {scores}" if scores else ""
        missing = layout.missing_scenarios(cell_dir, preset, scenarios)
        detail += f" | not evaluated: {', '.join(missing)}" if missing else ""
    return state, f"{cell_dir.name:<40} {state:<11} {detail}  (last: {info.get('outcome', '?')})"


def status_lines(sweep_dir: Path) -> list[str]:
    """One line per cell folder of the sweep, then a count per state."""
    cells = layout.find_cells(sweep_dir)
    states, lines = zip(*(cell_line(c) for c in cells), strict=True) if cells else ((), ())
    counts = ", ".join(f"{states.count(s)} {s}" for s in dict.fromkeys(states))
    return [*lines, f"{len(cells)} cells in {sweep_dir}: {counts or 'none'}"]


def sweep_size(params: dict[str, str], task_overrides: list[str]) -> int:
    """Jobs of a basic sweep: the product of each swept key's value count (a key on the command
    line replaces the same key of `hydra.sweeper.params`)."""
    merged = {k.lstrip("+~"): f"{k}={v}" for k, v in params.items()}
    merged.update({o.split("=", 1)[0].lstrip("+~"): o for o in task_overrides})
    total = 1
    for override in OverridesParser.create().parse_overrides(list(merged.values())):
        if override.is_sweep_override():
            total *= len(list(override.sweep_string_iterator()))
    return total


def job_seeds(config) -> str:
    """`seeds 0-2` of a job that trains `ablation.seeds` seeds together (multilift.ablation.cell),
    else `seed=<s>`."""
    seeds = OmegaConf.select(config, "ablation.seeds", default=None)
    if isinstance(seeds, int) and not isinstance(seeds, bool):
        return "seed 0" if seeds == 1 else f"seeds 0-{seeds - 1}"
    return f"seed={config.get('seed')}"


def rename_old_cells(sweep_dir: Path) -> None:
    """Give cell folders named with a train preset (`...,train=tiny,seed=0`, before presets
    stopped naming cells) today's name, so that a rerun continues them; SystemExit where both
    names exist."""
    for old, new in layout.renamed_cells(sweep_dir, SWEEP_GROUPS).items():
        if new.exists():
            raise SystemExit(
                f"[multilift.ablation] {sweep_dir} holds {old.name!r} and {new.name!r}: the "
                "same cell since train presets name no cell folder; move one of them out of "
                "the sweep folder")
        old.rename(new)
        say(f"[multilift.ablation] renamed {old.name} -> {new.name} (train presets name no "
            "cell folder)")


class SweepStatus(Callback):
    """Say `cell k of n` as each cell (a job: one configuration, its seeds together) starts;
    print (and write to <sweep>/status.txt) the status of every cell when the sweep ends; then
    exit non-zero naming the failed cells, if any (a job script or Slurm notices)."""

    total: int | None = None  # known where the sweep started in this process (basic launcher)

    def on_multirun_start(self, config, **kwargs) -> None:
        rename_old_cells(Path(config.hydra.sweep.dir))
        self.total = sweep_size(dict(config.hydra.sweeper.get("params") or {}),
                                list(config.hydra.overrides.task))

    def on_job_start(self, config, **kwargs) -> None:
        of = f" of {self.total}" if self.total else ""
        cell = config.hydra.job.override_dirname or "defaults"
        say(f"[multilift.ablation] cell {config.hydra.job.num + 1}{of}: {cell}, "
            f"{job_seeds(config)}")

    def on_multirun_end(self, config, **kwargs) -> None:
        sweep_dir = Path(config.hydra.sweep.dir)
        lines = status_lines(sweep_dir)
        if sweep_dir.is_dir():
            (sweep_dir / STATUS_FILE).write_text("\n".join(lines) + "\n")
        say("[multilift.ablation] sweep status\n" + "\n".join(lines))
        cells = layout.find_cells(sweep_dir)
        failed = [c.name for c in cells if cell_line(c)[0] == layout.FAILED]
        if failed:
            raise SystemExit(f"[multilift.ablation] {len(failed)} of {len(cells)} cells in "
                             f"{sweep_dir} failed (the others ran): {', '.join(failed)}; see "
                             f"{sweep_dir / STATUS_FILE}")
