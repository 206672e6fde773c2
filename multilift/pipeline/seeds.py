"""One configuration at several seeds in one program (`seed=[0,1,2]`, and an ablation cell's
seeds).

The seeds train together (`multilift.train.seeds`: one compile, a leading seed axis) and fan
out into one ordinary run folder each, `<output>/seed=<s>/`, holding what a single run holds
(config.yaml with its own `seed`, command, revision, hardware, metrics, checkpoints, policy,
summary). A seed that diverges gets `failed.json` there (stage, error) and the others finish.

Resuming a set continues it from its seed folders: failed seeds (failed.json) and seeds
finished at the resume's budget (summary.json) are left as they are; the others resume from
their newest checkpoints, in groups of equal checkpoint iteration, finished seeds too where the
resume raises the budget (`train.total_env_steps`).
"""

import contextlib
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from multilift.console import say
from multilift.pipeline import layout
from multilift.pipeline.config import RunSetup, configure, resumed_budget
from multilift.pipeline.training import (
    build_envs,
    held_out_evals,
    kept_untrained,
    record_folder,
    summary_line,
    untrained_policy,
    write_untrained,
)
from multilift.train.run_folder import locked
from multilift.train.seeds import check_no_wandb, train_seeds


def seeds_of(cfg: DictConfig) -> list[int] | None:
    """The seeds of a multi-seed command (`seed=[...]`, or `resume=` of a seed set's folder),
    or None for a single run; ValueError names a bad seed list."""
    resume = cfg.get("resume")
    if resume and not (Path(resume) / layout.CONFIG_FILE).exists() \
            and layout.seed_folders(resume):
        return [int(OmegaConf.load(d / layout.CONFIG_FILE).seed)
                for d in layout.seed_folders(resume)]
    if not OmegaConf.is_list(cfg.seed):
        return None
    seeds = list(cfg.seed)
    if not seeds or any(isinstance(s, bool) or not isinstance(s, int) for s in seeds) \
            or len(set(seeds)) != len(seeds):
        raise ValueError(f"seed={seeds} must be an integer or a non-empty list of distinct "
                         "integers")
    return seeds


def wanted(cfg: DictConfig) -> bool:
    """Whether the command asks for a seed set (a bad seed list too: seeds_of names it)."""
    try:
        return seeds_of(cfg) is not None
    except ValueError:
        return True


def _setups(cfg: DictConfig, folders: dict[int, Path], overrides: list[str]) -> list[RunSetup]:
    """configure() of every seed; a folder that was started (config.yaml) resumes from it."""
    setups = []
    for seed, folder in folders.items():
        resume = str(folder) if (folder / layout.CONFIG_FILE).exists() else None
        setups.append(configure(OmegaConf.merge(cfg, {"seed": seed, "resume": resume}), folder,
                                overrides))
    for setup in setups:  # before anything is written or compiled
        check_no_wandb(setup.train_cfg)
    if len({repr(setup.env_cfg) for setup in setups}) > 1:
        raise ValueError(f"the seed folders {sorted(map(str, folders.values()))} hold "
                         "different env configs")
    return setups


def _train_group(group: list[RunSetup], command: str) -> list:
    """Train setups that start from the same iteration as one program; returns per setup its
    summary or the error that stopped it."""
    env, training_env = build_envs(group[0])
    train_cfgs = [setup.train_cfg for setup in group]
    say(f"[multilift] seeds {[c.seed for c in train_cfgs]}: compiling their training step and "
        "held-out evaluation; on a CPU this takes minutes")
    ev = group[0].cfg.evaluation
    untrained = [kept_untrained(setup) for setup in group]
    for setup in group:
        record_folder(setup, command)
    if None in untrained:  # one program for all the seeds' untrained policies
        blanks = [untrained_policy(training_env, s.train_cfg, s.train_cfg.seed) for s in group]
        untrained = [write_untrained(setup, score) for setup, score
                     in zip(group, held_out_evals(env, ev)(blanks), strict=True)]
    outcomes = train_seeds(
        training_env, train_cfgs, [setup.run_dir for setup in group], resume=True,
        eval_fn=held_out_evals(env, ev), eval_every=int(ev.get("every", 0)))
    for setup, before, outcome in zip(group, untrained, outcomes, strict=True):
        if isinstance(outcome, Exception):
            layout.write_failure(setup.run_dir, "train", outcome)
            say(f"[multilift] seed {setup.train_cfg.seed} failed: {outcome}")
        else:
            line = summary_line(outcome, before)
            say(line.replace("[multilift]", f"[multilift] seed {setup.train_cfg.seed}:", 1))
    return outcomes


def program_groups(items: list, per_program: int) -> list[list]:
    """`items` (seeds, or their setups) in the groups that train as one program each, in
    order: all in one (per_program 0), else at most per_program each."""
    if not items:
        return []
    size = per_program if per_program > 0 else len(items)
    return [items[i:i + size] for i in range(0, len(items), size)]


def train_folders(cfg: DictConfig, folders: dict[int, Path], command: str,
                  overrides: list[str] | None = None, per_program: int = 0) -> dict:
    """Train (or continue) cfg at every seed of {seed: run folder} in one program per group of
    equal checkpoint iteration (per_program > 0: at most that many seeds per program, one
    program after the other); returns {seed: summary, or the error that stopped it (a
    divergence, also written to its failed.json)}. ValueError: a bad configuration, or a
    folder another process holds (its run.lock), before anything compiles. `command` is
    recorded in each folder's command.txt."""
    with contextlib.ExitStack() as held:  # every seed folder's lock, for the whole set
        for folder in folders.values():
            held.enter_context(locked(Path(folder)))
        setups = _setups(cfg, {s: Path(f) for s, f in folders.items()}, list(overrides or []))
        groups: dict = {}
        for setup in setups:
            groups.setdefault(layout.latest_checkpoint(setup.run_dir), []).append(setup)
        outcomes: dict = {}
        programs = [chunk for group in groups.values()
                    for chunk in program_groups(group, per_program)]
        for group in programs:
            for setup, outcome in zip(group, _train_group(group, command), strict=True):
                outcomes[setup.train_cfg.seed] = outcome
        return outcomes


def train_seed_set(cfg: DictConfig, parent: Path, seeds: list[int], command: str,
                   overrides: list[str] | None = None) -> dict[int, dict | None]:
    """Train (or continue) `seeds` of cfg into parent/seed=<s>/; returns {seed: summary, or
    None for a seed that failed (its failed.json says why)}. Seeds failed before, or finished
    at the budget this command trains to, are left as they are (and out); ValueError: a
    finished seed to be trained further holds no checkpoint."""
    # A folder resumes whenever it was started; the command line's keys are checked only
    # where the command asked to resume (a rerun of the starting command repeats them).
    overrides = list(overrides or []) if cfg.get("resume") else []
    folders = {}
    for seed in seeds:
        folder = Path(parent) / layout.SEED_FOLDER.format(seed)
        if (folder / layout.FAILED_FILE).exists():
            say(f"[multilift] {folder} failed before: left as it is")
            continue
        summary = layout.read_json(folder / layout.SUMMARY_FILE)
        if summary is not None:
            done, budget = int(summary["env_steps"]), resumed_budget(folder, cfg, overrides)
            if done >= budget:
                say(f"[multilift] {folder} finished before ({done:,} env steps): left as it is")
                continue
            if layout.latest_checkpoint(folder) is None:
                raise ValueError(f"{folder} finished at {done:,} env steps and holds no "
                                 f"checkpoint to train on to train.total_env_steps={budget:,}")
        folders[seed] = folder
    outcomes = train_folders(cfg, folders, command, overrides)
    return {s: None if isinstance(o, Exception) else o for s, o in outcomes.items()}
