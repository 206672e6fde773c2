"""One ablation cell (one Hydra multirun job): skip it when finished, resume it when interrupted,
record it when it fails, and evaluate it on the ablation's scenarios after training.

Like `multilift.run`, this sits at the entry point: it gets the composed DictConfig of the job.
"""

import datetime
import traceback
from pathlib import Path

from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from multilift.ablation import layout
from multilift.ablation.config import AblationConfig, ablation_config
from multilift.console import say


def _identity(cfg: DictConfig, spec_node: dict) -> dict:
    overrides = list(HydraConfig.get().overrides.task) if HydraConfig.initialized() else []
    return {"ablation": spec_node.get("name"), "cell": str(spec_node.get("cell")),
            "seed": int(cfg.seed), "overrides": overrides,
            "scenarios": list(spec_node.get("scenarios") or []), "eval": spec_node.get("eval")}


def _record_outcome(cell_dir: Path, identity: dict, outcome: str) -> dict:
    now = datetime.datetime.now().isoformat(timespec="seconds")
    record = {**identity, "outcome": outcome, "updated": now}
    layout.write_json(cell_dir / layout.CELL_FILE, record)
    return record


def _record_failure(cell_dir: Path, stage: str, err: BaseException) -> None:
    tb = traceback.format_exception(type(err), err, err.__traceback__)
    layout.write_json(cell_dir / layout.FAILED_FILE, {
        "stage": stage, "type": type(err).__name__, "error": str(err),
        "traceback": "".join(tb[-8:])})
    say(f"[multilift.ablation] {cell_dir.name} failed at {stage}: "
        f"{type(err).__name__}: {err}")


def train_cell(cfg: DictConfig, cell_dir: Path, resume: bool) -> None:
    """Train (or continue training) the cell's configuration into cell_dir."""
    from multilift.run import configure, run

    if resume:  # configure() then reloads the config the cell was started with
        cfg = OmegaConf.merge(cfg, {"resume": str(cell_dir)})
    run(*configure(cfg, cell_dir))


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


def run_cell(cfg: DictConfig, cell_dir: Path) -> dict:
    """Bring one cell to DONE where it can; returns its cell.json record (with `outcome`)."""
    from multilift.run import CONF_DIR

    cell_dir = Path(cell_dir)
    cell_dir.mkdir(parents=True, exist_ok=True)
    node = OmegaConf.to_container(cfg.ablation, resolve=True)
    identity = _identity(cfg, node)
    try:
        spec = ablation_config(node, Path(CONF_DIR))
    except ValueError as err:
        _record_failure(cell_dir, "configure", err)
        return _record_outcome(cell_dir, identity, "failed")
    state = layout.cell_state(cell_dir, spec.eval, spec.scenarios)
    if state == layout.DONE:
        return _record_outcome(cell_dir, identity, "skipped (done)")
    if state == layout.FAILED:
        if not spec.retry_failed:
            return _record_outcome(cell_dir, identity,
                                   "skipped (failed before; ablation.retry_failed=true retries)")
        (cell_dir / layout.FAILED_FILE).unlink()
        state = layout.cell_state(cell_dir, spec.eval, spec.scenarios)
    _record_outcome(cell_dir, identity, "running")  # stays so if the process is killed
    return _record_outcome(cell_dir, identity, _advance(cfg, cell_dir, spec, state))


def _advance(cfg: DictConfig, cell_dir: Path, spec: AblationConfig, state: str) -> str:
    """Train or resume if needed, then evaluate what is missing; returns the outcome."""
    stage = "train"
    try:
        if state in (layout.NEW, layout.INTERRUPTED):
            train_cell(cfg, cell_dir, resume=state == layout.INTERRUPTED)
        for scenario in layout.missing_scenarios(cell_dir, spec.eval, spec.scenarios):
            stage = f"evaluate {scenario}"
            evaluate_cell(cell_dir, spec, scenario)
    except Exception as err:  # one failing cell must not stop the sweep
        _record_failure(cell_dir, stage, err)
        return "failed"
    done = {layout.NEW: "trained", layout.INTERRUPTED: "resumed", layout.TRAINED: "evaluated"}
    return done[state]
