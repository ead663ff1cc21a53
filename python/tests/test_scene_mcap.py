"""The scene MCAP read by an independent reader: the PyPI ``mcap`` package.

Builds a scene with ``limp scene build`` and checks the layout of docs/scene-mcap.md:
topics, schema names and encodings, the ``limp.scene`` metadata record and message
counts. When ``mcap-protobuf-support`` is installed, it also decodes the protobuf
messages from the schemas stored in the file and checks the objects exactly.

The ``limp`` binary is found by ``conftest.limp_binary``.
"""

from __future__ import annotations

import json
import struct
import subprocess
from pathlib import Path

import pytest
from conftest import limp_binary

mcap_reader = pytest.importorskip("mcap.reader")


SPEC = {
    "name": "pytest_office",
    "frame": "map",
    "bounds": {"min": [0, 0, 0], "max": [6, 5, 2.5]},
    "resolution": 0.1,
    "robot": {"start": [1.0, 1.0, 0.0], "yaw": 0.25, "radius": 0.35, "height": 0.9},
    "obstacles": [{"id": "wall_s", "min": [0, 0, 0], "max": [6, 0.1, 2.5]}],
    "objects": [
        {"id": "sofa_1", "label": "red sofa", "center": [3, 4, 0.4], "size": [2.0, 0.9, 0.8],
         "score": 0.875},
        {"id": "mug_1", "label": "mug", "center": [3, 4, 0.85], "size": [0.1, 0.1, 0.12],
         "obstacle": False},
    ],
}

EXPECTED_TOPICS = {
    "/map/points": "foxglove.PointCloud",
    "/map/objects": "foxglove.SceneUpdate",
    "/map/obstacles": "foxglove.SceneUpdate",
    "/map/nav": "foxglove.Grid",
    "/robot/start": "foxglove.PoseInFrame",
    "/tf": "foxglove.FrameTransform",
}


@pytest.fixture(scope="module")
def scene_mcap(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("scene")
    spec = d / "office.json"
    spec.write_text(json.dumps(SPEC))
    out = d / "office.mcap"
    subprocess.run(
        [str(limp_binary()), "scene", "build", str(spec), "-o", str(out)],
        check=True,
        capture_output=True,
    )
    return out


def _summary(path: Path):
    with path.open("rb") as f:
        reader = mcap_reader.make_reader(f)
        return reader.get_summary(), list(reader.iter_metadata())


def test_topics_and_schemas(scene_mcap: Path) -> None:
    summary, _ = _summary(scene_mcap)
    assert summary is not None
    topics = {
        ch.topic: (summary.schemas[ch.schema_id], ch.message_encoding)
        for ch in summary.channels.values()
    }
    assert set(topics) == set(EXPECTED_TOPICS)
    for topic, (schema, encoding) in topics.items():
        assert schema.name == EXPECTED_TOPICS[topic], topic
        assert schema.encoding == "protobuf", topic
        assert encoding == "protobuf", topic
        assert len(schema.data) > 0, topic
    counts = summary.statistics.channel_message_counts
    for ch_id, ch in summary.channels.items():
        assert counts[ch_id] == 1, ch.topic


def test_metadata_record(scene_mcap: Path) -> None:
    _, metadata = _summary(scene_mcap)
    records = [m for m in metadata if m.name == "limp.scene"]
    assert len(records) == 1
    m = records[0].metadata
    assert m["format"] == "limp-scene/1"
    assert m["name"] == "pytest_office"
    assert m["frame"] == "map"
    assert [float(x) for x in m["bounds.max"].split()] == [6.0, 5.0, 2.5]
    assert float(m["resolution"]) == 0.1
    assert [float(x) for x in m["robot.start"].split()] == [1.0, 1.0, 0.0]
    assert float(m["robot.yaw"]) == 0.25
    assert float(m["robot.radius"]) == 0.35
    assert float(m["robot.height"]) == 0.9


def test_messages_are_readable_in_order(scene_mcap: Path) -> None:
    with scene_mcap.open("rb") as f:
        reader = mcap_reader.make_reader(f)
        seen = [(ch.topic, schema.name, len(msg.data)) for schema, ch, msg in reader.iter_messages()]
    assert {t for t, _, _ in seen} == set(EXPECTED_TOPICS)
    assert all(n > 0 for _, _, n in seen)


def test_decoded_objects_and_points_match_the_spec(scene_mcap: Path) -> None:
    decoder_mod = pytest.importorskip("mcap_protobuf.decoder")
    with scene_mcap.open("rb") as f:
        reader = mcap_reader.make_reader(f, decoder_factories=[decoder_mod.DecoderFactory()])
        decoded = {ch.topic: m for _, ch, _, m in reader.iter_decoded_messages()}

    objects = decoded["/map/objects"]
    by_id = {e.id: e for e in objects.entities}
    assert set(by_id) == {"sofa_1", "mug_1"}
    sofa = by_id["sofa_1"]
    meta = {kv.key: kv.value for kv in sofa.metadata}
    assert meta["label"] == "red sofa"
    assert float(meta["score"]) == 0.875
    assert meta["obstacle"] == "true"
    assert (sofa.cubes[0].pose.position.x, sofa.cubes[0].pose.position.y) == (3.0, 4.0)
    assert (sofa.cubes[0].size.x, sofa.cubes[0].size.y, sofa.cubes[0].size.z) == (2.0, 0.9, 0.8)
    mug_meta = {kv.key: kv.value for kv in by_id["mug_1"].metadata}
    assert mug_meta["obstacle"] == "false" and "score" not in mug_meta

    cloud = decoded["/map/points"]
    assert cloud.frame_id == "map"
    assert cloud.point_stride == 12
    assert [(f.name, f.offset) for f in cloud.fields] == [("x", 0), ("y", 4), ("z", 8)]
    n = len(cloud.data) // 12
    # Wall: 60 x 1 x 25 voxels; sofa (y 3.55..4.45 overlaps 10 cells): 20 x 10 x 8 at 0.1 m.
    assert n == 60 * 1 * 25 + 20 * 10 * 8
    xs, ys, zs = zip(*struct.iter_unpack("<fff", cloud.data))
    assert min(xs) > 0 and max(xs) < 6 and min(ys) > 0 and max(zs) < 2.5

    start = decoded["/robot/start"]
    assert start.frame_id == "map"
    assert (start.pose.position.x, start.pose.position.y) == (1.0, 1.0)
