"""Seeds in one program: each seed's update is its single-seed update, a diverged seed stops
alone, every seed writes (and resumes from) its own run folder."""

import csv
import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from multilift.train.checkpoint import ENV_ITEM, Checkpointer
from multilift.train.logger import TIMING_METRICS
from multilift.train.mappo import MAPPO
from multilift.train.runner import RESPAWNED, TrainingDiverged, train
from multilift.train.seeds import SeedsMAPPO, SeedsRunner, seed_slice, train_seeds
from tests.train.conftest import tiny
from tests.train.toy_env import NaNRewardAfter

SEEDS = (0, 1)
REPO = Path(__file__).resolve().parents[2]


def _close(a, b, rtol=1e-4, atol=1e-6):
    for x, y in zip(jax.tree_util.tree_leaves(a), jax.tree_util.tree_leaves(b), strict=True):
        np.testing.assert_allclose(np.asarray(x), np.asarray(y), rtol=rtol, atol=atol)


def test_seed_axis_step_is_each_seeds_own_step(toy_env):
    """Two steps of the seeded program equal two single-seed steps per seed; a seed whose
    state is not finite (or that is inactive) keeps its state and the other advances."""
    cfg = tiny()
    single, seeded = MAPPO(toy_env, cfg), SeedsMAPPO(toy_env, cfg, len(SEEDS))
    state = seeded.init_state(list(SEEDS))
    alone = [single.init_state(s) for s in SEEDS]
    _close(seed_slice(state, 1), alone[1], rtol=0, atol=0)
    active = jnp.ones(len(SEEDS), bool)
    for _ in range(2):
        state, metrics, health, advanced = seeded.training_step(state, active)
        assert np.asarray(advanced).tolist() == [True, True]
        for i in range(len(SEEDS)):
            alone[i], own, _ = single.training_step(alone[i])
            _close({k: v[i] for k, v in metrics.items()}, own)
    for i in range(len(SEEDS)):
        _close(seed_slice(state, i), alone[i])
    assert np.asarray(state.iteration).tolist() == [2, 2]

    poisoned = state.replace(actor_params=jax.tree_util.tree_map(
        lambda x: x.at[0].set(jnp.nan), state.actor_params))
    after, _, health, advanced = seeded.training_step(poisoned, active)
    assert np.asarray(advanced).tolist() == [False, True]
    assert not health["params/actor"][0] and health["params/actor"][1]
    assert int(after.iteration[0]) == 2 and int(after.iteration[1]) == 3
    _close(seed_slice(after, 1), single.training_step(alone[1])[0])
    frozen, *_ = seeded.training_step(state, jnp.array([True, False]))
    assert np.asarray(frozen.iteration).tolist() == [3, 2]


def _rows(path):
    with open(path, newline="") as f:
        return [{k: v for k, v in r.items() if k not in TIMING_METRICS}
                for r in csv.DictReader(f)]


def _assert_rows_close(a, b):
    assert len(a) == len(b) and list(a[0]) == list(b[0])
    for ra, rb in zip(a, b, strict=True):
        for key in ra:
            x, y = (np.nan if v == "" else float(v) for v in (ra[key], rb[key]))
            np.testing.assert_allclose(x, y, rtol=1e-4, atol=1e-6, err_msg=key)


@pytest.mark.slow
def test_seed_folders_match_sequential_runs_and_resume(tmp_path, toy_env):
    """Each seed's folder holds what its own single-seed run writes (metrics, checkpoints,
    policy); the set resumes from its folders (after losing its newest checkpoint)."""
    steps = tiny().steps_per_iteration
    cfgs = [tiny(seed=s, total_env_steps=3 * steps) for s in SEEDS]
    dirs = [tmp_path / f"seed={s}" for s in SEEDS]
    def scores(policies):  # a final held-out evaluation per seed (no periodic ones)
        return [{"eval/return": 10.0 + i} for i in range(len(policies))]

    summaries = train_seeds(toy_env, cfgs, dirs, progress=False, eval_fn=scores)
    for cfg, folder, summary in zip(cfgs, dirs, summaries, strict=True):
        alone = tmp_path / f"alone{cfg.seed}"
        expected = train(toy_env, cfg, alone, progress=False)
        _assert_rows_close(_rows(folder / "metrics.csv"), _rows(alone / "metrics.csv"))
        assert summary["env_steps"] == expected["env_steps"] == 3 * steps
        assert json.loads((folder / "train_config.json").read_text())["seed"] == cfg.seed
        a, b = (np.load(d / "policy" / "weights.npz") for d in (folder, alone))
        for name in a.files:
            np.testing.assert_allclose(a[name], b[name], rtol=1e-4, atol=1e-6)
        # A seed folder is an ordinary run folder: a single-seed run resumes it.
        state, meta = Checkpointer(folder / "checkpoints").restore(
            3, MAPPO(toy_env, cfg).abstract_state())
        assert meta["config"] == cfg.to_dict() and int(state.iteration) == 3

    finished = [_rows(d / "metrics.csv") for d in dirs]
    for folder in dirs:
        shutil.rmtree(folder / "checkpoints" / "3")
    with pytest.raises(FileExistsError):
        train_seeds(toy_env, cfgs, dirs, progress=False)
    shutil.rmtree(dirs[0] / "checkpoints" / "2")
    with pytest.raises(ValueError, match="same iteration"):
        train_seeds(toy_env, cfgs, dirs, resume=True, progress=False)
    shutil.rmtree(dirs[1] / "checkpoints" / "2")
    train_seeds(toy_env, cfgs, dirs, resume=True, progress=False, eval_fn=scores)
    for folder, before in zip(dirs, finished, strict=True):
        assert _rows(folder / "metrics.csv") == before  # bit for bit: same program, same state
        assert RESPAWNED not in json.loads((folder / "summary.json").read_text())

    # Checkpoints copied without their env states: each seed resumes on envs spawned afresh.
    for folder in dirs:
        shutil.rmtree(folder / "checkpoints" / "3" / ENV_ITEM)
    more = [tiny(seed=s, total_env_steps=4 * steps) for s in SEEDS]
    outcomes = train_seeds(toy_env, more, dirs, resume=True, progress=False)
    assert [outcome[RESPAWNED] for outcome in outcomes] == [[3], [3]]
    assert [len(_rows(folder / "metrics.csv")) for folder in dirs] == [4, 4]
    # The budget raised: the final evaluation at 3 iterations stays, as iteration 3's row.
    assert [_rows(folder / "metrics.csv")[2]["eval/return"] for folder in dirs] == ["10.0", "11.0"]


@pytest.mark.slow
def test_a_diverged_seed_stops_alone(tmp_path, toy_env):
    cfg = tiny(checkpoint_every=1, total_env_steps=4 * tiny().steps_per_iteration)
    # Seed 0's first reset key dooms it, seed 1's does not: NaN rewards from iteration 3 on.
    env = NaNRewardAfter(toy_env, steps=2 * cfg.rollout_steps, chance=0.5)
    cfgs = [tiny(checkpoint_every=1, total_env_steps=cfg.total_env_steps, seed=s)
            for s in (0, 1)]
    dirs = [tmp_path / "doomed", tmp_path / "healthy"]
    doomed, healthy = train_seeds(env, cfgs, dirs, progress=False)
    assert isinstance(doomed, TrainingDiverged)
    assert "iteration 3: non-finite env/reward" in str(doomed) and "iteration 2" in str(doomed)
    assert Checkpointer(dirs[0] / "checkpoints").latest() == 2
    assert len(_rows(dirs[0] / "metrics.csv")) == 2
    assert not (dirs[0] / "summary.json").exists()
    assert healthy["iterations"] == 4 and (dirs[1] / "policy" / "weights.npz").exists()
    assert len(_rows(dirs[1] / "metrics.csv")) == 4


def test_seeds_refuse_configs_that_differ_beyond_the_seed(tmp_path, toy_env):
    with pytest.raises(ValueError, match=r"seed 1 differs in \['train.lr_actor'\]"):
        train_seeds(toy_env, [tiny(seed=0), tiny(seed=1, lr_actor=1e-3)],
                    [tmp_path / "a", tmp_path / "b"], progress=False)
    with pytest.raises(ValueError, match="repeat a seed"):
        train_seeds(toy_env, [tiny(seed=0), tiny(seed=0)], [tmp_path / "a", tmp_path / "b"],
                    progress=False)


_TWO_DEVICES = textwrap.dedent("""
    import json, sys
    import jax
    import numpy as np
    from multilift.train.mappo import MAPPO
    from multilift.train.seeds import SeedsMAPPO, seed_slice
    from tests.train.conftest import tiny
    from tests.train.toy_env import make_toy_env

    assert jax.local_device_count() == 2, jax.devices()
    env, cfg = make_toy_env(16), tiny(num_devices=2, epochs=2)
    single, seeded = MAPPO(env, cfg), SeedsMAPPO(env, cfg, 2)
    state = seeded.init_state([0, 1])
    obs = state.env_state.obs["actor"]
    state, *_ = seeded.training_step(state, jax.numpy.ones(2, bool))
    gaps = []
    for i in (0, 1):
        alone, *_ = single.training_step(single.init_state(i))
        gaps += [float(np.max(np.abs(np.asarray(a) - np.asarray(b)) / (1 + np.abs(b))))
                 for a, b in zip(
            jax.tree_util.tree_leaves(seed_slice(state, i)), jax.tree_util.tree_leaves(alone))]
    print("RESULT" + json.dumps({"gap": max(gaps), "devices": len(obs.sharding.device_set),
                                 "rows": obs.addressable_shards[0].data.shape[:2]}))
""")


@pytest.mark.slow
def test_seeds_split_their_envs_over_two_devices(tmp_path):
    env = {**os.environ, "XLA_FLAGS": "--xla_force_host_platform_device_count=2",
           "JAX_PLATFORMS": "cpu", "PYTHONPATH": str(REPO)}
    proc = subprocess.run([sys.executable, "-c", _TWO_DEVICES], env=env, cwd=REPO,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-4000:]
    line = next(x for x in proc.stdout.splitlines() if x.startswith("RESULT"))
    result = json.loads(line.removeprefix("RESULT"))
    assert result["devices"] == 2 and result["rows"] == [2, 16]  # [seeds, envs per device]
    assert result["gap"] < 1e-5, result  # relative, as the other tests' 1e-4 / 1e-6


def test_resumed_seeds_lower_to_the_fresh_seeds_program(tmp_path, toy_env):
    """Seeds stacked from restored checkpoints lower to the fresh seeds' program (one
    persistent-cache entry), as a single run does."""
    steps = tiny().steps_per_iteration
    more = [tiny(seed=s, total_env_steps=2 * steps) for s in SEEDS]
    done = [tmp_path / f"done{s}" for s in SEEDS]
    program = SeedsMAPPO(toy_env, more[0], len(SEEDS))
    start = program.init_state(list(SEEDS))
    for i, (cfg, folder) in enumerate(zip(more, done, strict=True)):  # as iteration 1 saves
        checkpoints = Checkpointer(folder / "checkpoints")
        checkpoints.save(1, seed_slice(start, i), {"config": cfg.to_dict(), "iteration": 1,
                                                   "env_steps": steps, "wall_time_s": 1.0})
        checkpoints.close()
    resumed = SeedsRunner(toy_env, more, done, resume=True)
    fresh = SeedsRunner(toy_env, more, [tmp_path / f"fresh{s}" for s in SEEDS], resume=False)
    assert resumed.resumed and not fresh.resumed
    active = np.ones(len(SEEDS), bool)
    assert resumed.lower(active).as_text() == fresh.lower(active).as_text()
    for folder in resumed.folders + fresh.folders:
        folder.checkpoints.close()
