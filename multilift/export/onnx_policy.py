"""ONNX export of an exported actor (`policy/`: network.json + weights.npz).

`python -m multilift.export.onnx_policy <policy folder> [--out policy.onnx]` writes the
deterministic actor as one ONNX graph, what an onboard runtime (onnxruntime, TensorRT, ...)
loads: input `obs` float32 [batch, D] (one row per agent), output `action` float32 [batch, A].
The graph does exactly what the JAX policy (`multilift.train.networks.make_policy_fn`) and the
NumPy reference (`numpy_policy`) do: standardise the observation with the saved running mean
and std and clip it to +-obs_clip (when the actor was trained with normalisation), the MLP
(activation after every layer but the last), the Gaussian's mean, clipped to [-1, 1]. Weights
are float32 (a bfloat16-trained actor runs at float32 here, as in the NumPy reference).
"""

import argparse
from pathlib import Path

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

from multilift.export.numpy_policy import POLICY_DIR, NumpyPolicy, load_numpy_policy

ONNX_FILE = "policy.onnx"
OPSET = 17
IR_VERSION = 8  # read by every onnxruntime since 1.10
INPUT, OUTPUT = "obs", "action"


def _activation(name: str, x: str, out: str) -> list[onnx.NodeProto]:
    """Nodes computing activation `name` of tensor x into tensor out."""
    if name == "elu":
        return [helper.make_node("Elu", [x], [out], alpha=1.0)]
    if name == "relu":
        return [helper.make_node("Relu", [x], [out])]
    if name == "tanh":
        return [helper.make_node("Tanh", [x], [out])]
    if name in ("swish", "silu"):  # x * sigmoid(x)
        return [helper.make_node("Sigmoid", [x], [f"{out}_sigmoid"]),
                helper.make_node("Mul", [x, f"{out}_sigmoid"], [out])]
    raise ValueError(f"activation={name!r} has no ONNX form here; allowed: elu, relu, tanh, "
                     "swish, silu")


def policy_graph(policy: NumpyPolicy, name: str = "multilift_actor") -> onnx.ModelProto:
    """The ONNX model of a loaded actor: obs [batch, D] -> action [batch, A] in [-1, 1]."""
    weights: list[onnx.TensorProto] = []

    def const(tensor_name: str, value) -> str:
        weights.append(numpy_helper.from_array(np.asarray(value, np.float32), tensor_name))
        return tensor_name

    nodes, x = [], INPUT
    if policy.normalize_observations:
        nodes += [
            helper.make_node("Sub", [x, const("obs_mean", policy.obs_mean)], ["obs_centred"]),
            helper.make_node("Div", ["obs_centred", const("obs_std", policy.obs_std)],
                             ["obs_scaled"]),
            helper.make_node("Clip", ["obs_scaled", const("obs_clip_min", -policy.obs_clip),
                                      const("obs_clip_max", policy.obs_clip)], ["obs_norm"]),
        ]
        x = "obs_norm"
    last = len(policy.kernels) - 1
    for i, (kernel, bias) in enumerate(zip(policy.kernels, policy.biases, strict=True)):
        nodes += [helper.make_node("MatMul", [x, const(f"hidden_{i}/kernel", kernel)],
                                   [f"hidden_{i}/matmul"]),
                  helper.make_node("Add", [f"hidden_{i}/matmul", const(f"hidden_{i}/bias", bias)],
                                   [f"hidden_{i}/out"])]
        x = f"hidden_{i}/out"
        if i < last:
            nodes += _activation(policy.activation, x, f"hidden_{i}/act")
            x = f"hidden_{i}/act"
    nodes.append(helper.make_node("Clip", [x, const("action_min", -1.0),
                                           const("action_max", 1.0)], [OUTPUT]))
    obs_size, action_size = policy.kernels[0].shape[0], policy.kernels[-1].shape[1]
    graph = helper.make_graph(
        nodes, name,
        [helper.make_tensor_value_info(INPUT, TensorProto.FLOAT, ["batch", obs_size])],
        [helper.make_tensor_value_info(OUTPUT, TensorProto.FLOAT, ["batch", action_size])],
        initializer=weights)
    model = helper.make_model(graph, producer_name="multilift",
                              opset_imports=[helper.make_opsetid("", OPSET)])
    model.ir_version = IR_VERSION
    onnx.checker.check_model(model, full_check=True)
    return model


def export_onnx(folder: Path, out: Path | None = None) -> Path:
    """Write the policy folder's actor as ONNX (default `<folder>/policy.onnx`); its path."""
    out = Path(out) if out is not None else Path(folder) / ONNX_FILE
    onnx.save(policy_graph(load_numpy_policy(folder)), out)
    return out


class OnnxPolicy:
    """onnxruntime inference of an exported graph: obs [..., D] -> action [..., A]."""

    def __init__(self, path: Path, threads: int | None = None):
        import onnxruntime as ort

        options = ort.SessionOptions()
        if threads is not None:
            options.intra_op_num_threads = options.inter_op_num_threads = threads
        self.session = ort.InferenceSession(str(path), options,
                                            providers=["CPUExecutionProvider"])

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        obs = np.asarray(obs, np.float32)
        flat = obs.reshape(-1, obs.shape[-1])
        (action,) = self.session.run([OUTPUT], {INPUT: flat})
        return action.reshape(*obs.shape[:-1], action.shape[-1])


def main(argv: list[str] | None = None) -> Path:
    """CLI: python -m multilift.export.onnx_policy <policy folder> [--out file.onnx]."""
    p = argparse.ArgumentParser(prog="python -m multilift.export.onnx_policy",
                                description=__doc__.splitlines()[0])
    p.add_argument("folder", type=Path, help="a policy folder (network.json + weights.npz) "
                                             "or a run folder holding policy/")
    p.add_argument("--out", type=Path, default=None, help=f"default: <folder>/{ONNX_FILE}")
    args = p.parse_args(argv)
    folder = args.folder / POLICY_DIR if (args.folder / POLICY_DIR).is_dir() else args.folder
    path = export_onnx(folder, args.out)
    print(f"[multilift.export] {path}")
    return path


if __name__ == "__main__":
    main()
