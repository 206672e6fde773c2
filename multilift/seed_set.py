"""`python -m multilift.run seed=[0,1,2]`: one configuration at several seeds in one program.

The seeds train together (`multilift.train.seeds`: one compile, a leading seed axis) and fan
out into one ordinary run folder each, `<output>/seed=<s>/`, holding what a single run holds
(config.yaml with its own `seed`, command, revision, hardware, metrics, checkpoints, policy,
summary). A seed that diverges gets `failed.json` there (stage, error) and the others finish.

`resume=<output>` continues the set from its seed folders: finished seeds (summary.json) and
failed ones (failed.json) are left as they are, the others resume from their newest
checkpoints, in groups of equal checkpoint iteration. Like `multilift.run`, this sits at the
entry point: it gets the composed DictConfig.
"""

import contextlib
import sys
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from multilift.ablation import layout
from multilift.console import next_steps, say
from multilift.refusal import discard_refused_run_dir
from multilift.train.run_folder import locked

SEED_FOLDER = "seed={}"


def seed_folders(folder: Path) -> list[Path]:
    """The seed folders of a seed set's output folder (those holding a config.yaml)."""
    return sorted(p.parent for p in Path(folder).glob(SEED_FOLDER.format("*") + "/config.yaml"))


def seeds_of(cfg: DictConfig) -> list[int] | None:
    """The seeds of a multi-seed command (`seed=[...]`, or `resume=` of a seed set's folder),
    or None for a single run; ValueError names a bad seed list."""
    resume = cfg.get("resume")
    if resume and not (Path(resume) / layout.CONFIG_FILE).exists() and seed_folders(resume):
        return [int(OmegaConf.load(d / layout.CONFIG_FILE).seed) for d in seed_folders(resume)]
    if not OmegaConf.is_list(cfg.seed):
        return None
    seeds = list(cfg.seed)
    if not seeds or any(isinstance(s, bool) or not isinstance(s, int) for s in seeds) \
            or len(set(seeds)) != len(seeds):
        raise ValueError(f"seed={seeds} must be an integer or a non-empty list of distinct "
                         "integers")
    return seeds


def wanted(cfg: DictConfig) -> bool:
    """Whether the command asks for a seed set (a bad seed list too: `main` names it)."""
    try:
        return seeds_of(cfg) is not None
    except ValueError:
        return True


def _jobs(cfg: DictConfig, folders: dict[int, Path], overrides: list[str]) -> list:
    """configure() of every seed: [(cfg, run_dir, env_cfg, train_cfg)]; a folder that was
    started (config.yaml) resumes from it."""
    from multilift.run import configure
    from multilift.train.seeds import check_no_wandb

    jobs = []
    for seed, folder in folders.items():
        resume = str(folder) if (folder / layout.CONFIG_FILE).exists() else None
        job = configure(OmegaConf.merge(cfg, {"seed": seed, "resume": resume}), folder,
                        overrides)
        jobs.append(job)
    for job in jobs:  # before anything is written or compiled
        check_no_wandb(job[3])
    if len({repr(job[2]) for job in jobs}) > 1:
        raise ValueError(f"the seed folders {sorted(map(str, folders.values()))} hold "
                         "different env configs")
    return jobs


def _train_group(group: list) -> list:
    """Train configured jobs that start from the same iteration as one program; returns per
    job its summary or the error that stopped it."""
    from multilift.envs.env import MultiLiftEnv
    from multilift.envs.wrappers import TrainingEnv
    from multilift.eval.episodes import evaluate_policy
    from multilift.run import _summary_line, prepare_folder
    from multilift.train.mappo import MAPPO
    from multilift.train.seeds import train_seeds

    cfg, env_cfg, train_cfgs = group[0][0], group[0][2], [job[3] for job in group]
    env = MultiLiftEnv(env_cfg)
    training_env = TrainingEnv(env, env_cfg.episode_steps)
    algo = MAPPO(training_env, train_cfgs[0])  # the folders' untrained policies
    say(f"[multilift] seeds {[c.seed for c in train_cfgs]}: compiling 2 programs (the held-out "
        "evaluation, then the training step of all seeds); on a CPU this takes minutes")
    untrained = [prepare_folder(job[0], job[1], env, algo, job[3].seed) for job in group]
    ev = cfg.evaluation
    outcomes = train_seeds(
        training_env, train_cfgs, [job[1] for job in group], resume=True,
        eval_fn=lambda policy: evaluate_policy(env, policy, ev.episodes, ev.seed),
        eval_every=int(ev.get("every", 0)))
    for job, before, outcome in zip(group, untrained, outcomes, strict=True):
        if isinstance(outcome, Exception):
            layout.write_failure(job[1], "train", outcome)
            say(f"[multilift] seed {job[3].seed} failed: {outcome}")
        else:
            line = _summary_line(outcome, before)
            say(line.replace("[multilift]", f"[multilift] seed {job[3].seed}:", 1))
    return outcomes


def train_folders(cfg: DictConfig, folders: dict[int, Path],
                  overrides: list[str] | None = None) -> dict:
    """Train (or continue) cfg at every seed of {seed: run folder} in one program per group of
    equal checkpoint iteration; returns {seed: summary, or the error that stopped it (a
    divergence, also written to its failed.json)}. ValueError: a bad configuration, or a
    folder another process holds (its run.lock), before anything compiles."""
    with contextlib.ExitStack() as held:  # every seed folder's lock, for the whole set
        for folder in folders.values():
            held.enter_context(locked(Path(folder)))
        jobs = _jobs(cfg, {s: Path(f) for s, f in folders.items()}, list(overrides or []))
        groups: dict = {}
        for job in jobs:
            groups.setdefault(layout.latest_checkpoint(job[1]), []).append(job)
        outcomes: dict = {}
        for group in groups.values():
            for job, outcome in zip(group, _train_group(group), strict=True):
                outcomes[job[3].seed] = outcome
        return outcomes


def train_seed_set(cfg: DictConfig, parent: Path, seeds: list[int],
                   overrides: list[str] | None = None) -> dict[int, dict | None]:
    """Train (or continue) `seeds` of cfg into parent/seed=<s>/; returns {seed: summary, or
    None for a seed that failed (its failed.json says why)}. Seeds finished or failed before
    are left as they are (and out)."""
    folders = {}
    for seed in seeds:
        folder = Path(parent) / SEED_FOLDER.format(seed)
        if (folder / layout.SUMMARY_FILE).exists() or (folder / layout.FAILED_FILE).exists():
            done = "finished" if (folder / layout.SUMMARY_FILE).exists() else "failed"
            say(f"[multilift] {folder} {done} before: left as it is")
        else:
            folders[seed] = folder
    # A folder resumes whenever it was started; the command line's keys are checked only
    # where the command asked to resume (a rerun of the starting command repeats them).
    outcomes = train_folders(cfg, folders, overrides if cfg.get("resume") else [])
    return {s: None if isinstance(o, Exception) else o for s, o in outcomes.items()}


def main(cfg: DictConfig, output_dir: Path, overrides: list[str]) -> dict[int, dict | None]:
    """The `multilift.run` entry of a seed set; exits with a message on a configuration error
    or when a seed failed (after the others finished)."""
    try:
        seeds = seeds_of(cfg)
        parent = Path(cfg.resume) if cfg.get("resume") else Path(output_dir)
        results = train_seed_set(cfg, parent, seeds, overrides)
    except ValueError as err:
        if not cfg.get("resume"):
            discard_refused_run_dir(output_dir)
        sys.exit(f"[multilift] configuration error: {err}")
    failed = [s for s, r in results.items() if r is None]
    if failed:
        sys.exit(f"[multilift] seed(s) {failed} diverged; see {parent}/seed=<s>/failed.json")
    if results:  # the first seed's folder stands for the others (seed=<s> siblings)
        say(next_steps(Path(parent) / SEED_FOLDER.format(min(results))))
    return results
