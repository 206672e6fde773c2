"""Orbax checkpoints of the full training state, and the exported policy folder.

run_dir/checkpoints/<iteration>/  full TrainState (+ JSON metadata) for resuming
run_dir/policy/                   network.json + weights.npz: the actor, rebuildable from disk alone
"""

import json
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
        """Write `state` (a pytree of arrays) and JSON `meta` under checkpoints/<iteration>."""
        self.manager.save(
            iteration,
            args=ocp.args.Composite(state=ocp.args.StandardSave(_non_empty(state)),
                                    meta=ocp.args.JsonSave(meta)),
        )
        self.manager.wait_until_finished()

    def restore(self, iteration: int, abstract_state: Any) -> tuple[Any, dict]:
        """(state laid out like `abstract_state`, meta) of a saved iteration."""
        restored = self.manager.restore(
            iteration,
            args=ocp.args.Composite(state=ocp.args.StandardRestore(_non_empty(abstract_state)),
                                    meta=ocp.args.JsonRestore()),
        )
        return _with_empty(abstract_state, restored["state"]), restored["meta"]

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


def load_policy(path: Path) -> Callable[[jax.Array], jax.Array]:
    """Rebuild the deterministic policy obs_actor [..., N, Da] -> action [..., N, A] from disk."""
    path = Path(path)
    spec = ActorSpec.from_dict(json.loads((path / NETWORK_FILE).read_text()))
    with np.load(path / WEIGHTS_FILE) as weights:
        arrays = {k: weights[k] for k in weights.files}
    params = traverse_util.unflatten_dict(
        {k.removeprefix("actor/"): v for k, v in arrays.items() if k.startswith("actor/")},
        sep="/",
    )
    return make_policy_fn(spec, params, arrays[_OBS_MEAN], arrays[_OBS_STD])
