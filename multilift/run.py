"""Hydra entry point: `python -m multilift.run [group=option ...]` trains, evaluates, summarises.

A thin wrapper over `multilift.pipeline`: Hydra composes the config, the pipeline turns it into
typed configs (refusing a bad key by name before anything compiles) and trains the run, a seed
set (`seed=[0,1,2]`), an ablation cell (`+ablation=<name>`) or an Optuna trial
(`-m +tune=<study>`). Here a configuration error becomes an exit message, not a traceback.
"""

import logging
import sys
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

import multilift.quiet  # noqa: F401  (third-party start-up noise off, before jax loads)
from multilift.ablation.cell import SweepSettingsChanged, run_cell
from multilift.console import next_steps, say
from multilift.pipeline import seeds
from multilift.pipeline.config import configure
from multilift.pipeline.layout import CONF_DIR, SEED_FOLDER
from multilift.pipeline.training import train_run
from multilift.refusal import discard_refused_run_dir
from multilift.tune import register_sweeper_plugin
from multilift.tune.secrets import mask
from multilift.tune.trial import tuning_trial

register_sweeper_plugin()  # `-m +tune=<study>`: Optuna (conf/hydra/sweeper/optuna.yaml)


def launch_command() -> str:
    """This process's command line as command.txt records it (storage passwords masked)."""
    return mask(" ".join(["python -m multilift.run", *sys.argv[1:]]))


def _refuse(cfg: DictConfig, output_dir: Path, err: Exception):
    """Exit with the configuration error; a fresh run's folder holding only Hydra's records
    goes."""
    if not cfg.get("resume"):
        discard_refused_run_dir(output_dir)
    sys.exit(f"[multilift] configuration error: {err}")


def seed_set_main(cfg: DictConfig, output_dir: Path, overrides: list[str],
                  command: str) -> dict[int, dict | None]:
    """`seed=[...]` (or `resume=` of a seed set): train the set into <output>/seed=<s>/;
    exits with a message on a configuration error or when a seed failed (after the others
    finished)."""
    try:
        parent = Path(cfg.resume) if cfg.get("resume") else Path(output_dir)
        results = seeds.train_seed_set(cfg, parent, seeds.seeds_of(cfg), command, overrides)
    except ValueError as err:
        _refuse(cfg, output_dir, err)
    failed = [s for s, r in results.items() if r is None]
    if failed:
        sys.exit(f"[multilift] seed(s) {failed} diverged; see {parent}/seed=<s>/failed.json")
    if results:  # the first seed's folder stands for the others (seed=<s> siblings)
        say(next_steps(Path(parent) / SEED_FOLDER.format(min(results))))
    return results


@hydra.main(version_base="1.3", config_path=CONF_DIR, config_name="config")
def main(cfg: DictConfig) -> dict | list | None:
    """Hydra entry; configuration errors exit with the message, not a traceback.

    `+ablation=<name>` jobs run as ablation cells (multilift.ablation). In an Optuna trial
    (multilift.tune) a bad sampled configuration raises instead, so the study records the trial
    as failed and goes on; the trial reports training rows for pruning and returns its
    objective's metrics.
    """
    logging.getLogger("absl").setLevel(logging.WARNING)
    hydra_cfg = HydraConfig.get()
    output_dir = Path(hydra_cfg.runtime.output_dir)
    overrides, command = list(hydra_cfg.overrides.task), launch_command()
    if cfg.get("ablation") is not None:  # `+ablation=<name>`: a cell of an ablation sweep
        try:
            return run_cell(cfg, output_dir, command, overrides)
        except SweepSettingsChanged as err:
            sys.exit(str(err))
    if seeds.wanted(cfg):  # `seed=[0,1,2]`: one program, a run folder per seed
        return seed_set_main(cfg, output_dir, overrides, command)
    trial = tuning_trial()
    try:
        setup = configure(cfg, output_dir, overrides)
    except ValueError as err:
        if trial is not None:
            raise
        _refuse(cfg, output_dir, err)
    summary = train_run(setup, command, on_log=trial.report if trial else None)
    return trial.metrics(setup.run_dir, summary) if trial else summary


def stopped_message(err: KeyboardInterrupt) -> str:
    """The line a run stopped by SIGINT ends with (multilift.train.stop): after a checkpointed
    iteration or an ablation cell's evaluation (the first Ctrl-C, or a recipe's time limit),
    or at once (the second)."""
    how = str(err) or "interrupted at once; a resume goes on from the last checkpoint"
    return (f"[multilift] {how}. To go on: the same command for an ablation sweep, "
            "`resume=<run folder>` for a run or a seed set.")


def cli() -> None:
    """`python -m multilift.run`: `main`, where a stop by SIGINT ends with `stopped_message`
    and exit status 130 (128 + SIGINT, as a shell reports Ctrl-C), not a traceback."""
    try:
        main()
    except KeyboardInterrupt as err:
        print(stopped_message(err), file=sys.stderr, flush=True)
        sys.exit(130)


if __name__ == "__main__":
    cli()
