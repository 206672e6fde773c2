"""The cells of one configuration (one Hydra multirun job), one per seed: skip those finished,
train the others' seeds together as one program (`multilift.pipeline.seeds`), resuming the
interrupted ones, record the failures, and evaluate them on the ablation's scenarios: per
scenario, the seeds' policies as one compiled rollout (`evaluate_batch`). With
`ablation.seeds_per_program=k` the seeds go in groups of k, each trained and evaluated before
the next group starts (`program_groups`). A `<sweep>/drain` file made while the job runs lets
the group in flight finish and starts no other (`multilift.ablation.drain`).

The job's folder (`<overrides>,seed=<job seed>`, the default 0) is the first seed's cell; the
other seeds' cells are its siblings `<overrides>,seed=<s>`, so every cell keeps the folder
(and the files) it had when each seed was a job of its own.

It gets the composed DictConfig of the job from `multilift.run`, trains through
`multilift.pipeline.seeds` and evaluates through `multilift.pipeline.evaluation`, timing both
into each cell's timing.json (`multilift.pipeline.timing`). Importing it registers
`schema_ablation` (multilift.ablation.config) in Hydra.
"""

from pathlib import Path

from hydra.core.config_store import ConfigStore
from omegaconf import DictConfig, OmegaConf

from multilift.ablation import drain, shared
from multilift.ablation.config import AblationConfig, ablation_config, base_node, sweep_settings
from multilift.console import say
from multilift.counts import counted
from multilift.pipeline import layout
from multilift.pipeline.compiles import enable_compilation_cache, record_compiles
from multilift.pipeline.evaluation import EvalSetup, configure_eval, evaluate_batch, run_values
from multilift.pipeline.seeds import program_groups, train_folders
from multilift.pipeline.timing import Stopwatch, append_run, now, run_record
from multilift.train.stop import StopRequest

ConfigStore.instance().store(name="schema_ablation", node=base_node(), package="_global_")


class SweepSettingsChanged(ValueError):
    """A rerun into a sweep folder made under other `ablation.*` or `train.*` settings (nothing
    written); `multilift.run` stops the sweep with its message."""


def check_sweep_settings(sweep_dir: Path, config: dict, job_name: str = "") -> None:
    """Raise SweepSettingsChanged when a cell of sweep_dir was made with other sweep settings
    (`sweep_settings` of its config.yaml) than the job's resolved `config`, leaving out the keys
    that name either folder (job_name: the job's, e.g. a swept `train.lr_actor`): its numbers
    would be reported as the new ones'."""
    new = sweep_settings(config)
    for cell in layout.find_cells(sweep_dir):
        if not (cell / layout.CONFIG_FILE).exists():
            continue
        old = sweep_settings(OmegaConf.to_container(OmegaConf.load(cell / layout.CONFIG_FILE)))
        named = layout.named_keys(cell.name) | layout.named_keys(job_name)
        changed = [k for k in new if k in old and k not in named and old[k] != new[k]]
        if changed:
            raise SweepSettingsChanged(
                f"[multilift.ablation] {sweep_dir} holds cells made with other settings "
                f"({', '.join(changed)}): the folder's {({k: old[k] for k in changed})} (e.g. "
                f"{cell.name}), this run's {({k: new[k] for k in changed})}. Train presets "
                "name no cell folder: use another hydra.sweep.dir, or the folder's settings")


def _identity(spec_node: dict, seed: int, overrides: list[str]) -> dict:
    return {"ablation": spec_node.get("name"), "cell": str(spec_node.get("cell")),
            "seed": seed, "overrides": list(overrides),
            "scenarios": list(spec_node.get("scenarios") or []), "eval": spec_node.get("eval")}


def _record_outcome(cell_dir: Path, identity: dict, outcome: str) -> dict:
    """Write cell.json; a cell copied from another ablation's keeps naming its source."""
    before = layout.read_json(cell_dir / layout.CELL_FILE) or {}
    source = ({shared.REUSED_FROM: before[shared.REUSED_FROM]}
              if shared.REUSED_FROM in before and shared.REUSED_FROM not in identity else {})
    record = {**identity, **source, "outcome": outcome, "updated": now()}
    layout.write_json(cell_dir / layout.CELL_FILE, record)
    return record


def _record_failure(cell_dir: Path, stage: str, err: BaseException) -> None:
    layout.write_failure(cell_dir, stage, err)
    say(f"[multilift.ablation] {cell_dir.name} failed at {stage}: "
        f"{type(err).__name__}: {err}")


def seed_cells(job_dir: Path, job_seed: int, seeds: int) -> dict[int, Path]:
    """{seed: cell folder} of seeds 0 .. seeds-1, siblings of the job's folder (which ends in
    `seed=<job_seed>`, hydra.sweep.subdir)."""
    job_dir, suffix = Path(job_dir), f"seed={job_seed}"
    if not job_dir.name.endswith(suffix):
        raise ValueError(f"ablation job folder {job_dir.name!r} does not end in {suffix!r} "
                         "(hydra.sweep.subdir must end in seed=${seed})")
    prefix = job_dir.name[: -len(suffix)]
    return {s: job_dir.parent / f"{prefix}seed={s}" for s in range(seeds)}


def cell_eval_setup(cell_dir: Path, spec: AblationConfig, scenario: str) -> EvalSetup:
    """The validated evaluation of the cell's policy on one scenario under the ablation's
    preset (no MCAP logs; rep0.mp4 unless ablation.video=false)."""
    overrides, values = run_values(scenario, spec.eval, spec.scenario_duration_s,
                                   repetitions=spec.repetitions, seed=spec.eval_seed, mcap=False,
                                   video=spec.video,
                                   out=layout.eval_dir(cell_dir, spec.eval, scenario))
    return configure_eval(overrides, run=cell_dir, **values)


def run_cell(cfg: DictConfig, job_dir: Path, command: str, overrides: list[str]) -> list[dict]:
    """Bring the seed cells of this configuration to DONE where they can; returns their
    cell.json records (with `outcome`), in seed order. `command` (recorded in each cell's
    command.txt) and `overrides` (in cell.json) are the job's command line and overrides.
    SweepSettingsChanged: the sweep folder holds cells of other settings."""
    job_dir = Path(job_dir)
    node = OmegaConf.to_container(cfg.ablation, resolve=True)
    try:
        spec = ablation_config(node, Path(layout.CONF_DIR))
        cells = seed_cells(job_dir, int(cfg.seed), spec.seeds)
    except ValueError as err:
        job_dir.mkdir(parents=True, exist_ok=True)
        _record_failure(job_dir, "configure", err)
        return [_record_outcome(job_dir, _identity(node, int(cfg.seed), overrides), "failed")]
    check_sweep_settings(job_dir.parent, {
        "ablation": node, "train": OmegaConf.to_container(cfg.train, resolve=True)},
        job_dir.name)
    if spec.compilation_cache:
        enable_compilation_cache(job_dir.parent / layout.COMPILATION_CACHE_DIR)
    records, pending = {}, []
    for seed, cell_dir in cells.items():
        cell_dir.mkdir(parents=True, exist_ok=True)
        identity = _identity(node, seed, overrides)
        state = layout.cell_state(cell_dir, spec.eval, spec.scenarios)
        if state == layout.DONE:
            records[seed] = _record_outcome(cell_dir, identity, "skipped (done)")
            continue
        if state == layout.FAILED:
            if not spec.retry_failed:
                records[seed] = _record_outcome(
                    cell_dir, identity,
                    "skipped (failed before; ablation.retry_failed=true retries)")
                continue
            (cell_dir / layout.FAILED_FILE).unlink()
        source = _reused(cfg, spec, node, seed, cell_dir) if state == layout.NEW else None
        if source is not None:
            records[seed] = _record_outcome(cell_dir, {**identity, shared.REUSED_FROM: source},
                                            "reused")
            continue
        pending.append(seed)
    for group in program_groups(pending, spec.seeds_per_program):  # each finished in turn
        if drain.requested(job_dir.parent):
            left = [cells[s].name for s in pending if s not in records]
            raise KeyboardInterrupt(
                f"drained ({job_dir.parent / layout.DRAIN_FILE}): {len(left)} seed cell(s) "
                f"not started, {', '.join(left)}")
        records.update(_train_and_evaluate(
            cfg, command, spec, {s: cells[s] for s in group},
            {s: _identity(node, s, overrides) for s in group}, job_dir.name))
    return [records[s] for s in sorted(records)]


def _reused(cfg: DictConfig, spec: AblationConfig, node: dict, seed: int,
            cell_dir: Path) -> str | None:
    """Copy the seed cell from another ablation's cell of the same training and evaluation,
    committed under ablation.reuse_from or in a sweep folder beside this one
    (multilift.ablation.shared); returns the source's name, None where there is none."""
    if spec.reuse_from is None:
        return None
    reports = Path(spec.reuse_from) if Path(spec.reuse_from).is_dir() else None
    config = OmegaConf.to_container(OmegaConf.merge(cfg, {"seed": seed}), resolve=True)
    source = shared.find_source(shared.candidates(reports, cell_dir.parent.parent), spec, config)
    if source is None:
        return None
    name = shared.reuse(source, cell_dir, spec, node)
    say(f"[multilift.ablation] {cell_dir.name}: the same training and evaluation as {name}, "
        "copied from it (ablation.reuse_from=null trains it)")
    return name


def _train_and_evaluate(cfg: DictConfig, command: str, spec: AblationConfig,
                        cells: dict[int, Path], identities: dict[int, dict],
                        job_name: str) -> dict[int, dict]:
    """Train the cells that need it as one program, evaluate what each lacks, record both
    into each cell's timing.json and cell.json; {seed: cell.json record}."""
    job, started = Stopwatch(), now()
    records, states = {}, {}
    for seed, cell_dir in cells.items():
        _record_outcome(cell_dir, identities[seed], "running")  # stays so if it is killed
        states[seed] = layout.cell_state(cell_dir, spec.eval, spec.scenarios)
    to_train = {s: cells[s] for s, state in states.items()
                if state in (layout.NEW, layout.INTERRUPTED)}
    training = Stopwatch()

    def record_runs(outcome_of, evaluations: dict) -> None:
        """One timing.json run per seed cell of the job: its one training shared by the
        seeds it trained, and each cell's own evaluations."""
        shared, wall_s = (training.record() if to_train else None), job.stop().wall_s
        for seed in states:
            append_run(cells[seed], run_record(started, job_name, outcome_of(seed), shared,
                                               len(to_train), evaluations.get(seed, {}), wall_s))

    # A sweep's time limit (`timeout --signal=INT`) in training stops at the next iteration with
    # a checkpoint (multilift.train.stop); in the evaluation, which is all a trained seed lacks,
    # the first SIGINT lets the scenario in flight finish (seconds: one compiled rollout) and
    # starts no other, so a one-scenario cell is done and recorded before the job stops. A
    # second SIGINT, or one in between, interrupts at once.
    finishing = f"evaluating {', '.join(c.name for c in cells.values())}"
    try:
        with training:
            trained = _train(cfg, command, to_train, spec.seeds_per_program)
        with StopRequest(finishing) as stop:
            outcomes, evaluations = _evaluate(cells, spec, states, trained, stop)
    except KeyboardInterrupt as stopped:  # the seconds it trained and evaluated still count
        record_runs(lambda seed: "interrupted", getattr(stopped, "evaluations", {}))
        raise
    for seed, outcome in outcomes.items():
        records[seed] = _record_outcome(cells[seed], identities[seed], outcome)
    record_runs(lambda seed: records[seed]["outcome"], evaluations)  # stops the job's watch
    _note_compiles(list(cells.values()), job.compiles)
    evaluated = sum(e["wall_s"] / e["shared_by"] for timed in evaluations.values()
                    for e in timed.values())
    say(f"[multilift.ablation] {next(iter(cells.values())).name}: {job.wall_s:.0f} s, of which "
        f"training {training.wall_s:.0f} s ({counted(len(trained), 'seed')}), evaluation "
        f"{evaluated:.0f} s ({layout.TIMING_FILE})")
    if stop.requested:
        raise KeyboardInterrupt(f"stopped after {finishing} (done)")
    return records


def _note_compiles(cell_dirs: list[Path], compiles: list[dict]) -> None:
    """The job's compiles into each cell's compilation.json, and a line saying how many came
    from the sweep's cache."""
    record = record_compiles(cell_dirs, compiles)
    say(f"[multilift.ablation] {cell_dirs[0].name}: {record['cache_hits']} of "
        f"{record['programs']} XLA programs from the compilation cache, "
        f"{record['compile_s']:.1f} s compiling the others")


def _train(cfg: DictConfig, command: str, cells: dict[int, Path], per_program: int) -> dict:
    """Train the cells' seeds as one program (per_program > 0: that many at a time); {seed:
    summary or the error that stopped it}. An error of the whole program (a bad
    configuration) is every seed's."""
    if not cells:
        return {}
    try:
        outcomes = train_folders(cfg, cells, command, per_program=per_program)
    except Exception as err:  # one failing configuration must not stop the sweep
        outcomes = dict.fromkeys(cells, err)
        for cell_dir in cells.values():
            _record_failure(cell_dir, "train", err)
    return outcomes


class EvaluationStopped(KeyboardInterrupt):
    """A requested stop between two scenarios; `evaluations`: what `_evaluate` returns as its
    second value, for the scenarios finished before it."""

    def __init__(self, message: str, evaluations: dict[int, dict]):
        super().__init__(message)
        self.evaluations = evaluations


def _evaluate(cells: dict[int, Path], spec: AblationConfig, states: dict[int, str],
              trained: dict, stop: StopRequest | None = None
              ) -> tuple[dict[int, str], dict[int, dict]]:
    """Evaluate what is missing of each cell (trained unless its `trained` entry is an error,
    recorded already), per scenario the cells that need it as one program
    (`evaluate_batch`). Returns {seed: outcome} and {seed: {scenario: `Stopwatch.record()` of
    the batch it was in, with `shared_by`: the cells of that batch}}. A failure (of one cell's
    configuration, or of the batch: then every cell of it) fails those cells only; a failed
    cell is not evaluated further. A requested `stop` starts no further scenario: it raises
    EvaluationStopped, the scenarios evaluated so far kept (their summaries, and their records
    in its `evaluations`)."""
    failed, timed = set(), {seed: {} for seed in cells}
    for seed, cell_dir in cells.items():
        if isinstance(trained.get(seed), Exception):
            if not (cell_dir / layout.FAILED_FILE).exists():
                _record_failure(cell_dir, "train", trained[seed])
            failed.add(seed)
    missing = {seed: layout.missing_scenarios(cell_dir, spec.eval, spec.evaluated)
               for seed, cell_dir in cells.items() if seed not in failed}
    for scenario in spec.evaluated:
        todo = [s for s, left in missing.items() if scenario in left and s not in failed]
        if todo and stop is not None and stop.requested:
            raise EvaluationStopped(f"stopped before evaluating {scenario}; the next run "
                                    "evaluates the scenarios left", timed)
        watch, setups = Stopwatch(), {}

        def fail(seeds, err, scenario=scenario):  # an extra scenario's failure fails no cell
            for seed in seeds:
                if scenario in spec.scenarios:
                    _record_failure(cells[seed], f"evaluate {scenario}", err)
                    failed.add(seed)
                else:
                    say(f"[multilift.ablation] {cells[seed].name}: extra scenario {scenario} "
                        f"failed, not kept: {type(err).__name__}: {err}")

        for seed in todo:
            try:
                setups[seed] = cell_eval_setup(cells[seed], spec, scenario)
            except Exception as err:  # one failing cell must not stop the sweep
                fail([seed], err)
        if not setups:
            continue
        try:
            evaluate_batch(list(setups.values()))
        except Exception as err:
            fail(list(setups), err)
        record = {**watch.stop().record(), "shared_by": len(setups)}
        for seed in setups:
            timed[seed][scenario] = record
    done = {layout.NEW: "trained", layout.INTERRUPTED: "resumed", layout.TRAINED: "evaluated"}
    return {seed: "failed" if seed in failed else done[states[seed]] for seed in cells}, timed
