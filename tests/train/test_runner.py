"""The run loop: learning, outputs, policy export, exact resume, divergence handling."""

import csv
import dataclasses
import json
import shutil

import jax
import jax.numpy as jnp
import numpy as np
import orbax.checkpoint as ocp
import pytest

from multilift.train.checkpoint import (
    ENV_ITEM,
    Checkpointer,
    UnreadableCheckpoints,
    _non_empty,
    load_policy,
)
from multilift.train.logger import FIXED_METRICS, TIMING_METRICS
from multilift.train.mappo import MAPPO
from multilift.train.runner import (
    RESPAWNED,
    Runner,
    TrainingDiverged,
    host_metrics,
    host_value,
    train,
)
from tests.train.conftest import rollout_return, tiny
from tests.train.toy_env import NaNRewardAfter


def _rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _without_timing(rows):
    return [{k: v for k, v in row.items() if k not in TIMING_METRICS} for row in rows]


def test_host_values_print_the_shortest_decimal_of_their_own_precision():
    import ml_dtypes

    assert repr(float(np.float32(0.005))) == "0.004999999888241291"  # the digits it had
    assert repr(host_value(np.float32(0.005))) == "0.005"
    assert repr(host_value(np.float32(1) / np.float32(24))) == "0.041666668"
    assert repr(host_value(ml_dtypes.bfloat16(0.3))) == "0.30078125"
    assert host_value(np.float64(0.1) + np.float64(0.2)) == 0.30000000000000004  # kept
    values = np.random.default_rng(0).standard_normal(1000).astype(np.float32) * 1e3
    back = np.array([float(repr(host_value(v))) for v in values], np.float32)
    np.testing.assert_array_equal(back, values)  # bit for bit


def test_host_metrics_row():
    metrics = {"episode/count": np.float32(0), "episode/return": np.float32(3.0),
               "losses/value": np.float32(0.005)}
    row = host_metrics(metrics, 7, 3584, 796898.8310387591, 35.1839137410002)
    assert row == {"charts/iteration": 7, "charts/env_steps": 3584, "charts/sps": 796898.8,
                   "charts/wall_time_s": 35.184, "episode/count": 0.0, "episode/return": None,
                   "losses/value": 0.005}


def _check_outputs(run_dir, summary, cfg):
    rows = _rows(run_dir / "metrics.csv")
    assert len(rows) == cfg.num_iterations
    columns = list(rows[0])
    assert columns[: len(FIXED_METRICS)] == list(FIXED_METRICS)
    assert {"reward/distance", "termination/out_of_bounds"} <= set(columns)
    assert [int(r["charts/iteration"]) for r in rows] == list(range(1, cfg.num_iterations + 1))
    total = cfg.num_iterations * cfg.steps_per_iteration
    assert int(rows[-1]["charts/env_steps"]) == total
    assert any(p.name.startswith("events") for p in (run_dir / "tb").iterdir())
    saved = json.loads((run_dir / "summary.json").read_text())
    assert saved["env_steps"] == summary["env_steps"] == total
    for key in ("wall_time_s", "sps", "iterations", "losses/value", "eval/return"):
        assert key in saved, key
    network = json.loads((run_dir / "policy" / "network.json").read_text())
    assert network["hidden"] == [32, 32] and network["num_agents"] == 2
    assert json.loads((run_dir / "train_config.json").read_text()) == cfg.to_dict()
    assert Checkpointer(run_dir / "checkpoints").latest() == cfg.num_iterations


def _check_policy_round_trip(run_dir, in_memory):
    loaded = load_policy(run_dir / "policy")
    obs = jax.random.normal(jax.random.PRNGKey(3), (5, 7, 2, 4))
    actions = np.asarray(loaded(obs))
    assert actions.shape == (5, 7, 2, 1)
    np.testing.assert_array_equal(actions, np.asarray(in_memory(obs)))
    assert np.all(np.abs(actions) <= 1.0)


def test_trainer_solves_toy_task(tmp_path, toy_env):
    """One training run checks learning, the run folder and the exported policy.

    (One test rather than a shared fixture: pytest-xdist would train once per worker.)
    """
    cfg = tiny(total_env_steps=40 * tiny().steps_per_iteration, checkpoint_every=20)
    captured = {}

    def eval_fn(policy):
        captured["policy"] = policy
        return {"eval/return": rollout_return(toy_env, policy)}

    summary = train(toy_env, cfg, tmp_path, progress=False, eval_fn=eval_fn)
    random_policy = lambda obs: jax.random.uniform(  # noqa: E731
        jax.random.PRNGKey(7), obs.shape[:-1] + (1,), minval=-1.0, maxval=1.0)
    baseline = rollout_return(toy_env, random_policy)
    assert summary["eval/return"] > baseline + 4.0, (summary["eval/return"], baseline)
    assert summary["episode/return"] > baseline + 3.0, (summary["episode/return"], baseline)
    _check_outputs(tmp_path, summary, cfg)
    _check_policy_round_trip(tmp_path, captured["policy"])


def test_resume_reproduces_the_uninterrupted_run(tmp_path, toy_env):
    steps = tiny().steps_per_iteration
    straight = tmp_path / "straight"
    train(toy_env, tiny(total_env_steps=4 * steps), straight, progress=False)

    # Interrupted after iteration 3, when only the checkpoint of iteration 2 had been kept.
    broken = tmp_path / "broken"
    train(toy_env, tiny(total_env_steps=3 * steps), broken, progress=False)
    shutil.rmtree(broken / "checkpoints" / "3")
    assert len(_rows(broken / "metrics.csv")) == 3
    with pytest.raises(FileExistsError):
        train(toy_env, tiny(total_env_steps=4 * steps), broken, progress=False)
    with pytest.raises(ValueError, match="train.lr_actor"):
        train(toy_env, tiny(total_env_steps=4 * steps, lr_actor=1e-3), broken, resume=True,
              progress=False)
    # Fresh and restored states carry differently written shardings; the step is lowered for
    # the abstract state, so a resume is the fresh run's program (a persistent-cache hit).
    runners = [Runner(toy_env, tiny(total_env_steps=4 * steps), d, resume=True)
               for d in (broken, tmp_path / "fresh")]
    assert [r.resumed for r in runners] == [True, False]
    assert runners[0].lower().as_text() == runners[1].lower().as_text()
    for runner in runners:
        runner.checkpoints.close()
    train(toy_env, tiny(total_env_steps=4 * steps), broken, resume=True, progress=False)

    expected, resumed = _rows(straight / "metrics.csv"), _rows(broken / "metrics.csv")
    assert len(resumed) == 4
    assert RESPAWNED not in json.loads((broken / "summary.json").read_text())
    assert _without_timing(resumed) == _without_timing(expected)
    a = np.load(straight / "policy" / "weights.npz")
    b = np.load(broken / "policy" / "weights.npz")
    for name in a.files:
        np.testing.assert_array_equal(a[name], b[name])


def _assert_trees_equal(a, b):
    leaves_a, leaves_b = jax.tree_util.tree_leaves(a), jax.tree_util.tree_leaves(b)
    assert len(leaves_a) == len(leaves_b)
    for x, y in zip(leaves_a, leaves_b, strict=True):
        np.testing.assert_array_equal(np.asarray(x), np.asarray(y))


def test_a_checkpoint_without_env_states_resumes_on_fresh_envs(tmp_path, toy_env, capsys):
    """The env item (most of a checkpoint's bytes) can be left behind: the run resumes on envs
    spawned afresh, says so, and records the iteration in its checkpoints and summary."""
    steps = tiny().steps_per_iteration
    cfg = tiny(total_env_steps=2 * steps, checkpoint_every=1)
    train(toy_env, cfg, tmp_path, progress=False)
    algo, checkpoints = MAPPO(toy_env, cfg), Checkpointer(tmp_path / "checkpoints")
    saved, _ = checkpoints.restore(2, algo.abstract_state())
    shutil.rmtree(tmp_path / "checkpoints" / "2" / ENV_ITEM)
    light, meta = checkpoints.restore(2, algo.abstract_state())
    checkpoints.close()
    assert light.env_state is None and meta["iteration"] == 2
    _assert_trees_equal(light, saved.replace(env_state=None))
    fresh = algo.with_fresh_envs(light, cfg.seed)
    _assert_trees_equal(fresh.env_state, algo.with_fresh_envs(light, cfg.seed).env_state)
    assert not np.array_equal(fresh.env_state.obs["actor"], saved.env_state.obs["actor"])
    first = algo.init_state(cfg.seed).env_state  # keyed by the iteration: not the first spawn
    assert not np.array_equal(fresh.env_state.obs["actor"], first.obs["actor"])

    capsys.readouterr()
    summary = train(toy_env, tiny(total_env_steps=3 * steps, checkpoint_every=1), tmp_path,
                    resume=True, progress=False)
    assert "checkpoint 2 holds no env states; resuming on envs spawned afresh" in \
        capsys.readouterr().out
    assert summary[RESPAWNED] == [2]
    assert json.loads((tmp_path / "summary.json").read_text())[RESPAWNED] == [2]
    assert [int(r["charts/iteration"]) for r in _rows(tmp_path / "metrics.csv")] == [1, 2, 3]
    state, meta = Checkpointer(tmp_path / "checkpoints").restore(3, algo.abstract_state())
    assert meta[RESPAWNED] == [2] and state.env_state is not None
    # An exact resume (env states there) keeps the record.
    again = train(toy_env, tiny(total_env_steps=4 * steps, checkpoint_every=1), tmp_path,
                  resume=True, progress=False)
    assert again[RESPAWNED] == [2]


def test_a_checkpoint_of_one_item_still_restores(tmp_path, toy_env):
    """Checkpoints written before the env states had their own item (layout 1) restore."""
    algo = MAPPO(toy_env, tiny())
    state = algo.init_state(5)
    options = ocp.CheckpointManagerOptions(create=True, enable_async_checkpointing=False)
    manager = ocp.CheckpointManager(tmp_path.absolute(), options=options)
    manager.save(0, args=ocp.args.Composite(state=ocp.args.StandardSave(_non_empty(state)),
                                            meta=ocp.args.JsonSave({"iteration": 0})))
    manager.wait_until_finished()
    manager.close()
    restored, meta = Checkpointer(tmp_path).restore(0, algo.abstract_state())
    assert meta == {"iteration": 0}
    _assert_trees_equal(restored, state)


def test_divergence_stops_with_a_clean_checkpoint(tmp_path, toy_env):
    cfg = tiny(checkpoint_every=1, total_env_steps=5 * tiny().steps_per_iteration)
    env = NaNRewardAfter(toy_env, steps=2 * cfg.rollout_steps)  # NaN from iteration 3 on
    with pytest.raises(TrainingDiverged, match=r"iteration 3: non-finite env/reward.*iteration 2"):
        train(env, cfg, tmp_path, progress=False)
    checkpoints = Checkpointer(tmp_path / "checkpoints")
    assert checkpoints.latest() == 2
    algo = MAPPO(env, cfg)
    state, meta = checkpoints.restore(2, algo.abstract_state())
    assert meta["iteration"] == 2 and int(state.iteration) == 2
    leaves = jax.tree_util.tree_leaves(state)
    assert all(bool(jnp.all(jnp.isfinite(x))) for x in leaves
               if jnp.issubdtype(x.dtype, jnp.inexact))
    assert len(_rows(tmp_path / "metrics.csv")) == 2
    assert not (tmp_path / "summary.json").exists()


def _cut(path):
    """Truncate a file to half its size (a copy interrupted mid-write)."""
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


def test_resume_falls_back_past_unreadable_checkpoints(tmp_path, toy_env, capsys):
    steps = tiny().steps_per_iteration
    cfg = tiny(total_env_steps=3 * steps, checkpoint_every=1)
    train(toy_env, cfg, tmp_path, progress=False)
    # Every array data file of checkpoint 3, not only the largest file: how orbax splits the
    # arrays over data files depends on write timing, so the largest file can be _sharding,
    # which a restore does not read (a load-dependent flake until session 17).
    data_files = [p for p in (tmp_path / "checkpoints" / "3" / "state").rglob("*")
                  if p.is_file() and p.parent.name == "d"]
    assert data_files
    for data_file in data_files:
        _cut(data_file)
    meta_json = tmp_path / "checkpoints" / "2" / "meta" / "metadata"
    _cut(meta_json)
    capsys.readouterr()

    more = dataclasses.replace(cfg, total_env_steps=4 * steps)
    train(toy_env, more, tmp_path, resume=True, progress=False)
    said = capsys.readouterr().out
    assert "resuming from checkpoint 1" in said
    assert f"2: {meta_json}: JSONDecodeError" in said and "3: " in said
    assert sorted(p.name for p in (tmp_path / "unreadable_checkpoints").iterdir()) == ["2", "3"]
    assert [int(r["charts/iteration"]) for r in _rows(tmp_path / "metrics.csv")] == [1, 2, 3, 4]
    assert Checkpointer(tmp_path / "checkpoints").latest() == 4

    for step in (1, 2, 3, 4):
        _cut(tmp_path / "checkpoints" / str(step) / "meta" / "metadata")
    with pytest.raises(UnreadableCheckpoints, match=r"4: .*4/meta/metadata.* \| 1: .*1/meta"):
        train(toy_env, dataclasses.replace(cfg, total_env_steps=5 * steps), tmp_path,
              resume=True, progress=False)

