"""Reference NumPy inference of an exported actor (`policy/`: network.json + weights.npz).

The trainer already writes a dependency-light artefact: the network config as JSON and every
array in one .npz (Dense kernels `[in, out]` and biases, the actor's observation mean and std).
This module needs nothing but NumPy to run it, and does exactly what the JAX policy
(`multilift.train.networks.make_policy_fn`) does: standardise and clip the observation, run the
MLP (activation after every layer but the last), take the Gaussian's mean (deterministic), clip
it to [-1, 1]. It computes in float32; a bfloat16-trained actor is run at float32 here.
"""

import dataclasses
import json
from collections.abc import Callable
from pathlib import Path

import numpy as np

NETWORK_FILE = "network.json"
WEIGHTS_FILE = "weights.npz"
POLICY_DIR = "policy"  # a run folder's exported actor (network.json, weights.npz)
OBS_MEAN, OBS_STD = "obs_normalizer/mean", "obs_normalizer/std"
_LAYER = "actor/mlp/params/hidden_{}/{}"


def _elu(x):
    return np.where(x > 0, x, np.expm1(np.minimum(x, 0.0)))


def _swish(x):
    return x / (1.0 + np.exp(-x))


ACTIVATIONS: dict[str, Callable[[np.ndarray], np.ndarray]] = {
    "elu": _elu,
    "relu": lambda x: np.maximum(x, 0.0),
    "tanh": np.tanh,
    "swish": _swish,
    "silu": _swish,
}


@dataclasses.dataclass(frozen=True)
class NumpyPolicy:
    """Deterministic actor: obs [..., D] (one row per agent) -> action [..., A] in [-1, 1]."""

    kernels: tuple[np.ndarray, ...]  # [in, out] per layer
    biases: tuple[np.ndarray, ...]
    activation: str
    obs_mean: np.ndarray  # [D]
    obs_std: np.ndarray  # [D]
    obs_clip: float
    normalize_observations: bool

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        x = np.asarray(obs, np.float32)
        if self.normalize_observations:
            x = np.clip((x - self.obs_mean) / self.obs_std, -self.obs_clip, self.obs_clip)
        act = ACTIVATIONS[self.activation]
        last = len(self.kernels) - 1
        for i, (w, b) in enumerate(zip(self.kernels, self.biases, strict=True)):
            x = x @ w + b
            if i < last:
                x = act(x)
        return np.clip(x, -1.0, 1.0)


def load_numpy_policy(path: Path) -> NumpyPolicy:
    """Read a policy folder written by `multilift.train.checkpoint.save_policy`."""
    path = Path(path)
    spec = json.loads((path / NETWORK_FILE).read_text())
    if spec["activation"] not in ACTIVATIONS:
        raise ValueError(f"{path / NETWORK_FILE}: activation={spec['activation']!r} is not one "
                         f"of {sorted(ACTIVATIONS)}")
    layers = len(spec["hidden"]) + 1
    with np.load(path / WEIGHTS_FILE) as w:
        kernels = tuple(w[_LAYER.format(i, "kernel")].astype(np.float32) for i in range(layers))
        biases = tuple(w[_LAYER.format(i, "bias")].astype(np.float32) for i in range(layers))
        mean, std = w[OBS_MEAN].astype(np.float32), w[OBS_STD].astype(np.float32)
    if kernels[0].shape[0] != spec["obs_size"] or kernels[-1].shape[1] != spec["action_size"]:
        raise ValueError(f"{path}: weights do not match obs_size={spec['obs_size']}, "
                         f"action_size={spec['action_size']} of {NETWORK_FILE}")
    return NumpyPolicy(kernels, biases, spec["activation"], mean, std, float(spec["obs_clip"]),
                       bool(spec["normalize_observations"]))
