"""Optuna studies through Hydra's `-m`: search spaces, objectives, storage, the sweeper plugin.

`python -m multilift.run -m +tune=reward_weights` runs a study (conf/tune/, conf/hydra/sweeper/).
Hydra instantiates a sweeper only from the `hydra_plugins` namespace package, so the plugin
module lives in `multilift/tune/hydra_plugin/hydra_plugins/` and that folder joins the path
here (no top-level `hydra_plugins/` in the repo, and the same layout works pip-installed).
"""

import sys
from pathlib import Path

from hydra.core.config_store import ConfigStore

from multilift.config_types import field_defaults
from multilift.tune.objective import Objective

PLUGIN_PATH = str(Path(__file__).resolve().parent / "hydra_plugin")
SWEEPER_TARGET = "hydra_plugins.multilift_optuna_sweeper.OptunaSweeper"


def register_sweeper_plugin() -> None:
    """Make `hydra_plugins.multilift_optuna_sweeper` importable for Hydra's plugin scan, and
    put the objective's defaults (`Objective`) into Hydra as `schema_objective`, the base of
    conf/hydra/sweeper/optuna.yaml's `objective`."""
    if PLUGIN_PATH not in sys.path:
        sys.path.append(PLUGIN_PATH)
    ConfigStore.instance().store(name="schema_objective", node=field_defaults(Objective))

