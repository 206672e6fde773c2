"""The cells of one configuration (one Hydra multirun job), one per seed: skip those finished,
train the others' seeds together as one program (`multilift.seed_set`), resuming the
interrupted ones, record the failures, and evaluate each on the ablation's scenarios.

The job's folder (`<overrides>,seed=<job seed>`, the default 0) is the first seed's cell; the
other seeds' cells are its siblings `<overrides>,seed=<s>`, so every cell keeps the folder
(and the files) it had when each seed was a job of its own.

Like `multilift.run`, this sits at the entry point: it gets the composed DictConfig of the job.
"""

import datetime
from pathlib import Path

from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from multilift.ablation import layout
from multilift.ablation.config import RESULT_KEYS, AblationConfig, ablation_config
from multilift.console import say


class SweepSettingsChanged(SystemExit):
    """A rerun into a sweep folder made under other `ablation.*` settings (nothing written)."""


def check_sweep_settings(sweep_dir: Path, spec: AblationConfig) -> None:
    """Raise SweepSettingsChanged when a cell of sweep_dir was made with other RESULT_KEYS
    (read from its config.yaml) than spec: its numbers would be reported as the new ones'."""
    new = {k: getattr(spec, k) for k in RESULT_KEYS}
    for cell in layout.find_cells(sweep_dir):
        if not (cell / layout.CONFIG_FILE).exists():
            continue
        saved = OmegaConf.load(cell / layout.CONFIG_FILE).get("ablation")
        old = {k: saved.get(k) for k in RESULT_KEYS} if saved is not None else new
        if old != new:
            changed = ", ".join(f"ablation.{k}" for k in RESULT_KEYS if old[k] != new[k])
            raise SweepSettingsChanged(
                f"[multilift.ablation] {sweep_dir} holds cells made with other settings "
                f"({changed}): the folder's {old} (e.g. {cell.name}), this run's {new}. Use "
                "another hydra.sweep.dir, or the folder's settings")


def _identity(spec_node: dict, seed: int) -> dict:
    overrides = list(HydraConfig.get().overrides.task) if HydraConfig.initialized() else []
    return {"ablation": spec_node.get("name"), "cell": str(spec_node.get("cell")),
            "seed": seed, "overrides": overrides,
            "scenarios": list(spec_node.get("scenarios") or []), "eval": spec_node.get("eval")}


def _record_outcome(cell_dir: Path, identity: dict, outcome: str) -> dict:
    now = datetime.datetime.now().isoformat(timespec="seconds")
    record = {**identity, "outcome": outcome, "updated": now}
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


def evaluate_cell(cell_dir: Path, spec: AblationConfig, scenario: str) -> dict:
    """Score the cell's policy on one scenario under the ablation's preset (`multilift.eval`)."""
    from multilift.eval.__main__ import main as evaluate

    out = layout.eval_dir(cell_dir, spec.eval, scenario)
    # Quoted: cell folder names hold '=' and ',' (Hydra's override grammar).
    argv = [f"run='{cell_dir}'", f"scenario={scenario}", f"eval={spec.eval}",
            f"repetitions={spec.repetitions}", f"seed={spec.eval_seed}", "mcap=false",
            f"out='{out}'"]
    if spec.scenario_duration_s is not None:
        argv.append(f"scenario.duration_s={spec.scenario_duration_s}")
    try:
        return evaluate(argv)
    except SystemExit as err:  # the eval CLI turns configuration errors into an exit message
        raise ValueError(str(err)) from None


def run_cell(cfg: DictConfig, job_dir: Path) -> list[dict]:
    """Bring the seed cells of this configuration to DONE where they can; returns their
    cell.json records (with `outcome`), in seed order."""
    from multilift.run import CONF_DIR

    job_dir = Path(job_dir)
    node = OmegaConf.to_container(cfg.ablation, resolve=True)
    try:
        spec = ablation_config(node, Path(CONF_DIR))
        cells = seed_cells(job_dir, int(cfg.seed), spec.seeds)
    except ValueError as err:
        job_dir.mkdir(parents=True, exist_ok=True)
        _record_failure(job_dir, "configure", err)
        return [_record_outcome(job_dir, _identity(node, int(cfg.seed)), "failed")]
    check_sweep_settings(job_dir.parent, spec)
    records, states = {}, {}
    for seed, cell_dir in cells.items():
        cell_dir.mkdir(parents=True, exist_ok=True)
        identity = _identity(node, seed)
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
            state = layout.cell_state(cell_dir, spec.eval, spec.scenarios)
        _record_outcome(cell_dir, identity, "running")  # stays so if the process is killed
        states[seed] = state
    trained = _train(cfg, {s: cells[s] for s, state in states.items()
                           if state in (layout.NEW, layout.INTERRUPTED)})
    for seed, state in states.items():
        outcome = _evaluate(cells[seed], spec, state, trained.get(seed))
        records[seed] = _record_outcome(cells[seed], _identity(node, seed), outcome)
    return [records[s] for s in sorted(records)]


def _train(cfg: DictConfig, cells: dict[int, Path]) -> dict:
    """Train the cells' seeds as one program; {seed: summary or the error that stopped it}.
    An error of the whole program (a bad configuration) is every seed's."""
    from multilift.seed_set import train_folders

    if not cells:
        return {}
    try:
        outcomes = train_folders(cfg, cells)
    except Exception as err:  # one failing configuration must not stop the sweep
        outcomes = dict.fromkeys(cells, err)
        for cell_dir in cells.values():
            _record_failure(cell_dir, "train", err)
    return outcomes


def _evaluate(cell_dir: Path, spec: AblationConfig, state: str, trained) -> str:
    """Evaluate what is missing of a cell (trained unless `trained` is an error, recorded
    already); returns its outcome."""
    if isinstance(trained, Exception):
        if not (cell_dir / layout.FAILED_FILE).exists():
            _record_failure(cell_dir, "train", trained)
        return "failed"
    scenario = None
    try:
        for scenario in layout.missing_scenarios(cell_dir, spec.eval, spec.scenarios):
            evaluate_cell(cell_dir, spec, scenario)
    except Exception as err:  # one failing cell must not stop the sweep
        _record_failure(cell_dir, f"evaluate {scenario}", err)
        return "failed"
    done = {layout.NEW: "trained", layout.INTERRUPTED: "resumed", layout.TRAINED: "evaluated"}
    return done[state]
