"""The ONNX graph of an exported actor, run by onnxruntime, matches the JAX policy to 1e-5."""

import jax
import numpy as np
import pytest

from multilift.export.numpy_policy import load_numpy_policy
from multilift.export.onnx_policy import ONNX_FILE, OnnxPolicy, export_onnx, main
from multilift.train.checkpoint import load_policy, save_policy
from multilift.train.networks import ActorSpec, make_actor
from tests.export.test_numpy_policy import ATOL, COMMITTED, _as_float32, _observations


def _onnx_agrees_with_jax(folder, shape, tmp_path):
    """ONNX (float32) equals the JAX policy run in float32 on observations that also hit both
    clips; returns the actions."""
    path = export_onnx(folder, tmp_path / ONNX_FILE)
    obs = _observations(load_numpy_policy(folder), shape)
    actions = OnnxPolicy(path)(obs)
    assert actions.shape == shape[:-1] + (load_numpy_policy(folder).kernels[-1].shape[1],)
    bf16 = '"bfloat16"' in (folder / "network.json").read_text()
    jax_folder = _as_float32(folder, tmp_path) if bf16 else folder  # f32 on both sides
    np.testing.assert_allclose(actions, np.asarray(load_policy(jax_folder)(obs)), atol=ATOL)
    return actions


def test_committed_policy_agrees_with_jax(tmp_path):
    actions = _onnx_agrees_with_jax(COMMITTED, (16, 3, 135), tmp_path)
    assert np.any(np.abs(actions) == 1.0) and np.any(np.abs(actions) < 0.9)


@pytest.mark.parametrize("activation,normalize", [("elu", True), ("relu", True),
                                                  ("tanh", False), ("swish", True)])
def test_random_tiny_policy_agrees_with_jax(tmp_path, activation, normalize):
    spec = ActorSpec(obs_size=7, action_size=3, num_agents=2, hidden=(16, 8),
                     activation=activation, normalize_observations=normalize)
    params = make_actor(spec).init(jax.random.PRNGKey(1))
    params["mlp"]["params"]["hidden_2"]["kernel"] *= 300.0  # the action clip is exercised too
    rng = np.random.default_rng(2)
    save_policy(tmp_path / "policy", spec, params, rng.normal(size=7),
                rng.uniform(0.5, 2.0, size=7))
    actions = _onnx_agrees_with_jax(tmp_path / "policy", (32, 2, 7), tmp_path)
    assert np.any(np.abs(actions) == 1.0)


def test_cli_writes_the_graph_of_a_run_folder(tmp_path):
    spec = ActorSpec(obs_size=4, action_size=2, num_agents=1, hidden=(8,), activation="elu")
    save_policy(tmp_path / "policy", spec, make_actor(spec).init(jax.random.PRNGKey(0)),
                np.zeros(4), np.ones(4))
    path = main([str(tmp_path)])  # a run folder: its policy/ is exported
    assert path == tmp_path / "policy" / ONNX_FILE and path.stat().st_size > 0
    import onnx

    model = onnx.load(path)
    assert [i.name for i in model.graph.input] == ["obs"]
    assert [o.name for o in model.graph.output] == ["action"]
