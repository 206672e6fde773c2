"""A Hydra callback that refuses a fresh run into an existing run folder before Hydra writes into
it (its `.hydra/` records and `run.log`), so the folder's provenance is left as it was.

`multilift.pipeline.config.configure` checks the same again for calls that bypass the CLI.
"""

from pathlib import Path

from hydra.experimental.callback import Callback

from multilift.train.run_folder import RunFolderError, check_fresh


class FreshRunFolder(Callback):
    """on_run_start (single runs, not sweeps): a run without `resume` needs a fresh folder."""

    def on_run_start(self, config, **kwargs) -> None:
        if config.get("resume"):
            return
        try:
            check_fresh(Path(config.hydra.run.dir))
        except RunFolderError as err:
            raise SystemExit(f"[multilift] configuration error: {err}") from None
