"""MCAP log writer: round trip on synthetic series, Foxglove schema names, the shipped Foxglove
layout's topics and fields, input validation."""

import json
import re

import numpy as np
import pytest
from mcap.reader import make_reader

from multilift.eval.mcap_log import LAYOUT, read_mcap_counts, read_topic, write_mcap
from multilift.eval.metrics import attitude_error_deg, position_error

T, N, A = 50, 3, 5
DT_S = 0.02
META = {"scenario": "wind", "seed": 7, "hardware": "cpu"}


def _unit_quats(rng, *shape):
    q = rng.normal(size=(*shape, 4))
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def make_series(perturbed: bool = True) -> dict[str, np.ndarray]:
    """Random series with T steps, N MAVs, action width A."""
    rng = np.random.default_rng(0)
    series = {
        "t": np.arange(T) * DT_S,
        "load_pos": rng.normal(size=(T, 3)),
        "load_quat": _unit_quats(rng, T),
        "goal_pos": rng.normal(size=(T, 3)),
        "goal_quat": _unit_quats(rng, T),
        "mav_pos": rng.normal(size=(T, N, 3)),
        "mav_quat": _unit_quats(rng, T, N),
        "mav_vel": rng.normal(size=(T, N, 3)),
        "action": rng.normal(size=(T, N, A)),
        "rotor_thrust": rng.uniform(0.0, 5.0, size=(T, N, 4)),
        "tension": rng.uniform(0.0, 3.0, size=(T, N)),
    }
    if perturbed:
        series["perturbation/wind"] = rng.normal(size=(T, 3))
        series["perturbation/payload_kg"] = rng.uniform(size=(T, 1))
    return series


@pytest.fixture(scope="module")
def logged(tmp_path_factory):
    """(series, path, counts) of one perturbed repetition written once for the module."""
    series = make_series()
    path = tmp_path_factory.mktemp("mcap") / "rep0.mcap"
    return series, path, write_mcap(path, series, META)


def test_counts_per_topic(logged):
    _, path, counts = logged
    per_step = ["/load/pose", "/goal/pose", "/tf", "/actions", "/cable_tensions",
                "/perturbation", "/tracking_error", "/scene"]
    per_step += [f"/mav{i}/{kind}" for i in range(N)
                 for kind in ("pose", "velocity", "rotor_thrusts")]
    expected = {topic: T for topic in per_step} | {"/meta": 1}
    assert counts == expected
    assert read_mcap_counts(path) == expected


@pytest.mark.parametrize("k", [0, 17, T - 1])
def test_load_pose_round_trips(logged, k):
    series, path, _ = logged
    msg = read_topic(path, "/load/pose")[k]
    pos, (w, x, y, z) = series["load_pos"][k], series["load_quat"][k]
    assert msg["frame_id"] == "world"
    assert msg["timestamp"] == {"sec": 0, "nsec": round(k * DT_S * 1e9)}
    assert [msg["pose"]["position"][a] for a in "xyz"] == pos.tolist()
    assert [msg["pose"]["orientation"][a] for a in "xyzw"] == [x, y, z, w]


def test_log_times_are_t_in_ns(logged):
    series, path, _ = logged
    with path.open("rb") as f:
        times = [m.log_time for _, _, m in make_reader(f).iter_messages(topics=["/actions"])]
    assert times == [round(t * 1e9) for t in series["t"]]


def test_tf_holds_every_frame(logged):
    _, path, _ = logged
    frames = {"load", "goal"} | {f"mav{i}" for i in range(N)}
    for msg in read_topic(path, "/tf"):
        assert len(msg["transforms"]) == N + 2
        assert {tf["child_frame_id"] for tf in msg["transforms"]} == frames
        assert {tf["parent_frame_id"] for tf in msg["transforms"]} == {"world"}


def test_custom_topics_decode(logged):
    series, path, _ = logged
    k = 9
    assert read_topic(path, "/meta") == [{"meta": META}]
    assert read_topic(path, "/actions")[k]["actions"] == series["action"][k].tolist()
    assert read_topic(path, "/cable_tensions")[k]["tensions"] == series["tension"][k].tolist()
    assert read_topic(path, "/mav1/rotor_thrusts")[k]["thrusts"] == \
        series["rotor_thrust"][k, 1].tolist()
    vel = read_topic(path, "/mav2/velocity")[k]
    assert [vel[a] for a in "xyz"] == series["mav_vel"][k, 2].tolist()
    values = read_topic(path, "/perturbation")[k]["values"]
    assert values == {"wind": series["perturbation/wind"][k].tolist(),
                      "payload_kg": series["perturbation/payload_kg"][k].tolist()}


def test_schema_names(logged):
    _, path, _ = logged
    with path.open("rb") as f:
        summary = make_reader(f).get_summary()
    channels = {c.topic: c for c in summary.channels.values()}
    schema = {topic: summary.schemas[c.schema_id] for topic, c in channels.items()}
    assert {c.message_encoding for c in channels.values()} == {"json"}
    assert {s.encoding for s in schema.values()} == {"jsonschema"}
    poses = ["/load/pose", "/goal/pose"] + [f"/mav{i}/pose" for i in range(N)]
    assert {schema[topic].name for topic in poses} == {"foxglove.PoseInFrame"}
    assert schema["/tf"].name == "foxglove.FrameTransforms"
    assert schema["/scene"].name == "foxglove.SceneUpdate"


def test_tracking_error_is_the_metrics_error(logged):
    series, path, _ = logged
    errors = read_topic(path, "/tracking_error")
    assert [e["position_m"] for e in errors] == pytest.approx(
        position_error(series["load_pos"], series["goal_pos"]))
    assert [e["attitude_deg"] for e in errors] == pytest.approx(
        attitude_error_deg(series["load_quat"], series["goal_quat"]))


def test_scene_draws_the_team_load_goal_and_cables(logged):
    series, path, _ = logged
    k = 11
    entities = {e["id"]: e for e in read_topic(path, "/scene")[k]["entities"]}
    assert set(entities) == {"load", "goal", "mavs", "cables"}
    assert {e["frame_id"] for e in entities.values()} == {"world"}
    centre = entities["load"]["cubes"][0]["pose"]["position"]
    assert [centre[a] for a in "xyz"] == series["load_pos"][k].tolist()
    spheres = entities["mavs"]["spheres"]
    assert [[s["pose"]["position"][a] for a in "xyz"] for s in spheres] == \
        series["mav_pos"][k].tolist()
    (cables,) = entities["cables"]["lines"]
    assert cables["type"] == 2  # LINE_LIST: one segment per pair of points
    points = [[p[a] for a in "xyz"] for p in cables["points"]]
    assert points[0::2] == series["mav_pos"][k].tolist()
    assert points[1::2] == [series["load_pos"][k].tolist()] * N
    for entity in entities.values():  # Foxglove reads every primitive list
        assert all(isinstance(entity[kind], list) for kind in (
            "arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models"))


def _value(message: dict, path: str):
    """A Foxglove message path's value below its topic (`.field[0].other[2]`)."""
    for field, index in re.findall(r"\.(\w+)((?:\[\d+\])*)", path):
        message = message[field]
        for i in re.findall(r"\[(\d+)\]", index):
            message = message[int(i)]
    return message


def test_the_shipped_layout_shows_topics_and_fields_the_file_has(logged):
    """Every panel of foxglove_layout.json reads a topic the file holds (plots: a number at
    each path; the 3D panel: its topics, and a frame /tf names to follow)."""
    _, path, _ = logged
    layout = json.loads(LAYOUT.read_text())
    counts = read_mcap_counts(path)
    panels = dict(layout["configById"])
    scene = panels.pop("3D!team")
    assert set(scene["topics"]) <= set(counts)
    frames = {tf["child_frame_id"] for tf in read_topic(path, "/tf")[0]["transforms"]}
    assert scene["followTf"] in frames and scene["fixedFrame"] == "world"
    series = [s["value"] for panel in panels.values() for s in panel["paths"]]
    assert len(series) == 2 + 4 + N
    for value in series:
        topic, fields = re.match(r"(/[\w/]+?)(\..*)", value).groups()
        assert topic in counts, value
        assert isinstance(_value(read_topic(path, topic)[0], fields), float), value
    panel_ids = set(re.findall(r'"(\w+![\w]+)"', json.dumps(layout["layout"])))
    assert panel_ids == set(layout["configById"])  # every configured panel is placed


@pytest.mark.parametrize("perturbed", [True, False])
def test_perturbation_topic_iff_keys(tmp_path, perturbed):
    counts = write_mcap(tmp_path / "rep.mcap", make_series(perturbed))
    assert ("/perturbation" in counts) == perturbed
    assert ("/perturbation" in read_mcap_counts(tmp_path / "rep.mcap")) == perturbed


def test_missing_key_raises(tmp_path):
    series = make_series()
    del series["load_pos"]
    with pytest.raises(ValueError, match="load_pos"):
        write_mcap(tmp_path / "rep.mcap", series)


@pytest.mark.parametrize("key", ["tension", "perturbation/wind"])
def test_length_mismatch_raises(tmp_path, key):
    series = make_series()
    series[key] = series[key][:-1]
    with pytest.raises(ValueError, match=key):
        write_mcap(tmp_path / "rep.mcap", series)
