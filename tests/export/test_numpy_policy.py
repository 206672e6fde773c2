"""The NumPy reference inference matches the JAX policy on the committed and a random actor."""

import json
import shutil
from pathlib import Path

import jax
import numpy as np
import pytest

from multilift.export.numpy_policy import load_numpy_policy
from multilift.train.checkpoint import load_policy, save_policy
from multilift.train.networks import ActorSpec, make_actor

COMMITTED = Path(__file__).resolve().parents[2] / "reports/policies/paper_accbr_partial_h3/policy"
ATOL = 1e-5  # float32 on both sides; differences are summation order only (~5e-7 seen)


def _observations(policy, shape, seed=0):
    """Observations around the normaliser (2 std) plus a few far outside (clip paths)."""
    rng = np.random.default_rng(seed)
    obs = policy.obs_mean + 2.0 * policy.obs_std * rng.normal(size=shape)
    obs[0] *= 50.0  # saturates the observation clip and the action clip
    return obs.astype(np.float32)


BF16_ATOL = 3e-2  # a bfloat16-trained actor in JAX keeps bf16 matmuls (8-bit mantissa)


def _as_float32(folder, tmp_path):
    """A copy of the policy folder whose network runs its matmuls in float32."""
    shutil.copytree(folder, tmp_path / "f32")
    spec = json.loads((tmp_path / "f32" / "network.json").read_text())
    (tmp_path / "f32" / "network.json").write_text(json.dumps({**spec, "dtype": "float32"}))
    return tmp_path / "f32"


def _agree(folder, shape, tmp_path=None):
    """NumPy (float32) equals the JAX policy in float32; a bf16 actor also stays near its bf16
    JAX inference."""
    numpy_policy, jax_policy = load_numpy_policy(folder), load_policy(folder)
    obs = _observations(numpy_policy, shape)
    actions = numpy_policy(obs)
    if json.loads((Path(folder) / "network.json").read_text())["dtype"] == "bfloat16":
        np.testing.assert_allclose(actions, np.asarray(jax_policy(obs)), atol=BF16_ATOL)
        jax_policy = load_policy(_as_float32(folder, tmp_path))
    np.testing.assert_allclose(actions, np.asarray(jax_policy(obs)), atol=ATOL)
    return actions


def test_committed_policy_agrees_with_jax(tmp_path):
    actions = _agree(COMMITTED, (16, 3, 135), tmp_path)
    assert actions.shape == (16, 3, 5) and np.all(np.abs(actions) <= 1.0)
    assert np.any(np.abs(actions) == 1.0) and np.any(np.abs(actions) < 0.9)


@pytest.mark.parametrize("activation", ["elu", "tanh"])
def test_random_tiny_policy_round_trips(tmp_path, activation):
    spec = ActorSpec(obs_size=7, action_size=3, num_agents=2, hidden=(16, 8),
                     activation=activation)
    params = make_actor(spec).init(jax.random.PRNGKey(1))
    # A large last layer, so the action clip is exercised too.
    params["mlp"]["params"]["hidden_2"]["kernel"] *= 300.0
    rng = np.random.default_rng(2)
    save_policy(tmp_path, spec, params, rng.normal(size=7), rng.uniform(0.5, 2.0, size=7))
    actions = _agree(tmp_path, (32, 2, 7))
    assert np.any(np.abs(actions) == 1.0)


def test_unknown_activation_is_refused_by_name(tmp_path):
    spec = ActorSpec(obs_size=3, action_size=1, num_agents=1, hidden=(4,), activation="gelu")
    save_policy(tmp_path, spec, make_actor(spec).init(jax.random.PRNGKey(0)), np.zeros(3),
                np.ones(3))
    with pytest.raises(ValueError, match="activation='gelu'"):
        load_numpy_policy(tmp_path)
