"""Scene.from_spec / from_mcap / to_mcap and ground on the fixture scenes."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import limp_py

from conftest import SCENE_NAMES, SCENES


@pytest.mark.parametrize("name", SCENE_NAMES)
def test_every_fixture_scene_loads_from_path_dict_and_text(name: str) -> None:
    path = SCENES / f"{name}.json"
    spec = json.loads(path.read_text())
    from_path = limp_py.Scene.from_spec(path)
    from_str_path = limp_py.Scene.from_spec(str(path))
    from_dict = limp_py.Scene.from_spec(spec)
    from_text = limp_py.Scene.from_spec(path.read_text())
    for scene in (from_path, from_str_path, from_dict, from_text):
        assert scene.name == spec["name"]
        assert [o["id"] for o in scene.objects] == [o["id"] for o in spec["objects"]]
    assert from_path.robot_start == [float(v) for v in spec["robot"]["start"]]
    assert from_path.robot_radius == spec["robot"]["radius"]
    lo, hi = from_path.bounds
    assert hi == [float(v) for v in spec["bounds"]["max"]]
    assert lo == [float(v) for v in spec["bounds"]["min"]]
    assert from_path.to_spec()["objects"][0]["id"] == spec["objects"][0]["id"]


def test_mcap_round_trip(home: limp_py.Scene, tmp_path: Path) -> None:
    out = tmp_path / "home.mcap"
    home.to_mcap(out)
    back = limp_py.Scene.from_mcap(out)
    assert back.name == home.name
    assert back.objects == home.objects
    assert back.robot_start == home.robot_start
    assert limp_py.ground(back, "fridge") == limp_py.ground(home, "fridge")


def test_ground(home: limp_py.Scene) -> None:
    assert limp_py.ground(home, "fridge") == ["fridge_1"]
    # The labels "chair" are exact; the "sofa chair" is outranked by them.
    assert set(limp_py.ground(home, "chair")) == {
        "chair_living",
        "chair_kitchen_1",
        "chair_kitchen_2",
        "chair_desk",
    }
    assert limp_py.ground(home, "sofa_chair") == ["sofa_chair_1"]
    assert limp_py.ground(home, "fridge", frame="map") == ["fridge_1"]
    assert limp_py.ground(home, "fridge", thresholds={"isleftof": 0.2}) == ["fridge_1"]


def test_ground_errors(home: limp_py.Scene) -> None:
    with pytest.raises(limp_py.UnknownLabelError) as info:
        limp_py.ground(home, "giraffe")
    assert isinstance(info.value, limp_py.GroundingError)
    assert info.value.name == "giraffe"
    assert info.value.closest == [], "no label of the home is close to a giraffe"
    with pytest.raises(limp_py.UnknownLabelError) as info:
        limp_py.ground(home, "fridg")
    assert "fridge" in info.value.closest
    with pytest.raises(limp_py.LtlSyntaxError) as syntax:
        limp_py.ground(home, "chair::isleftof(")
    assert syntax.value.source == "chair::isleftof("
    with pytest.raises(limp_py.ConfigError):
        limp_py.ground(home, "fridge", thresholds={"no_such_threshold": 1.0})
    with pytest.raises(ValueError, match="unknown frame"):
        limp_py.ground(home, "fridge", frame="world")  # type: ignore[arg-type]


def test_scene_errors(tmp_path: Path) -> None:
    with pytest.raises(limp_py.SceneIoError) as io:
        limp_py.Scene.from_spec(tmp_path / "missing.json")
    assert "missing.json" in io.value.path
    with pytest.raises(limp_py.SceneSpecError) as syntax:
        limp_py.Scene.from_spec('{"name": "x", "bounds": 3}')
    assert syntax.value.field == "bounds"
    assert syntax.value.line == 1
    spec = json.loads((SCENES / "home.json").read_text())
    spec["objects"][0]["size"] = [-1.0, 1.0, 1.0]
    with pytest.raises(limp_py.InvalidSceneError) as invalid:
        limp_py.Scene.from_spec(spec)
    fields = [field for field, _, _ in invalid.value.errors]
    assert "objects[0].size" in fields
    assert isinstance(invalid.value, limp_py.SceneError)
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(b"not an mcap at all")
    with pytest.raises(limp_py.SceneMcapError):
        limp_py.Scene.from_mcap(bad)
    with pytest.raises(TypeError):
        limp_py.Scene.from_spec(42)  # type: ignore[arg-type]


def _box_points(lo: list[float], hi: list[float], step: float) -> np.ndarray:
    axes = [np.arange(a + step / 2, b, step) for a, b in zip(lo, hi)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    return grid.reshape(-1, 3)


def test_from_arrays_voxelises_points_and_grounds_objects() -> None:
    wall = _box_points([2.0, 0.0, 0.0], [2.2, 3.0, 1.5], 0.05)
    cloud = np.ascontiguousarray(wall, dtype=np.float64)
    objects: list[dict[str, object]] = [
        {"id": "mug_1", "label": "mug", "center": [3.5, 1.0, 0.8], "size": [0.1, 0.1, 0.1]},
        {"id": "sofa_1", "label": "red sofa", "center": [3.5, 2.5, 0.4], "size": None,
         "score": 0.9},
    ]
    scene = limp_py.Scene.from_arrays(
        cloud,
        objects,
        [0.5, 1.0, 0.0],
        name="perceived",
        bounds=([0.0, 0.0, 0.0], [5.0, 4.0, 2.0]),
        resolution=0.05,
        robot_radius=0.3,
    )
    assert scene.name == "perceived"
    assert [o["id"] for o in scene.objects] == ["mug_1", "sofa_1"]
    assert scene.objects[1]["score"] == 0.9
    assert limp_py.ground(scene, "mug") == ["mug_1"]
    assert limp_py.ground(scene, "sofa") == ["sofa_1"]
    # The wall (x in [2.0, 2.2]) blocks y < 3.0, so the path to the mug must go round it.
    p = limp_py.plan(scene, formula="F near[mug]", near=0.5)
    assert p.verified
    waypoints = np.concatenate(p.paths)
    crossing = waypoints[(waypoints[:, 0] > 1.9) & (waypoints[:, 0] < 2.3)]
    assert crossing.size == 0 or (crossing[:, 1] > 3.0).all()


def test_from_arrays_default_bounds_and_errors() -> None:
    cloud = _box_points([1.0, 1.0, 0.0], [1.2, 1.2, 0.5], 0.05)
    # Default bounds reach one voxel past the start: only a tiny robot fits there.
    scene = limp_py.Scene.from_arrays(cloud, [], [0.5, 0.5, 0.0], robot_radius=0.02)
    lo, hi = scene.bounds
    assert lo[0] <= 0.45 and hi[0] >= 1.2
    with pytest.raises(ValueError, match="N x 3"):
        limp_py.Scene.from_arrays(np.zeros((4, 2)), [], [0.5, 0.5, 0.0])
    with pytest.raises(TypeError):
        limp_py.Scene.from_arrays(np.zeros((4, 3), dtype=np.float32), [], [0.5, 0.5, 0.0])
    with pytest.raises(limp_py.SceneSpecError):
        limp_py.Scene.from_arrays(cloud, [{"id": "x"}], [0.5, 0.5, 0.0])
    with pytest.raises(limp_py.InvalidSceneError):
        # The robot starts inside the box of points.
        limp_py.Scene.from_arrays(cloud, [], [1.1, 1.1, 0.0], robot_radius=0.2)


def test_from_arrays_names_a_non_finite_point_and_reads_any_layout(tmp_path: Path) -> None:
    cloud = _box_points([1.0, 1.0, 0.0], [1.2, 1.2, 0.5], 0.05)
    bad = cloud.copy()
    bad[2, 1] = np.nan
    with pytest.raises(limp_py.InvalidSceneError, match=r"points\[2\]"):
        limp_py.Scene.from_arrays(bad, [], [0.5, 0.5, 0.0], robot_radius=0.02)
    # A Fortran-ordered copy (read row by row, not in place) gives the same scene.
    c = limp_py.Scene.from_arrays(cloud, [], [0.5, 0.5, 0.0], robot_radius=0.02)
    f = limp_py.Scene.from_arrays(np.asfortranarray(cloud), [], [0.5, 0.5, 0.0], robot_radius=0.02)
    c.to_mcap(tmp_path / "c.mcap")
    f.to_mcap(tmp_path / "f.mcap")
    assert (tmp_path / "c.mcap").read_bytes() == (tmp_path / "f.mcap").read_bytes()
    again = limp_py.Scene.from_mcap(tmp_path / "c.mcap")
    assert again.bounds == c.bounds


def test_from_arrays_takes_numpy_detections_as_rows_or_columns() -> None:
    cloud = _box_points([2.0, 0.0, 0.0], [2.2, 3.0, 1.5], 0.05)
    centers = np.array([[3.5, 1.0, 0.8], [3.5, 2.5, 0.4]])
    rows = [
        {"id": "mug_1", "label": "mug", "center": centers[0], "score": np.float32(0.5)},
        {"id": "sofa_1", "label": "red sofa", "center": centers[1], "size": np.ones(3)},
    ]
    columns = {
        "id": ["mug_1", "sofa_1"],
        "label": np.array(["mug", "red sofa"]),
        "center": centers,
        "score": np.array([0.5, 0.9]),
    }
    by_rows = limp_py.Scene.from_arrays(cloud, rows, [0.5, 1.0, 0.0])
    by_columns = limp_py.Scene.from_arrays(cloud, columns, [0.5, 1.0, 0.0])
    for scene in (by_rows, by_columns):
        assert [o["id"] for o in scene.objects] == ["mug_1", "sofa_1"]
        assert scene.objects[1]["center"] == [3.5, 2.5, 0.4]
        assert limp_py.ground(scene, "red_sofa") == ["sofa_1"]
    assert by_rows.objects[0]["score"] == 0.5
    assert by_rows.objects[1]["size"] == [1.0, 1.0, 1.0]
    assert by_columns.objects[1]["score"] == 0.9
    with pytest.raises(ValueError, match=r"objects\['label'\] has 1 rows"):
        limp_py.Scene.from_arrays(cloud, {"id": ["a", "b"], "label": ["x"]}, [0.5, 1.0, 0.0])
    with pytest.raises(TypeError, match="list of dicts or a dict of columns"):
        limp_py.Scene.from_arrays(cloud, [{"id": "a", "label": "x", "center": object()}],
                                  [0.5, 1.0, 0.0])
