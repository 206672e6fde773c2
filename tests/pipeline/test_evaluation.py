"""Evaluations as library calls: typed values merged into the composed config (no override
strings to quote), and a bad value a ValueError naming its key, not an exit."""

import pytest
from omegaconf import OmegaConf

from multilift.pipeline.evaluation import configure_eval, evaluate_run
from multilift.pipeline.layout import CONFIG_FILE, eval_dir
from tests.test_run import _compose


def test_values_reach_the_config_without_quoting(tmp_path):
    folder = tmp_path / "history=1,seed=0"  # '=' and ',' broke Hydra's override grammar
    folder.mkdir()
    (folder / CONFIG_FILE).write_text(OmegaConf.to_yaml(_compose(["team=n4"]), resolve=True))
    setup = configure_eval(["controller=geometric", "scenario=hover", "eval=harsh"],
                           run=folder, repetitions=2, scenario={"duration_s": 1.5})
    assert setup.folder == folder and setup.preset == "harsh"
    assert setup.cfg.repetitions == 2 and setup.scenario.duration_s == 1.5
    assert setup.base.team.num_mavs == 4  # the task of the folder's config
    assert setup.out.parts[-3:] == ("geometric", "harsh", "hover")


def test_a_policy_needs_a_run_folder_and_is_scored_into_it(tmp_path):
    with pytest.raises(ValueError, match="holds no config.yaml and policy/network.json"):
        configure_eval(["scenario=hover"], run=tmp_path)
    assert eval_dir(tmp_path, "harsh", "hover") == tmp_path / "eval" / "harsh" / "hover"


def test_evaluate_run_raises_value_errors_naming_the_key(tmp_path):
    """What a cell or trial gets: a ValueError, not the CLI's SystemExit."""
    with pytest.raises(ValueError, match=f"run='{tmp_path}' holds no config.yaml"):
        evaluate_run(tmp_path, "hover", "clean", repetitions=1)
    with pytest.raises(ValueError, match="repetitions=0 must be >= 1"):
        configure_eval(["controller=geometric"], repetitions=0)
