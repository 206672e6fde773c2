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


def _policy_run(folder, key: int, obs_size: int = 45):
    """A run folder with the default task (H = 1) and a random tiny policy of PRNG key `key`."""
    import jax
    import numpy as np

    from multilift.train.checkpoint import save_policy
    from multilift.train.networks import ActorSpec, make_actor

    folder.mkdir(parents=True)
    (folder / CONFIG_FILE).write_text(OmegaConf.to_yaml(_compose(["history=1"]), resolve=True))
    spec = ActorSpec(obs_size=obs_size, action_size=5, num_agents=3, hidden=(8,),
                     activation="elu")
    params = make_actor(spec).init(jax.random.PRNGKey(key))
    save_policy(folder / "policy", spec, params, np.zeros(obs_size), np.ones(obs_size))
    return folder


@pytest.mark.slow
def test_seeds_evaluated_as_one_program_score_as_they_do_alone(tmp_path):
    """evaluate_batch: two policies of one network in one compiled rollout, each written into
    its own folder with the metrics its own evaluation gives (to float32 rounding: batched
    matmuls round differently, ~2e-5 relative here). Slow (two gazebo_like programs, 85-110 s
    on a 2-core CPU with a cold compile cache); by default the batching itself is checked
    against single rollouts in tests/eval/test_episodes.py and evaluate_batch end to end by the
    tiny sweep (tests/ablation/test_sweep.py, both seeds' folders from one program)."""
    import numpy as np
    import pandas as pd

    from multilift.eval import metrics as m
    from multilift.pipeline.evaluation import evaluate, evaluate_batch
    from tests.conftest import fast_compile

    runs = [_policy_run(tmp_path / f"seed={k}", k) for k in (0, 1)]

    def setup(run, out):
        return configure_eval(["scenario=hover", "eval=gazebo_like"], run=run, repetitions=2,
                              seed=3, mcap=False, video=False, scenario={"duration_s": 0.3},
                              out=out)

    with fast_compile():
        together = evaluate_batch([setup(r, r / "together") for r in runs])
        alone = [evaluate(setup(r, r / "alone")) for r in runs]
    columns = [m.POS_RMSE, m.ATT_RMSE, m.RETURN, m.CRASHED]
    for run, batched, single in zip(runs, together, alone, strict=True):
        assert batched["run"] == single["run"] == str(run)
        rows = [pd.read_csv(run / name / "metrics.csv")[columns] for name in ("together", "alone")]
        np.testing.assert_allclose(rows[0].to_numpy(), rows[1].to_numpy(), rtol=1e-4, atol=1e-5)
        assert (run / "together" / "timeseries.csv").exists()
    first, second = (pd.read_csv(r / "together" / "metrics.csv")[m.RETURN] for r in runs)
    assert not np.allclose(first, second)  # two policies, not one written twice
