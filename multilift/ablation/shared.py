"""Cells one ablation shares with another: the same training, evaluated the same way.

The paper's configuration is a cell of several ablations (ACCBR is the action-space sweep's,
3 MAVs the team-size sweep's, both with partial observations and H = 3). Training it once per
ablation buys nothing but GPU time, and GPU runs are not reproducible bit for bit, so two
trainings of one configuration would only differ by noise. A seed cell of a sweep is
therefore copied from a committed cell of another ablation (`reports/<ablation>/cells/`)
where (the committed cells first, then those of the sweep folders beside this one):

- their configs (config.yaml) are equal but for the `ablation` node and the train keys that
  change neither the update nor the trajectory (`RUN_ONLY_FIELDS`, the budget excepted), the
  seed included;
- both are of this code's task revision;
- the source evaluated every scenario of this ablation under the same preset and the same
  evaluation settings (`RESULT_KEYS`: budget, repetitions, noise seed, duration), and did not
  fail.

The copy keeps the source's training curves, held-out evaluation, hardware, command and
timing (where and how it was made), with the evaluations of this ablation's scenarios only;
its config.yaml takes this ablation's `ablation` node and its cell.json names the source
(`reused_from`), which the ablation's table lists. `ablation.reuse_from=null` turns it off.
"""

import shutil
from pathlib import Path

from omegaconf import OmegaConf

from multilift.ablation.config import RESULT_KEYS, AblationConfig
from multilift.envs.revision import TASK_REVISION, recorded_revision
from multilift.pipeline import layout
from multilift.train.config import RUN_ONLY_FIELDS

REUSED_FROM = "reused_from"  # cell.json: the source cell, relative to the reports folder
# The source's cell.json is its own sweep's record: the job writes the copy's. (Only files
# are copied, so no policy or checkpoints either: a report keeps none.)
_NOT_COPIED = (layout.CELL_FILE,)


def training_identity(config: dict) -> dict:
    """What decides a cell's training, of its resolved config: all but the `ablation` node
    (and `resume`), and of `train` all but the run-only keys (the budget kept)."""
    kept = {k: v for k, v in config.items() if k not in ("ablation", "resume", "hydra")}
    train = dict(kept.get("train") or {})
    kept["train"] = {k: v for k, v in train.items()
                     if k == "total_env_steps" or k not in RUN_ONLY_FIELDS}
    return kept


def _evaluated_alike(source_node: dict, spec: AblationConfig) -> bool:
    return source_node.get("eval") == spec.eval and all(
        source_node.get(k) == getattr(spec, k) for k in RESULT_KEYS)


def candidates(reports_dir: Path | None, sweeps_dir: Path | None) -> list[Path]:
    """Cell folders another ablation may have made: the committed ones of
    `<reports_dir>/<ablation>/cells/`, then those of the sweep folders beside this ablation's
    (`<sweeps_dir>/<ablation>/`, e.g. runs/ablations/: on a machine that runs several sweeps
    in turn, what an earlier one finished before its report is rebuilt)."""
    found = []
    if reports_dir is not None:
        for cells in sorted(Path(reports_dir).glob("*/cells")):
            found += layout.find_cells(cells)
    if sweeps_dir is not None:  # only folders named for an ablation (conf/ablation/)
        for name in sorted(p.stem for p in (Path(layout.CONF_DIR) / "ablation").glob("*.yaml")):
            found += layout.find_cells(Path(sweeps_dir) / name)
    return found


def find_source(cells: list[Path], spec: AblationConfig, config: dict) -> Path | None:
    """The first of `cells` (`candidates`) that this seed cell (its resolved `config`, with
    the cell's seed) may be copied from: another ablation's, None where there is none."""
    want = training_identity(config)
    for cell in cells:
        path = cell / layout.CONFIG_FILE
        if not path.exists() or recorded_revision(cell) != TASK_REVISION:
            continue
        if layout.cell_state(cell, spec.eval, spec.scenarios) != layout.DONE:
            continue
        saved = OmegaConf.to_container(OmegaConf.load(path), resolve=True)
        node = saved.get("ablation") or {}
        if node.get("name") != spec.name and _evaluated_alike(node, spec) and \
                training_identity(saved) == want:
            return cell
    return None


def reuse(source: Path, cell_dir: Path, spec: AblationConfig, node: dict) -> str:
    """Copy the source cell into cell_dir (this ablation's scenarios only) under this
    ablation's `ablation` node; returns the source's place in a reports folder,
    `<its ablation>/cells/<its folder>` (where its report keeps it)."""
    cell_dir = Path(cell_dir)
    cell_dir.mkdir(parents=True, exist_ok=True)
    for item in Path(source).iterdir():
        if item.name not in _NOT_COPIED and item.is_file():
            shutil.copy2(item, cell_dir / item.name)
    for scenario in spec.scenarios:
        shutil.copytree(layout.eval_dir(source, spec.eval, scenario),
                        layout.eval_dir(cell_dir, spec.eval, scenario), dirs_exist_ok=True)
    saved = OmegaConf.to_container(OmegaConf.load(Path(source) / layout.CONFIG_FILE))
    name = f"{saved['ablation']['name']}/cells/{Path(source).name}"
    saved["ablation"] = node
    (cell_dir / layout.CONFIG_FILE).write_text(OmegaConf.to_yaml(OmegaConf.create(saved)))
    return name
