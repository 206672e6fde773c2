"""MCAP log of one evaluation repetition: JSON messages, Foxglove well-known schemas for poses.

Foxglove opens the file without plugins: poses and `/tf` use `foxglove.PoseInFrame` and
`foxglove.FrameTransforms`; the rest use small `multilift.*` JSON schemas. Quaternions are
(w, x, y, z) in the series and (x, y, z, w) in the file, as Foxglove expects.
"""

import json
from pathlib import Path

import numpy as np
from mcap.reader import make_reader
from mcap.writer import Writer

WORLD_FRAME = "world"
PERTURBATION_PREFIX = "perturbation/"
_NS_PER_S = 1_000_000_000

# Axis names of each series; a named axis must agree across series, an int is a fixed width.
SERIES_SHAPES = {
    "t": ("T",),
    "load_pos": ("T", 3),
    "load_quat": ("T", 4),
    "goal_pos": ("T", 3),
    "goal_quat": ("T", 4),
    "mav_pos": ("T", "N", 3),
    "mav_quat": ("T", "N", 4),
    "mav_vel": ("T", "N", 3),
    "action": ("T", "N", "A"),
    "rotor_thrust": ("T", "N", 4),
    "tension": ("T", "N"),
}

_TIME = {
    "type": "object",
    "title": "time",
    "properties": {
        "sec": {"type": "integer", "minimum": 0},
        "nsec": {"type": "integer", "minimum": 0, "maximum": _NS_PER_S - 1},
    },
}
_XYZ = {axis: {"type": "number"} for axis in "xyz"}
_VECTOR3 = {"title": "foxglove.Vector3", "type": "object", "properties": _XYZ}
_QUATERNION = {
    "title": "foxglove.Quaternion",
    "type": "object",
    "properties": {axis: {"type": "number"} for axis in "xyzw"},
}
_NUMBERS = {"type": "array", "items": {"type": "number"}}
_FRAME_TRANSFORM = {
    "title": "foxglove.FrameTransform",
    "type": "object",
    "properties": {
        "timestamp": _TIME,
        "parent_frame_id": {"type": "string"},
        "child_frame_id": {"type": "string"},
        "translation": _VECTOR3,
        "rotation": _QUATERNION,
    },
}


def _stamped(title: str, description: str, **fields) -> dict:
    return {
        "title": title,
        "description": description,
        "type": "object",
        "properties": {"timestamp": _TIME, **fields},
    }


SCHEMAS = {
    "foxglove.PoseInFrame": {
        "title": "foxglove.PoseInFrame",
        "type": "object",
        "properties": {
            "timestamp": _TIME,
            "frame_id": {"type": "string"},
            "pose": {
                "title": "foxglove.Pose",
                "type": "object",
                "properties": {"position": _VECTOR3, "orientation": _QUATERNION},
            },
        },
    },
    "foxglove.FrameTransforms": {
        "title": "foxglove.FrameTransforms",
        "type": "object",
        "properties": {"transforms": {"type": "array", "items": _FRAME_TRANSFORM}},
    },
    "multilift.Vector3Stamped": _stamped("multilift.Vector3Stamped", "World-frame velocity, m/s",
                                         **_XYZ),
    "multilift.Actions": _stamped("multilift.Actions", "Policy action [N MAVs][A]",
                                  actions={"type": "array", "items": _NUMBERS}),
    "multilift.RotorThrusts": _stamped("multilift.RotorThrusts", "Rotor thrusts [N MAVs][4], N",
                                       thrusts={"type": "array", "items": _NUMBERS}),
    "multilift.CableTensions": _stamped("multilift.CableTensions", "Cable tensions [N MAVs], N",
                                        tensions=_NUMBERS),
    "multilift.Perturbation": _stamped(
        "multilift.Perturbation", "Perturbation name -> values",
        values={"type": "object", "additionalProperties": _NUMBERS},
    ),
    "multilift.Meta": {
        "title": "multilift.Meta",
        "description": "Scenario, seed, hardware and other run facts",
        "type": "object",
        "properties": {"meta": {"type": "object"}},
    },
}


def _check_shapes(arrays: dict[str, np.ndarray], shapes: dict[str, tuple]) -> None:
    """Raise ValueError naming the first series that is missing or disagrees on an axis."""
    sizes: dict[str, int] = {}
    for key, axes in shapes.items():
        if key not in arrays:
            raise ValueError(f"series is missing {key!r}")
        shape = arrays[key].shape
        expected = tuple(sizes.setdefault(a, n) if isinstance(a, str) else a
                         for a, n in zip(axes, shape, strict=False))
        if len(shape) != len(axes) or shape != expected:
            raise ValueError(f"series {key!r} has shape {shape}, expected {axes} with {sizes}")


def _validated(series: dict[str, np.ndarray]) -> dict[str, list]:
    """Check shapes, finiteness and t >= 0; return every series as nested float lists."""
    shapes = dict(SERIES_SHAPES)
    # Each perturbation has its own width k, hence an axis named after the key.
    shapes.update({k: ("T", k) for k in series if k.startswith(PERTURBATION_PREFIX)})
    arrays = {k: np.asarray(series[k], dtype=float) for k in shapes if k in series}
    _check_shapes(arrays, shapes)
    for key, array in arrays.items():
        if not np.isfinite(array).all():
            raise ValueError(f"series {key!r} holds NaN or inf, which JSON cannot carry")
    if (arrays["t"] < 0).any():
        raise ValueError("series 't' holds negative times; MCAP log times are unsigned")
    return {k: a.tolist() for k, a in arrays.items()}


def _nanoseconds(t: float) -> int:
    return round(t * _NS_PER_S)


def _stamp(t: float) -> dict:
    sec, nsec = divmod(_nanoseconds(t), _NS_PER_S)
    return {"sec": sec, "nsec": nsec}


def _xyz(v: list) -> dict:
    return {"x": v[0], "y": v[1], "z": v[2]}


def _xyzw(q: list) -> dict:
    """Foxglove quaternion from our (w, x, y, z)."""
    return {"x": q[1], "y": q[2], "z": q[3], "w": q[0]}


def _bodies(s: dict[str, list], k: int) -> dict[str, tuple[list, list]]:
    """Frame name -> (position [3], quaternion (w, x, y, z)) at step k."""
    mavs = zip(s["mav_pos"][k], s["mav_quat"][k], strict=True)
    return {
        "load": (s["load_pos"][k], s["load_quat"][k]),
        "goal": (s["goal_pos"][k], s["goal_quat"][k]),
        **{f"mav{i}": pose for i, pose in enumerate(mavs)},
    }


def _step_messages(s: dict[str, list], k: int) -> dict[str, dict]:
    """Topic -> message of step k."""
    stamp = _stamp(s["t"][k])
    bodies = _bodies(s, k)
    msgs = {
        f"/{name}/pose": {"timestamp": stamp, "frame_id": WORLD_FRAME,
                          "pose": {"position": _xyz(pos), "orientation": _xyzw(quat)}}
        for name, (pos, quat) in bodies.items()
    }
    msgs["/tf"] = {"transforms": [
        {"timestamp": stamp, "parent_frame_id": WORLD_FRAME, "child_frame_id": name,
         "translation": _xyz(pos), "rotation": _xyzw(quat)}
        for name, (pos, quat) in bodies.items()
    ]}
    for i, vel in enumerate(s["mav_vel"][k]):
        msgs[f"/mav{i}/velocity"] = {"timestamp": stamp, **_xyz(vel)}
    msgs["/actions"] = {"timestamp": stamp, "actions": s["action"][k]}
    msgs["/rotor_thrusts"] = {"timestamp": stamp, "thrusts": s["rotor_thrust"][k]}
    msgs["/cable_tensions"] = {"timestamp": stamp, "tensions": s["tension"][k]}
    perturbations = {key.removeprefix(PERTURBATION_PREFIX): s[key][k]
                     for key in s if key.startswith(PERTURBATION_PREFIX)}
    if perturbations:
        msgs["/perturbation"] = {"timestamp": stamp, "values": perturbations}
    return msgs


def _schema_name(topic: str) -> str:
    """Schema of a topic written by `write_mcap`."""
    if topic.endswith("/pose"):
        return "foxglove.PoseInFrame"
    if topic.endswith("/velocity"):
        return "multilift.Vector3Stamped"
    return {
        "/tf": "foxglove.FrameTransforms",
        "/actions": "multilift.Actions",
        "/rotor_thrusts": "multilift.RotorThrusts",
        "/cable_tensions": "multilift.CableTensions",
        "/perturbation": "multilift.Perturbation",
        "/meta": "multilift.Meta",
    }[topic]


def _json_default(obj):
    """numpy scalars and arrays in `meta` as plain JSON."""
    if isinstance(obj, np.ndarray | np.generic):
        return obj.tolist()
    raise TypeError(f"{type(obj).__name__} is not JSON serialisable")


class _JsonChannels:
    """Registers each schema and topic on first use and writes JSON messages."""

    def __init__(self, writer: Writer):
        self.writer = writer
        self.schema_ids: dict[str, int] = {}
        self.channel_ids: dict[str, int] = {}
        self.counts: dict[str, int] = {}

    def _channel(self, topic: str) -> int:
        if topic not in self.channel_ids:
            name = _schema_name(topic)
            if name not in self.schema_ids:
                data = json.dumps(SCHEMAS[name]).encode()
                self.schema_ids[name] = self.writer.register_schema(name, "jsonschema", data)
            self.channel_ids[topic] = self.writer.register_channel(
                topic, "json", self.schema_ids[name])
        return self.channel_ids[topic]

    def write(self, topic: str, time_ns: int, message: dict) -> None:
        channel = self._channel(topic)
        sequence = self.counts.get(topic, 0)
        data = json.dumps(message, allow_nan=False, default=_json_default).encode()
        self.writer.add_message(channel, time_ns, data, time_ns, sequence)
        self.counts[topic] = sequence + 1


def write_mcap(path: Path, series: dict[str, np.ndarray], meta: dict | None = None
               ) -> dict[str, int]:
    """Write one evaluation repetition to an MCAP file; log times are `t` in ns, no epoch.

    Args:
      path: output file; parent folders are created.
      series: `t` [T] s; `load_pos`, `goal_pos` [T, 3]; `load_quat`, `goal_quat` [T, 4]
        (w, x, y, z); `mav_pos`, `mav_vel` [T, N, 3]; `mav_quat` [T, N, 4]; `action` [T, N, A];
        `rotor_thrust` [T, N, 4] N; `tension` [T, N] N; optional `perturbation/<name>` [T, k],
        published together on `/perturbation`.
      meta: JSON-able facts (scenario, seed, hardware...), one `/meta` message at time 0.

    Returns:
      topic -> number of messages written.

    Raises:
      ValueError: naming the series that is missing, mis-shaped, non-finite or negative (`t`).
    """
    s = _validated(series)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("wb") as f:
        writer = Writer(f)
        writer.start(profile="", library="multilift")
        channels = _JsonChannels(writer)
        channels.write("/meta", 0, {"meta": meta or {}})
        for k, t in enumerate(s["t"]):
            for topic, message in _step_messages(s, k).items():
                channels.write(topic, _nanoseconds(t), message)
        writer.finish()
    return channels.counts


def read_mcap_counts(path: Path) -> dict[str, int]:
    """Topic -> number of messages in an MCAP file."""
    counts: dict[str, int] = {}
    with Path(path).open("rb") as f:
        for _, channel, _ in make_reader(f).iter_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
    return counts


def read_topic(path: Path, topic: str) -> list[dict]:
    """Decoded JSON messages of one topic, in log-time order."""
    with Path(path).open("rb") as f:
        return [json.loads(m.data) for _, _, m in make_reader(f).iter_messages(topics=[topic])]
