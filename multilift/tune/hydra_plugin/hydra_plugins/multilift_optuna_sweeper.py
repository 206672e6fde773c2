"""multilift's Optuna sweeper under the name Hydra accepts (plugins live in `hydra_plugins.*`).

Selected by `conf/hydra/sweeper/optuna.yaml`; the implementation is multilift.tune.sweeper.
"""

from multilift.tune import sweeper


class OptunaSweeper(sweeper.OptunaSweeper):
    """multilift.tune.sweeper.OptunaSweeper, registered where Hydra's plugin scan looks."""
