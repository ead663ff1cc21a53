"""The perception pipeline end to end on a fixture scene it does not know.

The Rust renderer ray-casts the ``home`` fixture scene from a robot's camera tour (96
views, 320x240, depth noise σ = 1 cm); the oracle detector, which knows the scene,
answers the queries of the scene's fixture instructions with seeded misses (15 %) and
invented boxes (one in ten frames). The pipeline fuses what it sees into a scene, and the tests
judge it against the truth, independently of the pipeline's code:

- no phantom: every instance lies on a real object its label names;
- one instance per visible object (100 pixels or more in three truth renders or more);
- centres within 5 cm: of the true box for the objects the tour saw whole (their visible
  extent covers 90 % of the box on every axis), and of the visible part for all. An
  invented box that lands on a real object joins it and can pull its box (its mask is
  the whole box interior): those instances are held to 15 cm;
- the fixture instructions plan to the same objects on the perceived scene as on the
  spec scene.

The spec's open doors (boxes standing in the doorways that are not obstacles) are taken
out of the scene first, for both sides of the comparison: a camera sees an open doorway,
and a slab rendered in it would close it.
"""

from __future__ import annotations

import json
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest

from conftest import limp_binary

import limp_py
from limp_py._native import label_matches, perception_back_project
from limp_py.perception import (
    Frame,
    FrameError,
    OracleDetector,
    PerceptionError,
    camera_tour,
    look_at,
    perceive,
    queries_from_instruction,
    render_frames,
)

REPO = Path(__file__).resolve().parents[2]
SCENE = "home"
NOISE = 0.01


def _instructions() -> list[str]:
    coverage = json.loads((REPO / "fixtures/scenes/coverage.json").read_text())
    return [i["instruction"] for i in coverage["instructions"] if i["scene"] == SCENE]


@pytest.fixture(scope="module")
def world():
    spec = json.loads((REPO / f"fixtures/scenes/{SCENE}.json").read_text())
    band = spec["robot"]["height"]
    spec["objects"] = [
        o for o in spec["objects"]
        if o.get("obstacle", True) or o["center"][2] - o["size"][2] / 2 > 0.01 or o["size"][2] < band
    ]
    scene = limp_py.Scene.from_spec(spec)
    queries: list[str] = []
    for text in _instructions():
        queries += [q for q in queries_from_instruction(text) if q not in queries]
    poses = camera_tour(scene, spacing=1.5, headings=8)
    clean = render_frames(scene, poses)
    rng = np.random.default_rng(11)
    noisy = []
    for f in clean:
        depth = f.depth.copy()
        hit = depth > 0
        depth[hit] += rng.normal(0.0, NOISE, int(hit.sum())).astype(np.float32)
        noisy.append(Frame(rgb=f.rgb, depth=depth, K=f.K, T_map_camera=f.T_map_camera,
                           timestamp=f.timestamp, frame_id=f.frame_id))
    detector = OracleDetector(scene, miss_rate=0.15, false_positives=0.1, seed=3)
    found = perceive(noisy, queries, detector=detector)
    # The truth of what the tour saw: each object's noiseless visible points.
    truth = OracleDetector(scene)
    seen: dict[int, list[np.ndarray]] = defaultdict(list)
    frames_seen: dict[int, int] = defaultdict(int)  # frames with 100 pixels of it
    for f in clean:
        ids = truth.truth(f)
        for i in np.unique(ids[ids > 0]).tolist():
            mask = ids == i
            if mask.sum() < truth.min_pixels:
                continue
            frames_seen[i - 1] += int(mask.sum() >= 100)
            seen[i - 1].append(perception_back_project(f.depth, f.K, f.T_map_camera, mask, 2))
    objects = scene.objects
    queried = {
        k for k, o in enumerate(objects) if any(label_matches(q, o["label"]) for q in queries)
    }
    # With 15 % misses, an object in two frames may be detected in one and rightly left
    # out; three frames make two detections all but certain.
    visible = {k for k in queried if frames_seen[k] >= 3}
    boxes = {k: _robust_box(np.concatenate(seen[k])) for k in queried if seen[k]}
    return scene, queries, found, objects, visible, boxes, detector.invented


def _robust_box(points: np.ndarray, voxel: float = 0.02) -> tuple[np.ndarray, np.ndarray]:
    """The 2nd-98th percentile box of the points' 2 cm voxel centroids: the estimator the
    pipeline uses, here on noiseless points."""
    keys, inverse = np.unique(np.floor(points / voxel).astype(np.int64), axis=0,
                              return_inverse=True)
    inverse = inverse.reshape(-1)
    centroids = np.zeros((len(keys), 3))
    np.add.at(centroids, inverse, points)
    centroids /= np.bincount(inverse)[:, None]
    return np.percentile(centroids, 2, axis=0), np.percentile(centroids, 98, axis=0)


def _owner(instance, objects) -> int:
    """The object the instance lies on: the nearest one its label names."""
    dist = [
        np.linalg.norm(np.asarray(o["center"]) - instance.center)
        if label_matches(instance.label, o["label"])
        else np.inf
        for o in objects
    ]
    return int(np.argmin(dist))


def test_every_instance_lies_on_an_object_its_label_names(world):
    _, _, found, objects, _, _, _ = world
    assert len(found.instances) > 20
    for i in found.instances:
        o = objects[_owner(i, objects)]
        c, half = np.asarray(o["center"]), np.asarray(o["size"]) / 2
        gap = np.linalg.norm(np.maximum(np.abs(np.asarray(i.center) - c) - half, 0.0))
        assert gap < 0.05, f"{i.id} at {i.center} is {gap:.2f} m off {o['id']}"
    # The invented boxes were seen once each and left out.
    assert found.dropped > 0


def test_one_instance_per_visible_object(world):
    _, queries, found, objects, visible, _, _ = world
    per_object: dict[int, list[str]] = defaultdict(list)
    for i in found.instances:
        per_object[_owner(i, objects)].append(i.id)
    duplicates = {objects[k]["id"]: v for k, v in per_object.items() if len(v) > 1}
    assert not duplicates, duplicates
    # Queries that name one object (`dustbin`, `trash can`, `trash bin`) found one instance.
    assert any(len({e["label"] for e in i.evidence}) > 1 for i in found.instances)
    found_objects = set(per_object)
    missing = [objects[k]["id"] for k in sorted(visible - found_objects)]
    assert not missing, f"visible but not perceived: {missing}"


def test_centres_are_within_5_cm(world):
    _, _, found, objects, _, boxes, invented = world
    whole, errors, dragged = 0, [], 0
    for i in found.instances:
        k = _owner(i, objects)
        lo, hi = boxes[k]
        seen_centre = (lo + hi) / 2
        if any((e["frame"], e["label"], e["score"]) in invented for e in i.evidence):
            dragged += 1
            assert np.linalg.norm(np.asarray(i.center) - seen_centre) < 0.15, i.id
            continue
        assert np.linalg.norm(np.asarray(i.center) - seen_centre) < 0.05, (i.id, i.center, seen_centre)
        size = np.asarray(objects[k]["size"])
        if np.all(hi - lo >= 0.9 * size):
            whole += 1
            errors.append(np.linalg.norm(np.asarray(i.center) - np.asarray(objects[k]["center"])))
    assert whole >= 10, f"only {whole} objects were seen whole"
    assert dragged <= 3, dragged
    assert max(errors) < 0.05, max(errors)


def _decided_by_label_rank(scene: limp_py.Scene, plan: limp_py.Plan) -> bool:
    """Whether grounding one of the plan's referents in the truth scene set aside a
    candidate for its label rank ("trash bin" over a "trash can"). A perceived instance
    carries the query that found it as its label, so the perceived scene cannot make
    that distinction."""
    for crd, _ in plan.referents:
        explanation = limp_py.ground_explained(scene, crd)["explanation"]
        for node in explanation["nodes"]:
            if any(c["verdict"]["verdict"] == "outranked" for c in node["candidates"]):
                return True
    return False


def test_fixture_instructions_plan_to_the_same_objects(world):
    scene, _, found, objects, _, _, _ = world
    perceived = found.scene(name="home_perceived", robot_start=scene.robot_start,
                            robot_radius=scene.robot_radius)
    owner = {i.id: objects[_owner(i, objects)]["id"] for i in found.instances}
    compared = 0
    for text in _instructions():
        try:
            truth_plan = limp_py.plan(scene, text)
        except limp_py.LimpError:
            continue
        referents = {i for _, ids in truth_plan.referents for i in ids}
        if not referents <= set(owner.values()):
            continue  # the tour missed a candidate: grounding may rightly differ
        if _decided_by_label_rank(scene, truth_plan):
            continue  # perceived labels are the queries: a rank the truth used is gone
        plan = limp_py.plan(perceived, text)
        assert plan.verified, (text, plan.verification_error)
        got = [owner.get(s["target_id"], s["target_id"]) for s in plan.steps]
        want = [s["target_id"] for s in truth_plan.steps]
        assert got == want, text
        compared += 1
    # 7 of home's 25 instructions today (the others miss a candidate or need a rank).
    assert compared >= 7, compared


def test_the_perceived_scene_round_trips_through_a_scene_mcap(world, tmp_path):
    _, _, found, _, _, _, _ = world
    scene = found.scene(name="home_perceived")
    path = tmp_path / "perceived.mcap"
    scene.to_mcap(path)
    back = limp_py.Scene.from_mcap(path)
    assert [o["id"] for o in back.objects] == [i.id for i in found.instances]
    first = back.objects[0]
    assert first["evidence"] and first["evidence"][0]["points"] > 0
    assert {e["frame"] for e in first["evidence"]} == {e["frame"] for e in found.instances[0].evidence}


def _frame(**change):
    base = dict(rgb=np.zeros((4, 6, 3), np.uint8), depth=np.ones((4, 6), np.float32),
                K=np.array([[100.0, 0, 3], [0, 100.0, 2], [0, 0, 1]]), T_map_camera=np.eye(4),
                timestamp=0.0, frame_id="f7")
    base.update(change)
    return Frame(**base)


def test_bad_frames_are_named():
    with pytest.raises(FrameError, match=r"frame f7: depth is 4x5 but rgb is 4x6"):
        _frame(depth=np.ones((4, 5), np.float32)).validate()
    bad = np.ones((4, 6), np.float32)
    bad[2, 3] = -1
    with pytest.raises(FrameError, match=r"frame f7: depth at pixel \(u=3, v=2\) is -1"):
        _frame(depth=bad).validate()
    with pytest.raises(FrameError, match="not a rigid transform"):
        _frame(T_map_camera=np.diag([2.0, 1, 1, 1])).validate()
    with pytest.raises(FrameError, match="K must be"):
        _frame(K=np.eye(3) * -1).validate()


def test_the_native_geometry_refuses_what_it_cannot_use():
    depth = np.ones((4, 6), np.float32)
    k = np.array([[100.0, 0, 3], [0, 100.0, 2], [0, 0, 1]])
    with pytest.raises(PerceptionError, match="not a rigid transform"):
        perception_back_project(depth, k, np.diag([1.0, 1, 1, 2]))
    with pytest.raises(PerceptionError, match="mask has 20 pixels but depth has 24"):
        perception_back_project(depth, k, np.eye(4), np.ones((4, 5), bool))
    fusion = limp_py._native.PerceptionFusion()
    with pytest.raises(PerceptionError, match="mask is 4x5 but depth is 4x6"):
        fusion.add("f0", "mug", 0.9, depth, k, np.eye(4), np.ones((4, 5), bool))
    with pytest.raises(PerceptionError, match="fusion voxel"):
        limp_py._native.PerceptionFusion(voxel=float("nan"))
    with pytest.raises(PerceptionError, match="no queries"):
        perceive([_frame()], [" "], detector=OracleDetector(limp_py.Scene.from_spec(
            REPO / f"fixtures/scenes/{SCENE}.json")))


def _perceive_command(*args: str) -> subprocess.CompletedProcess[str]:
    """``limp-perceive``, the console script, as a user runs it."""
    exe = Path(sys.executable).with_name("limp-perceive")
    return subprocess.run([str(exe), *args], capture_output=True, text=True, timeout=600)


def test_limp_perceive_writes_a_scene_that_limp_plan_reads(tmp_path):
    pytest.importorskip("mcap_protobuf")
    from limp_py.perception.sources import write_keyframes

    scene = limp_py.Scene.from_spec(REPO / "fixtures/scenes/kitchen_lounge.json")
    start = np.asarray(scene.robot_start)
    eye = start + [0.0, 0.0, 1.2]
    poses = [
        look_at(eye, eye + [np.cos(a), np.sin(a), -0.35])
        for a in np.linspace(0, 2 * np.pi, 12, endpoint=False)
    ]
    keyframes = tmp_path / "tour.mcap"
    write_keyframes(keyframes, render_frames(scene, poses, depth_noise=0.005))
    out = tmp_path / "perceived.mcap"
    done = _perceive_command(str(keyframes), "-o", str(out), "--queries", "sofa,table,chair",
                             "--detector", "oracle", "--truth",
                             str(REPO / "fixtures/scenes/kitchen_lounge.json"), "--no-progress")
    assert done.returncode == 0, done.stderr
    assert "12 frames" in done.stdout and f"wrote {out}" in done.stdout
    perceived = limp_py.Scene.from_mcap(out)
    assert perceived.objects and all(o["evidence"] for o in perceived.objects)
    label = perceived.objects[0]["label"]
    plan = subprocess.run([str(limp_binary()), "plan", "--map", str(out), "--instruction",
                           f"go to the {label}"], capture_output=True, text=True, timeout=600)
    assert plan.returncode == 0, plan.stderr
    assert "verified: yes" in plan.stdout


def test_limp_perceive_refuses_bad_input_and_writes_nothing(tmp_path):
    out = tmp_path / "never.mcap"
    done = _perceive_command(str(tmp_path / "missing"), "-o", str(out), "--queries", "mug",
                             "--detector", "oracle", "--truth",
                             str(REPO / "fixtures/scenes/home.json"))
    assert done.returncode == 2
    assert "missing" in done.stderr
    done = _perceive_command(str(tmp_path), "-o", str(out), "--queries", "mug",
                             "--detector", "oracle")
    assert done.returncode == 2 and "--truth" in done.stderr
    done = _perceive_command(str(tmp_path), "-o", str(out), "--queries", " , ")
    assert done.returncode == 2 and "--queries" in done.stderr
    assert not out.exists()
