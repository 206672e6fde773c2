"""A resume keeps the untrained policy's score only where it was taken under the same
evaluation keys (multilift.pipeline.training.kept_untrained)."""

import json

from omegaconf import OmegaConf

from multilift.pipeline.config import RunSetup
from multilift.pipeline.training import kept_untrained

EVALUATION = {"episodes": 8, "seed": 7, "every": 0}
SCORE = {"eval/return": 8.5, "eval/survival": 0.25}


def _setup(run_dir, resume=True, **evaluation):
    cfg = OmegaConf.create({"resume": str(run_dir) if resume else None,
                            "evaluation": {**EVALUATION, **evaluation}})
    return RunSetup(cfg=cfg, run_dir=run_dir, env_cfg=None, train_cfg=None)


def test_a_resume_keeps_the_score_taken_under_its_evaluation_keys(tmp_path):
    (tmp_path / "config.yaml").write_text(OmegaConf.to_yaml({"evaluation": EVALUATION}))
    (tmp_path / "untrained_eval.json").write_text(json.dumps(SCORE))
    assert kept_untrained(_setup(tmp_path)) == SCORE
    assert kept_untrained(_setup(tmp_path, resume=False)) is None  # a fresh run scores
    assert kept_untrained(_setup(tmp_path, episodes=16)) is None  # other episodes: again
    (tmp_path / "untrained_eval.json").write_text('{"eval/return": 8.')  # cut
    assert kept_untrained(_setup(tmp_path)) is None
    (tmp_path / "untrained_eval.json").unlink()
    assert kept_untrained(_setup(tmp_path)) is None
