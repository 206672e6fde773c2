"""Orbax checkpoints of the full training state, and the exported policy folder.

run_dir/checkpoints/<iteration>/  full TrainState (+ JSON metadata) for resuming:
  state/  everything but the env states (networks, optimisers, normalisers, key, iteration)
  env/    the env states, [num_envs, ...]: most of the bytes (tens of MB at 4,096 envs); a
          checkpoint without it (copied between machines without it) still resumes, on envs
          spawned afresh, and the restored state's env_state is then None
  meta/   JSON: config, iteration, env steps, wall time, layout
run_dir/unreadable_checkpoints/<iteration>/  a checkpoint that failed to restore, moved aside
run_dir/policy/                   network.json + weights.npz: the actor, rebuildable from disk alone
"""

import json
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

import jax
import numpy as np
import orbax.checkpoint as ocp
from flax import traverse_util

from multilift.export.numpy_policy import NETWORK_FILE, WEIGHTS_FILE
from multilift.export.numpy_policy import OBS_MEAN as _OBS_MEAN
from multilift.export.numpy_policy import OBS_STD as _OBS_STD
from multilift.train.networks import ActorSpec, make_policy_fn


def _non_empty(tree: Any) -> dict[str, Any]:
    """Leaves with at least one element, keyed by position (orbax refuses zero-size arrays)."""
    leaves = jax.tree_util.tree_leaves(tree)
    return {str(i): leaf for i, leaf in enumerate(leaves) if np.prod(leaf.shape) > 0}


def _with_empty(abstract: Any, saved: dict[str, Any]) -> Any:
    """Rebuild the full pytree of `abstract` from saved leaves, zero-size leaves made anew."""
    leaves, treedef = jax.tree_util.tree_flatten(abstract)
    full = [saved[str(i)] if str(i) in saved
            else jax.device_put(np.zeros(leaf.shape, leaf.dtype), leaf.sharding)
            for i, leaf in enumerate(leaves)]
    return jax.tree_util.tree_unflatten(treedef, full)


UNREADABLE_DIR = "unreadable_checkpoints"  # beside the checkpoints folder
_JSON_FILES = ("_CHECKPOINT_METADATA", "_METADATA", "metadata")  # orbax's JSON files
ENV_ITEM = "env"  # the checkpoint item holding the env states
# Layout 2 keeps the env states in their own item; layout 1 (no "layout" in meta) had one item.
_LAYOUT_KEY, _LAYOUT = "layout", 2


def _without_env(state: Any) -> Any:
    """The TrainState without its env states (the checkpoint's `state` item)."""
    return state.replace(env_state=None)


class UnreadableCheckpoints(RuntimeError):
    """No checkpoint of a run folder could be restored (each one's error is in the message)."""


def _unreadable_json(step_dir: Path) -> list[str]:
    """The JSON files of a checkpoint folder that do not parse (orbax does not name them)."""
    bad = []
    for path in sorted(p for p in step_dir.rglob("*") if p.name in _JSON_FILES):
        try:
            json.loads(path.read_text())
        except (ValueError, UnicodeDecodeError) as err:
            bad.append(f"{path}: {type(err).__name__}: {err}")
    return bad


def _listed(errors: list[tuple[int, str]]) -> str:
    return " | ".join(f"{step}: {error.splitlines()[0]}" for step, error in errors)


class Checkpointer:
    """Synchronous orbax CheckpointManager keyed by iteration."""

    def __init__(self, directory: Path, keep: int | None = None):
        options = ocp.CheckpointManagerOptions(
            max_to_keep=keep, create=True, enable_async_checkpointing=False
        )
        self.manager = ocp.CheckpointManager(Path(directory).absolute(), options=options)

    def latest(self) -> int | None:
        """Newest saved iteration, or None."""
        return self.manager.latest_step()

    def save(self, iteration: int, state: Any, meta: dict) -> None:
        """Write `state` (a TrainState) and JSON `meta` under checkpoints/<iteration>."""
        self.manager.save(
            iteration,
            args=ocp.args.Composite(
                state=ocp.args.StandardSave(_non_empty(_without_env(state))),
                **{ENV_ITEM: ocp.args.StandardSave(_non_empty(state.env_state))},
                meta=ocp.args.JsonSave({**meta, _LAYOUT_KEY: _LAYOUT})),
        )
        self.manager.wait_until_finished()

    def restore(self, iteration: int, abstract_state: Any) -> tuple[Any, dict]:
        """(state laid out like `abstract_state`, meta) of a saved iteration; the state's
        env_state is None where the checkpoint has no env item (see the module docstring)."""
        meta = self.manager.restore(
            iteration, args=ocp.args.Composite(meta=ocp.args.JsonRestore()))["meta"]
        if meta.get(_LAYOUT_KEY) is None:  # layout 1: one item of every leaf
            restored = self.manager.restore(iteration, args=ocp.args.Composite(
                state=ocp.args.StandardRestore(_non_empty(abstract_state))))
            return _with_empty(abstract_state, restored["state"]), meta
        abstract_rest = _without_env(abstract_state)
        items = {"state": ocp.args.StandardRestore(_non_empty(abstract_rest))}
        has_env = (Path(self.manager.directory) / str(iteration) / ENV_ITEM).is_dir()
        if has_env:
            items[ENV_ITEM] = ocp.args.StandardRestore(_non_empty(abstract_state.env_state))
        restored = self.manager.restore(iteration, args=ocp.args.Composite(**items))
        state = _with_empty(abstract_rest, restored["state"])
        if has_env:
            state = state.replace(env_state=_with_empty(abstract_state.env_state,
                                                        restored[ENV_ITEM]))
        return state, meta

    def restore_newest(self, abstract_state: Any) -> tuple[int, Any, dict]:
        """(iteration, state, meta) of the newest checkpoint that restores.

        Newer checkpoints that fail (a truncated file, a cut JSON) are moved to
        ../unreadable_checkpoints/<iteration> (so the run can save that iteration again) and
        named in a printed line; UnreadableCheckpoints names every error when none restores.
        """
        directory = Path(self.manager.directory)
        errors = []
        for step in sorted(self.manager.all_steps(), reverse=True):
            try:
                state, meta = self.restore(step, abstract_state)
            except Exception as err:  # any corruption: orbax, tensorstore and json all differ
                files = _unreadable_json(directory / str(step))
                errors.append((step, "; ".join(files) if files
                               else f"{directory / str(step)}: {type(err).__name__}: {err}"))
                continue
            if errors:
                self._move_aside([bad for bad, _ in errors])
                print(f"[multilift] resuming from checkpoint {step} ({directory / str(step)}): "
                      f"newer checkpoint(s) could not be read and were moved to "
                      f"{directory.parent / UNREADABLE_DIR}: " + _listed(errors), flush=True)
            return step, state, meta
        raise UnreadableCheckpoints(f"no checkpoint in {directory} could be restored: "
                                    + _listed(errors))

    def _move_aside(self, steps: list[int]) -> None:
        directory = Path(self.manager.directory)
        aside = directory.parent / UNREADABLE_DIR
        aside.mkdir(exist_ok=True)
        for step in steps:
            target = aside / str(step)
            if target.exists():
                shutil.rmtree(target)
            shutil.move(directory / str(step), target)
        self.manager.reload()

    def close(self) -> None:
        """Release the manager's resources."""
        self.manager.close()


def save_policy(path: Path, spec: ActorSpec, params: Any, obs_mean: np.ndarray,
                obs_std: np.ndarray) -> None:
    """Write network.json and weights.npz (actor params + actor observation normaliser)."""
    path = Path(path)
    path.mkdir(parents=True, exist_ok=True)
    flat = traverse_util.flatten_dict(jax.device_get(params), sep="/")
    arrays = {f"actor/{k}": np.asarray(v) for k, v in flat.items()}
    arrays[_OBS_MEAN] = np.asarray(obs_mean)
    arrays[_OBS_STD] = np.asarray(obs_std)
    np.savez(path / WEIGHTS_FILE, **arrays)
    (path / NETWORK_FILE).write_text(json.dumps(spec.to_dict(), indent=2) + "\n")


def _expected_shapes(spec: ActorSpec) -> dict[str, tuple[int, ...]]:
    """The weights.npz array shapes network.json implies (Dense kernels [in, out])."""
    sizes = (spec.obs_size, *spec.hidden, spec.action_size)
    shapes = {_OBS_MEAN: (spec.obs_size,), _OBS_STD: (spec.obs_size,),
              "actor/log_std": (spec.action_size,)}
    for i, (n_in, n_out) in enumerate(zip(sizes[:-1], sizes[1:], strict=True)):
        shapes[f"actor/mlp/params/hidden_{i}/kernel"] = (n_in, n_out)
        shapes[f"actor/mlp/params/hidden_{i}/bias"] = (n_out,)
    return shapes


def _check_weights(path: Path, spec: ActorSpec, arrays: dict[str, np.ndarray]) -> None:
    """Raise ValueError naming each array of weights.npz that network.json does not imply."""
    expected = _expected_shapes(spec)
    found = {k: tuple(v.shape) for k, v in arrays.items()}
    wrong = [f"{k}: {found.get(k, 'missing')} (expected {shape})"
             for k, shape in expected.items() if found.get(k) != shape]
    wrong += [f"{k}: {found[k]} (not in the network)" for k in sorted(set(found) - set(expected))]
    if wrong:
        raise ValueError(f"{path / WEIGHTS_FILE} does not match {path / NETWORK_FILE} "
                         f"(obs_size={spec.obs_size}, hidden={list(spec.hidden)}, "
                         f"action_size={spec.action_size}): " + "; ".join(wrong))


def check_policy_fits(path: Path, spec: ActorSpec, env: Any) -> None:
    """Raise ValueError naming both sides where the policy's sizes differ from the env's.

    env: anything with `num_agents`, `action_size` and `observation_size["actor"]`
    (a MultiLiftEnv; its `cfg` is described when present)."""
    mine = {"num_agents": spec.num_agents, "obs_size": spec.obs_size,
            "action_size": spec.action_size}
    theirs = {"num_agents": env.num_agents, "obs_size": env.observation_size["actor"],
              "action_size": env.action_size}
    differ = [f"{k}: policy {mine[k]}, env {theirs[k]}" for k in mine if mine[k] != theirs[k]]
    if differ:
        cfg = getattr(env, "cfg", None)
        task = (f" (team.num_mavs={cfg.team.num_mavs}, action_space={cfg.action_space}, "
                f"observation={cfg.observation}, history={cfg.history})" if cfg else "")
        raise ValueError(f"the policy in {path} does not fit the env{task}: "
                         + "; ".join(differ))


def load_policy(path: Path, env: Any = None) -> Callable[[jax.Array], jax.Array]:
    """Rebuild the deterministic policy obs_actor [..., N, Da] -> action [..., N, A] from disk.

    The weights are checked against network.json, and (env given) network.json against the
    env the policy will run in; a mismatch raises ValueError naming both, before any jax work.
    """
    path = Path(path)
    spec = ActorSpec.from_dict(json.loads((path / NETWORK_FILE).read_text()))
    if env is not None:
        check_policy_fits(path, spec, env)
    with np.load(path / WEIGHTS_FILE) as weights:
        arrays = {k: weights[k] for k in weights.files}
    _check_weights(path, spec, arrays)
    params = traverse_util.unflatten_dict(
        {k.removeprefix("actor/"): v for k, v in arrays.items() if k.startswith("actor/")},
        sep="/",
    )
    return make_policy_fn(spec, params, arrays[_OBS_MEAN], arrays[_OBS_STD])
