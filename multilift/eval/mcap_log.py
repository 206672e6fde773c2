"""MCAP log of one evaluation repetition: JSON messages, Foxglove well-known schemas.

Foxglove opens the file without plugins: poses and `/tf` use `foxglove.PoseInFrame` and
`foxglove.FrameTransforms`, `/scene` a `foxglove.SceneUpdate` (MAVs, load, goal and cables for
the 3D panel); the rest use small `multilift.*` JSON schemas. The schemas are Foxglove's by
name and field (the Foxglove SDK, a 54 MB native library, writes the same fields in protobuf).
Quaternions are (w, x, y, z) in the series and (x, y, z, w) in the file, as Foxglove expects.
`LAYOUT` (Foxglove: Layouts, Import from file) opens a file on the 3D scene beside plots of the
load's errors, rotor thrusts and cable tensions.
"""

import json
from pathlib import Path

import numpy as np
from mcap.reader import make_reader
from mcap.writer import Writer

from multilift.eval.metrics import attitude_error_deg, position_error

WORLD_FRAME = "world"
PERTURBATION_PREFIX = "perturbation/"
LAYOUT = Path(__file__).with_name("foxglove_layout.json")  # package data
_NS_PER_S = 1_000_000_000
# Marker sizes of the 3D scene (m): for the eye, not the plant's geometry.
MAV_MARKER_M = 0.25
LOAD_MARKER_M = 0.2
CABLE_LINE_M = 0.01
_RGBA = {"mav": (0.2, 0.45, 0.9, 1.0), "load": (0.95, 0.55, 0.1, 1.0),
         "goal": (0.2, 0.8, 0.3, 0.35), "cable": (0.3, 0.3, 0.3, 1.0)}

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
_UNUSED_PRIMITIVES = ("arrows", "cylinders", "triangles", "texts", "models")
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


_COLOR = {"title": "foxglove.Color", "type": "object",
          "properties": {c: {"type": "number"} for c in "rgba"}}
_POSE = {"title": "foxglove.Pose", "type": "object",
         "properties": {"position": _VECTOR3, "orientation": _QUATERNION}}
_DURATION = {**_TIME, "title": "duration"}


def _primitive(title: str, **fields) -> dict:
    return {"type": "array", "items": {"title": title, "type": "object", "properties": fields}}


_SCENE_ENTITY = {
    "title": "foxglove.SceneEntity",
    "type": "object",
    "properties": {
        "timestamp": _TIME, "frame_id": {"type": "string"}, "id": {"type": "string"},
        "lifetime": _DURATION, "frame_locked": {"type": "boolean"},
        "metadata": _primitive("foxglove.KeyValuePair", key={"type": "string"},
                               value={"type": "string"}),
        "cubes": _primitive("foxglove.CubePrimitive", pose=_POSE, size=_VECTOR3, color=_COLOR),
        "spheres": _primitive("foxglove.SpherePrimitive", pose=_POSE, size=_VECTOR3,
                              color=_COLOR),
        "lines": _primitive(
            "foxglove.LinePrimitive", type={"type": "integer", "enum": [0, 1, 2]}, pose=_POSE,
            thickness={"type": "number"}, scale_invariant={"type": "boolean"},
            points={"type": "array", "items": _VECTOR3}, color=_COLOR,
            colors={"type": "array", "items": _COLOR},
            indices={"type": "array", "items": {"type": "integer"}}),
        # Kinds multilift does not draw, present and empty (Foxglove reads every list).
        **{kind: {"type": "array"} for kind in _UNUSED_PRIMITIVES},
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
            "pose": _POSE,
        },
    },
    "foxglove.FrameTransforms": {
        "title": "foxglove.FrameTransforms",
        "type": "object",
        "properties": {"transforms": {"type": "array", "items": _FRAME_TRANSFORM}},
    },
    "foxglove.SceneUpdate": {
        "title": "foxglove.SceneUpdate",
        "type": "object",
        "properties": {"deletions": {"type": "array"},
                       "entities": {"type": "array", "items": _SCENE_ENTITY}},
    },
    "multilift.TrackingError": _stamped(
        "multilift.TrackingError", "Load against goal: position error m, attitude error deg",
        position_m={"type": "number"}, attitude_deg={"type": "number"}),
    "multilift.Vector3Stamped": _stamped("multilift.Vector3Stamped", "World-frame velocity, m/s",
                                         **_XYZ),
    "multilift.Actions": _stamped("multilift.Actions", "Policy action [N MAVs][A]",
                                  actions={"type": "array", "items": _NUMBERS}),
    "multilift.RotorThrusts": _stamped("multilift.RotorThrusts", "One MAV's rotor thrusts [4], N",
                                       thrusts=_NUMBERS),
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
    lists = {k: a.tolist() for k, a in arrays.items()}
    lists["position_error"] = position_error(arrays["load_pos"], arrays["goal_pos"]).tolist()
    lists["attitude_error"] = attitude_error_deg(arrays["load_quat"],
                                                 arrays["goal_quat"]).tolist()
    return lists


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


def _color(name: str) -> dict:
    return dict(zip("rgba", _RGBA[name], strict=True))


def _marker(pos: list, quat: list, size_m: float, color: str) -> dict:
    """A cube or sphere primitive of edge (diameter) size_m at a world pose."""
    return {"pose": {"position": _xyz(pos), "orientation": _xyzw(quat)},
            "size": _xyz([size_m] * 3), "color": _color(color)}


def _entity(stamp: dict, name: str, **primitives) -> dict:
    """A world-frame foxglove.SceneEntity (replaced by the next with its id: no lifetime)."""
    entity = {"timestamp": stamp, "frame_id": WORLD_FRAME, "id": name,
              "lifetime": {"sec": 0, "nsec": 0}, "frame_locked": False, "metadata": [],
              "cubes": [], "spheres": [], "lines": []}
    return {**entity, **dict.fromkeys(_UNUSED_PRIMITIVES, []), **primitives}


def _scene(s: dict[str, list], k: int, stamp: dict) -> dict:
    """The foxglove.SceneUpdate of step k: MAVs, load, goal, and each cable as a straight line
    from its MAV to the load's centre."""
    load, goal = (s["load_pos"][k], s["load_quat"][k]), (s["goal_pos"][k], s["goal_quat"][k])
    cables = [_xyz(p) for mav in s["mav_pos"][k] for p in (mav, load[0])]
    no_turn = [1.0, 0.0, 0.0, 0.0]
    return {"deletions": [], "entities": [
        _entity(stamp, "load", cubes=[_marker(*load, LOAD_MARKER_M, "load")]),
        _entity(stamp, "goal", cubes=[_marker(*goal, LOAD_MARKER_M, "goal")]),
        _entity(stamp, "mavs", spheres=[
            _marker(p, q, MAV_MARKER_M, "mav")
            for p, q in zip(s["mav_pos"][k], s["mav_quat"][k], strict=True)]),
        _entity(stamp, "cables", lines=[{
            "type": 2, "pose": {"position": _xyz([0.0] * 3), "orientation": _xyzw(no_turn)},
            "thickness": CABLE_LINE_M, "scale_invariant": False, "points": cables,
            "color": _color("cable"), "colors": [], "indices": []}]),
    ]}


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
    for i, thrusts in enumerate(s["rotor_thrust"][k]):  # per MAV: Foxglove paths index once
        msgs[f"/mav{i}/rotor_thrusts"] = {"timestamp": stamp, "thrusts": thrusts}
    msgs["/cable_tensions"] = {"timestamp": stamp, "tensions": s["tension"][k]}
    msgs["/tracking_error"] = {"timestamp": stamp, "position_m": s["position_error"][k],
                               "attitude_deg": s["attitude_error"][k]}
    msgs["/scene"] = _scene(s, k, stamp)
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
    if topic.endswith("/rotor_thrusts"):
        return "multilift.RotorThrusts"
    return {
        "/tf": "foxglove.FrameTransforms",
        "/scene": "foxglove.SceneUpdate",
        "/tracking_error": "multilift.TrackingError",
        "/actions": "multilift.Actions",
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
        published together on `/perturbation`. Per step: `/<body>/pose` and `/tf` (body: load,
        goal, mav<i>), `/mav<i>/velocity`, `/mav<i>/rotor_thrusts`, `/actions`,
        `/cable_tensions`, `/tracking_error` (load against goal) and `/scene` (the 3D markers).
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
