"""`python -m multilift.eval` and `python -m multilift.report` on a run folder the test makes."""

import json

import numpy as np
import pandas as pd
import pytest
from omegaconf import OmegaConf

from multilift.eval.__main__ import main as eval_main
from multilift.eval.metrics import summarize_episodes
from multilift.report.__main__ import main as report_main
from tests.conftest import fast_compile


def test_summary_metrics_hand_computed():
    s = summarize_episodes(np.array([0.1, 0.3, 0.2]), np.deg2rad([10.0, 30.0, 20.0]),
                           np.array([True, False, True]), np.array([1.0, 2.0, 6.0]))
    assert s["eval/final_pos_err_m"] == pytest.approx(0.2)
    assert s["eval/final_att_err_deg"] == pytest.approx(20.0)
    assert s["eval/survival"] == pytest.approx(2 / 3)
    assert s["eval/return"] == pytest.approx(3.0)


def test_report_writes_learning_curve(tmp_path):
    pd.DataFrame({"charts/env_steps": [1, 2, 3], "episode/return": [0.0, 1.0, 2.0],
                  "episode/length": [5, 6, 7], "reward/pos": [0.1, 0.2, 0.3]}).to_csv(
        tmp_path / "metrics.csv", index=False)
    report_main([str(tmp_path)])
    assert (tmp_path / "learning_curve.png").stat().st_size > 1000
    curve = pd.read_csv(tmp_path / "learning_curve.csv")
    assert curve["episode/return"].tolist() == [0.0, 1.0, 2.0]


def test_report_compares_runs_with_their_periodic_and_final_evaluations(tmp_path):
    for name, errors in (("f32", [0.3, None]), ("bf16", [0.2, None])):
        run = tmp_path / name
        run.mkdir()
        pd.DataFrame({"charts/env_steps": [10, 20], "charts/wall_time_s": [1.0, 2.0],
                      "episode/return": [1.0, 2.0], "eval/final_pos_err_m": errors}).to_csv(
            run / "metrics.csv", index=False)
        (run / "summary.json").write_text(json.dumps({"env_steps": 20, "wall_time_s": 2.0,
                                                      "eval/final_pos_err_m": errors[0] / 2}))
        (run / "hardware.txt").write_text(f"GPU {name}, 1 MiB\n")
    report_main(["--compare", str(tmp_path / "cmp.png"), str(tmp_path / "f32"),
                 str(tmp_path / "bf16")])
    assert (tmp_path / "cmp.png").stat().st_size > 1000
    table = pd.read_csv(tmp_path / "cmp.csv")
    bf16 = table[table["run"] == "bf16"]
    # Two metrics rows plus the summary's final evaluation, with the run's hardware.
    assert bf16["eval/final_pos_err_m"].tolist()[0] == 0.2 and len(bf16) == 3
    assert bf16["eval/final_pos_err_m"].tolist()[2] == pytest.approx(0.1)
    assert set(bf16["hardware"]) == {"GPU bf16, 1 MiB"}


def test_eval_cli_runs_a_perturbed_scenario(tmp_path):
    """Failure scenario under gazebo_like on a saved (untrained) policy: files, counts, physics."""
    import jax
    from hydra import compose, initialize_config_dir

    from multilift.eval.mcap_log import read_mcap_counts, read_topic
    from multilift.pipeline.layout import CONF_DIR
    from multilift.train.checkpoint import save_policy
    from multilift.train.networks import ActorSpec, make_actor

    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose(config_name="config", overrides=["history=1"])
    (tmp_path / "config.yaml").write_text(OmegaConf.to_yaml(cfg, resolve=True))
    spec = ActorSpec(obs_size=45, action_size=5, num_agents=3, hidden=(8,), activation="elu")
    params = make_actor(spec).init(jax.random.PRNGKey(0))
    save_policy(tmp_path / "policy", spec, params, np.zeros(45), np.ones(45))
    with fast_compile():  # CI time: one small program, run once
        summary = eval_main([f"run={tmp_path}", "scenario=failure", "eval=gazebo_like",
                             "repetitions=2", "seed=5", "scenario.duration_s=0.3",
                             "scenario.failure_time_s=0.1"])
    out = tmp_path / "eval" / "gazebo_like" / "failure"  # <run>/eval/<preset>/<scenario>
    saved = json.loads((out / "summary.json").read_text())
    assert saved["scenario"] == "failure" and saved["repetitions"] == 2
    assert saved["perturbations"]["obs_latency_steps"] == 1
    assert summary["eval/crashed"] == saved["eval/crashed"]
    rows = pd.read_csv(out / "metrics.csv")
    assert len(rows) == 2 and "eval/pos_rmse_m" in rows
    assert (out / "timeseries.png").stat().st_size > 1000
    series = pd.read_csv(out / "timeseries.csv")  # 30 steps at 25 Hz, both repetitions
    assert len(series) == 8 and set(series["repetitions"]) == {2}
    from multilift.eval.video import find_gl_backend

    if find_gl_backend() is not None:  # video=true by default: repetition 0, cut at its crash
        import imageio.v2 as imageio

        assert 1 <= len(imageio.mimread(out / "rep0.mp4", memtest=False)) <= 9  # 0.3 s, 30 fps
    counts = read_mcap_counts(out / "repetition_00.mcap")
    assert counts["/meta"] == 1 and 1 <= counts["/load/pose"] <= 30
    assert counts["/perturbation"] == counts["/load/pose"]
    thrusts = [m["thrusts"] for m in read_topic(out / "repetition_00.mcap",
                                                "/mav0/rotor_thrusts")]
    assert np.allclose(thrusts[-1], 0.0)  # MAV 0 lost power at 0.1 s
    with pytest.raises(SystemExit, match="configuration error"):
        eval_main([f"run={tmp_path}", "scenario=nonexistent"])
    with pytest.raises(SystemExit, match="repetitions=0"):
        eval_main([f"run={tmp_path}", "repetitions=0"])
