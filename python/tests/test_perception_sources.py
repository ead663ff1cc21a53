"""The frame readers of ``limp_py.perception.sources``.

Real data (``../shared/data`` beside the repository; the tests that need it skip when it
is absent): the Redwood living-room frames and the TUM sample (``rgbd/``), and rosbag2
test bags without images (``mcap/``). Everything else is written here: TUM and Redwood
folders, ROS 2 bags written with ``rosbags`` (MCAP storage, ROS 2 Humble message types),
and scene MCAP keyframes.

The Redwood conventions test is the one that pins the camera convention down: with the
poses of ``trajectory.log`` as ``T_map_camera`` of the optical frame, frames 0 and 4 of
the living room back-project onto the same surfaces.
"""

from __future__ import annotations

import dataclasses
import doctest
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from limp_py.perception.frame import Frame, FrameError, PerceptionError, SourceError
from limp_py.perception.geometry import (
    back_project,
    interpolate_pose,
    matrix_to_quaternion,
    quaternion_to_matrix,
)
from limp_py.perception.sources import (
    TUM_DEFAULT_K,
    Y_UP_TO_Z_UP,
    frame_from_files,
    read_frames,
    read_keyframes,
    read_redwood_trajectory,
    write_keyframes,
)

Image = pytest.importorskip("PIL.Image")

REPO = Path(__file__).resolve().parents[2]
SHARED = REPO.parent / "shared" / "data"
REDWOOD = SHARED / "rgbd" / "redwood-livingroom1-open3d"
TUM_SAMPLE = SHARED / "rgbd" / "tum-open3d-sample"
ROSBAG_FIXTURES = SHARED / "mcap" / "rosbag2-test-fixtures"


def need(path: Path) -> Path:
    if not path.exists():
        pytest.skip(f"{path} is absent (the shared third-party data beside the repository)")
    return path


def rz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def ry(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1.0, 0], [-s, 0, c]])


def rigid(r: np.ndarray, t: Any) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = r
    m[:3, 3] = t
    return m


K8 = np.array([[10.0, 0, 3.5], [0, 10.0, 2.5], [0, 0, 1]])


def synthetic_frame(seed: int, t: float, w: int = 8, h: int = 6) -> Frame:
    rng = np.random.default_rng(seed)
    depth = rng.uniform(0.5, 4.0, (h, w)).astype(np.float32)
    depth[0, 0] = np.nan
    depth[1, 2] = 0.0
    return Frame(rgb=rng.integers(0, 256, (h, w, 3), dtype=np.uint8), depth=depth, K=K8,
                 T_map_camera=rigid(rz(0.3 * seed) @ ry(-0.2), [seed, 2.0, 1.5]),
                 timestamp=t, frame_id=f"f{seed}")


# ------------------------------------------------------------------ geometry


def test_back_project_by_hand() -> None:
    depth = np.zeros((3, 4), np.float32)
    depth[2, 3] = 2.0
    depth[0, 1] = np.nan
    depth[1, 0] = 1.0
    pose = rigid(rz(math.pi / 2), [1.0, 2.0, 3.0])
    f = Frame(rgb=np.zeros((3, 4, 3), np.uint8), depth=depth,
              K=np.array([[4.0, 0, 1.5], [0, 2.0, 1.0], [0, 0, 1]]), T_map_camera=pose,
              timestamp=0.0, frame_id="f")
    cam = np.array([[(0 - 1.5) * 1.0 / 4, 0.0, 1.0], [(3 - 1.5) * 2.0 / 4, (2 - 1) * 2.0 / 2, 2.0]])
    expected = cam @ rz(math.pi / 2).T + [1.0, 2.0, 3.0]
    np.testing.assert_allclose(back_project(f), expected, atol=1e-12)
    # stride keeps pixels with u % 2 == v % 2 == 0: only (0, 0), which is empty here.
    assert back_project(f, stride=2).shape == (0, 3)
    with pytest.raises(PerceptionError, match="stride"):
        back_project(f, stride=0)


def test_quaternions_and_interpolation() -> None:
    r = rz(0.7) @ ry(-1.1)
    np.testing.assert_allclose(quaternion_to_matrix(matrix_to_quaternion(r)), r, atol=1e-12)
    # The ROS camera_link -> optical rotation: optical z = link x, x = -link y, y = -link z.
    np.testing.assert_allclose(quaternion_to_matrix([-0.5, 0.5, -0.5, 0.5]),
                               [[0, 0, 1], [-1, 0, 0], [0, -1, 0]], atol=1e-12)
    q0, q1 = [0, 0, math.sin(0.1), math.cos(0.1)], [0, 0, -math.sin(0.5), -math.cos(0.5)]
    mid = interpolate_pose([0, 0, 0], q0, [2, 4, 6], q1, 0.25)  # q1 = -q(yaw 1.0)
    np.testing.assert_allclose(mid, rigid(rz(0.2 + 0.25 * 0.8), [0.5, 1, 1.5]), atol=1e-12)
    with pytest.raises(ValueError, match="not a rotation"):
        quaternion_to_matrix([0, 0, 0, 0])


def test_geometry_doctest() -> None:
    from limp_py.perception import geometry

    assert doctest.testmod(geometry).failed == 0


# ------------------------------------------------------------------ Redwood


def test_redwood_frames_match_the_files() -> None:
    root = need(REDWOOD)
    frames = list(read_frames(root))
    assert [f.frame_id for f in frames] == ["00000", "00001", "00002", "00003", "00004"]
    assert [f.timestamp for f in frames] == [k / 30 for k in range(5)]
    poses = read_redwood_trajectory(root / "RGBD" / "trajectory.log")
    raw = np.asarray(Image.open(root / "RGBD" / "depth" / "00003.png"))
    color = np.asarray(Image.open(root / "RGBD" / "color" / "00003.jpg").convert("RGB"))
    f3 = frames[3]
    np.testing.assert_array_equal(f3.depth, (raw / 1000.0).astype(np.float32))
    np.testing.assert_array_equal(f3.rgb, color)
    np.testing.assert_array_equal(f3.K, [[525, 0, 319.5], [0, 525, 239.5], [0, 0, 1]])
    np.testing.assert_array_equal(f3.T_map_camera, poses[3])
    # The RGBD/ folder itself, stride and max_frames.
    sub = list(read_frames(root / "RGBD", intrinsics=root / "camera_primesense.json",
                           stride=2, max_frames=2))
    assert [f.frame_id for f in sub] == ["00000", "00002"]
    assert list(read_frames(root, max_frames=0)) == []


def _nearest(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """For each point of ``b``, the distance to its nearest point of ``a`` (brute force)."""
    a32, b32 = a.astype(np.float32), b.astype(np.float32)
    a2 = (a32 * a32).sum(1)
    out = []
    for s in range(0, len(b32), 500):
        c = b32[s: s + 500]
        d2 = (a2[None, :] - 2 * c @ a32.T).min(1) + (c * c).sum(1)
        out.append(np.sqrt(np.maximum(d2, 0)))
    return np.concatenate(out)


def _seen_by(points: np.ndarray, f: Frame) -> np.ndarray:
    """Which map points project into ``f``'s image onto a pixel with depth."""
    t = np.linalg.inv(f.T_map_camera)
    q = points @ t[:3, :3].T + t[:3, 3]
    z = np.where(q[:, 2] > 0, q[:, 2], np.nan)
    u = np.rint(f.K[0, 0] * q[:, 0] / z + f.K[0, 2])
    v = np.rint(f.K[1, 1] * q[:, 1] / z + f.K[1, 2])
    h, w = f.depth.shape
    ok = (q[:, 2] > 0) & (u >= 0) & (u < w) & (v >= 0) & (v < h)
    ok[ok] &= f.depth[v[ok].astype(int), u[ok].astype(int)] > 0
    return ok


def _overlap_distance(a: Frame, b: Frame) -> tuple[float, float]:
    """(median distance from 1,500 points of ``b`` that ``a`` also sees to ``a``'s cloud
    (stride 2), the fraction of ``b``'s points that ``a`` sees)."""
    cloud_a = back_project(a, stride=2)
    cloud_b = back_project(b)
    sample = cloud_b[np.random.default_rng(0).choice(len(cloud_b), 1500, replace=False)]
    seen = _seen_by(sample, a)
    return float(np.median(_nearest(cloud_a, sample[seen]))), float(seen.mean())


def test_redwood_conventions_frames_agree_in_the_map() -> None:
    """Frames 0 and 4 (10 cm and 3 degrees apart), back-projected with the trajectory's
    poses, lie on the same surfaces: of 1,500 points of frame 4, the 97 % that frame 0
    also sees (reprojection onto a pixel with depth) are a median 5.3 mm from frame 0's
    cloud (stride 2: 8 mm between points at 2 m; 3.9 mm at full resolution, the data's
    simulated sensor noise), asserted under 1 cm. Wrong conventions put them apart: the
    inverse pose (world-to-camera read as camera-to-world) gives 48 mm and an OpenGL
    camera (y up, z backward) 47 mm, asserted over 3 cm and five times the right one.
    (Frames 0 and 1 are too close to tell: 5.1 mm right, 12-13 mm wrong.)"""
    root = need(REDWOOD)
    f0, _, _, _, f4 = read_frames(root)
    right, seen = _overlap_distance(f0, f4)
    assert right < 0.01, right
    assert seen > 0.9, seen

    def moved(f: Frame, pose: np.ndarray) -> Frame:
        return dataclasses.replace(f, T_map_camera=pose)

    gl = np.diag([1.0, -1.0, -1.0, 1.0])
    for wrong in (np.linalg.inv, lambda t: t @ gl):
        d, _ = _overlap_distance(moved(f0, wrong(f0.T_map_camera)),
                                 moved(f4, wrong(f4.T_map_camera)))
        assert d > 0.03 and d > 5 * right, (d, right)


def test_redwood_world_is_y_up() -> None:
    """The living room's world has y up: the camera's y axis (down in the image) points
    along world -y, and the floor (the most common height) is the lowest surface. With
    ``Y_UP_TO_Z_UP`` the camera looks along the map's horizontal and the floor is the
    lowest z."""
    root = need(REDWOOD)
    f0 = next(read_frames(root))
    assert f0.T_map_camera[1, 1] < -0.99
    m0 = next(read_frames(root, T_map_world=Y_UP_TO_Z_UP))
    np.testing.assert_allclose(m0.T_map_camera, Y_UP_TO_Z_UP @ f0.T_map_camera)
    assert m0.T_map_camera[2, 1] < -0.99  # image down = map down
    z = back_project(m0, stride=4)[:, 2]
    counts, edges = np.histogram(z, bins=20)
    assert counts.argmax() == 0, counts  # the floor is the largest and lowest surface
    assert m0.T_map_camera[2, 3] - edges[0] > 0.3  # the camera is above it


def _redwood_copy(tmp: Path, n: int = 3, poses: int | None = None) -> Path:
    """A small Redwood folder (4x3 images) with ``n`` frames and ``poses`` poses."""
    d = tmp / "RGBD"
    (d / "color").mkdir(parents=True)
    (d / "depth").mkdir()
    for k in range(n):
        Image.fromarray(np.full((3, 4, 3), 10 * k, np.uint8)).save(d / "color" / f"{k:05d}.png")
        Image.fromarray(np.full((3, 4), 1000 + k, np.uint16)).save(d / "depth" / f"{k:05d}.png")
    blocks = [f"{k} {k} {k + 1}\n" + "\n".join(" ".join(str(float(x)) for x in row)
                                              for row in rigid(rz(0.1 * k), [k, 0, 0]))
              for k in range(n if poses is None else poses)]
    (d / "trajectory.log").write_text("\n".join(blocks) + "\n")
    (tmp / "camera_primesense.json").write_text(json.dumps(
        {"width": 4, "height": 3, "intrinsic_matrix": [5.0, 0, 0, 0, 5.0, 0, 1.5, 1.0, 1]}))
    return tmp


def test_redwood_without_match_file(tmp_path: Path) -> None:
    root = _redwood_copy(tmp_path)
    frames = list(read_frames(root))
    assert [f.frame_id for f in frames] == ["00000", "00001", "00002"]
    np.testing.assert_array_equal(frames[2].depth, np.full((3, 4), 1.002, np.float32))
    np.testing.assert_allclose(frames[1].T_map_camera, rigid(rz(0.1), [1, 0, 0]))
    np.testing.assert_array_equal(frames[0].K, [[5, 0, 1.5], [0, 5, 1], [0, 0, 1]])


def test_redwood_bad_input(tmp_path: Path) -> None:
    short = _redwood_copy(tmp_path / "short", n=3, poses=2)
    with pytest.raises(SourceError, match=r"trajectory.log: 2 poses for 3 frames; frame 00002"):
        next(read_frames(short))

    sizes = _redwood_copy(tmp_path / "sizes")
    Image.fromarray(np.zeros((3, 5), np.uint16)).save(sizes / "RGBD" / "depth" / "00001.png")
    frames = read_frames(sizes, intrinsics=np.eye(3))
    next(frames)
    with pytest.raises(FrameError, match=r"frame 00001: depth 00001.png is 5x3 but colour "
                                         r"00001.png is 4x3"):
        next(frames)

    broken = _redwood_copy(tmp_path / "broken")
    (broken / "RGBD" / "color" / "00000.png").write_bytes(b"not an image")
    with pytest.raises(SourceError, match=r"color/00000.png: cannot read the colour image"):
        next(read_frames(broken))

    no_k = _redwood_copy(tmp_path / "no_k")
    (no_k / "camera_primesense.json").unlink()
    with pytest.raises(SourceError, match="missing intrinsics: no camera_primesense.json"):
        next(read_frames(no_k))

    wrong_k = _redwood_copy(tmp_path / "wrong_k")
    (wrong_k / "camera_primesense.json").write_text(json.dumps(
        {"width": 640, "height": 480, "intrinsic_matrix": [5.0, 0, 0, 0, 5.0, 0, 1.5, 1.0, 1]}))
    with pytest.raises(FrameError, match="frame 00000: the intrinsics are for 640x480 images"):
        next(read_frames(wrong_k))

    bad_json = _redwood_copy(tmp_path / "bad_json")
    (bad_json / "camera_primesense.json").write_text('{"intrinsic_matrix": [1, 2]}')
    with pytest.raises(SourceError, match="field intrinsic_matrix must be 9 numbers"):
        next(read_frames(bad_json))

    no_poses = _redwood_copy(tmp_path / "no_poses")
    (no_poses / "RGBD" / "trajectory.log").unlink()
    with pytest.raises(SourceError, match="missing poses: no trajectory.log"):
        next(read_frames(no_poses))

    with pytest.raises(ValueError, match="color_topic does not apply to a Redwood folder"):
        read_frames(no_poses, color_topic="/x")


# ------------------------------------------------------------------ TUM


def test_tum_sample_pair() -> None:
    root = need(TUM_SAMPLE)
    f = frame_from_files(root / "TUM_color.png", root / "TUM_depth.png", TUM_DEFAULT_K,
                         depth_scale=5000)
    raw = np.asarray(Image.open(root / "TUM_depth.png"))
    np.testing.assert_array_equal(f.depth, (raw / 5000.0).astype(np.float32))
    np.testing.assert_array_equal(f.T_map_camera, np.eye(4))
    assert f.frame_id == "TUM_color" and f.size == (640, 480)
    valid = f.depth[f.depth > 0]
    assert 0.3 < np.median(valid) < 5.0  # an indoor scene in metres
    with pytest.raises(SourceError, match="frame_from_files"):
        read_frames(root)


def tum_pose(t: float) -> np.ndarray:
    """The TUM test camera moves along x at 1 m/s and turns at 8 rad/s."""
    return rigid(rz(8 * t), [t, 0, 1.5])


def _tum_folder(tmp: Path, gt_stamps: tuple[float, ...] = (1.0, 1.05, 1.1, 1.15, 1.2)) -> Path:
    """Colour at 1.00, 1.10, 1.20, 1.30 s; depth 5 ms off except the last (at 1.36 s,
    past 0.02 s); ground truth at ``gt_stamps``."""
    (tmp / "rgb").mkdir(parents=True)
    (tmp / "depth").mkdir()
    rgb_lines, depth_lines = ["# color images", "# file", "# timestamp filename"], ["# depth"]
    for k, (tc, td) in enumerate([("1.000000", "1.005000"), ("1.100000", "1.105000"),
                                  ("1.200000", "1.195000"), ("1.300000", "1.360000")]):
        Image.fromarray(np.full((3, 4, 3), k, np.uint8)).save(tmp / "rgb" / f"{tc}.png")
        Image.fromarray(np.full((3, 4), 5000 * (k + 1), np.uint16)).save(
            tmp / "depth" / f"{td}.png")
        rgb_lines.append(f"{tc} rgb/{tc}.png")
        depth_lines.append(f"{td} depth/{td}.png")
    (tmp / "rgb.txt").write_text("\n".join(rgb_lines) + "\n")
    (tmp / "depth.txt").write_text("\n".join(depth_lines) + "\n")
    gt = ["# timestamp tx ty tz qx qy qz qw"]
    for t in gt_stamps:
        q = matrix_to_quaternion(tum_pose(t))
        gt.append(f"{t:.4f} {t} 0 1.5 " + " ".join(repr(float(c)) for c in q))
    (tmp / "groundtruth.txt").write_text("\n".join(gt) + "\n")
    return tmp


def test_tum_folder(tmp_path: Path) -> None:
    root = _tum_folder(tmp_path)
    # The frame at 1.30 s has no depth within 0.02 s.
    frames = list(read_frames(root))
    assert [f.frame_id for f in frames] == ["1.000000", "1.100000", "1.200000"]
    assert [f.timestamp for f in frames] == [1.0, 1.1, 1.2]
    np.testing.assert_array_equal(frames[1].depth, np.full((3, 4), 2.0, np.float32))
    np.testing.assert_array_equal(frames[1].rgb, np.full((3, 4, 3), 1, np.uint8))
    np.testing.assert_array_equal(frames[0].K, TUM_DEFAULT_K)
    np.testing.assert_allclose(frames[1].T_map_camera, tum_pose(1.1), atol=1e-12)
    assert [f.frame_id for f in read_frames(root, stride=2)] == ["1.000000", "1.200000"]


def test_tum_interpolates_and_reports_missing_poses(tmp_path: Path) -> None:
    # 1.10 s is a sixth of the way from the sample at 1.09 s to the one at 1.15 s.
    root = _tum_folder(tmp_path / "a", gt_stamps=(1.0, 1.09, 1.15, 1.2))
    f1 = list(read_frames(root))[1]
    np.testing.assert_allclose(f1.T_map_camera, tum_pose(1.1), atol=1e-9)
    # Ground truth from 1.15 s on: the frames at 1.00 and 1.10 s have none within 0.02 s.
    late = _tum_folder(tmp_path / "b", gt_stamps=(1.15, 1.2))
    with pytest.raises(SourceError, match=r"frame 1.000000: missing pose: no groundtruth.txt "
                                          r"sample within 0.02 s"):
        next(read_frames(late))
    with pytest.warns(UserWarning, match="skipping frames without a pose"):
        kept = list(read_frames(late, on_missing="skip"))
    assert [f.frame_id for f in kept] == ["1.200000"]
    (late / "groundtruth.txt").unlink()
    with pytest.raises(SourceError, match="missing poses: no groundtruth.txt"):
        next(read_frames(late))


# ------------------------------------------------------------------ ROS 2 bags

ROS_W, ROS_H = 8, 6
# camera_link -> optical (ROS): the quaternion and, independently, its matrix.
Q_OPTICAL = (-0.5, 0.5, -0.5, 0.5)
R_OPTICAL = np.array([[0, 0, 1.0], [-1, 0, 0], [0, -1, 0]])
T_BASE_LINK = rigid(ry(0.1), [0.3, 0.0, 1.2])


def t_map_base(t: float) -> np.ndarray:
    """The robot moves along x at 1 m/s and turns at 0.2 rad/s."""
    return rigid(rz(0.2 * t), [2.0 + t, -1.0, 0.0])


def expected_pose(t: float) -> np.ndarray:
    return t_map_base(t) @ T_BASE_LINK @ rigid(R_OPTICAL, [0, 0, 0])


class BagWriter:
    """A rosbag2 (MCAP storage) written with rosbags and ROS 2 Humble message types."""

    def __init__(self, path: Path, storage: str = "MCAP") -> None:
        rosbag2 = pytest.importorskip("rosbags.rosbag2")
        typesys = pytest.importorskip("rosbags.typesys")
        self.store = typesys.get_typestore(typesys.Stores.ROS2_HUMBLE)
        self.writer = rosbag2.Writer(path, version=9,
                                     storage_plugin=getattr(rosbag2.StoragePlugin, storage))
        self.writer.open()
        self.conns: dict[str, Any] = {}
        self.path = path

    def t(self, name: str) -> Any:
        return self.store.types[name]

    def header(self, stamp: float, frame: str) -> Any:
        ns = round(stamp * 1e9)
        time = self.t("builtin_interfaces/msg/Time")(sec=ns // 10**9, nanosec=ns % 10**9)
        return self.t("std_msgs/msg/Header")(stamp=time, frame_id=frame)

    def write(self, topic: str, msg: Any, stamp: float) -> None:
        typ = msg.__msgtype__
        if topic not in self.conns:
            self.conns[topic] = self.writer.add_connection(topic, typ, typestore=self.store)
        self.writer.write(self.conns[topic], round(stamp * 1e9),
                          self.store.serialize_cdr(msg, typ))

    def image(self, topic: str, stamp: float, frame: str, encoding: str,
              pixels: np.ndarray, big_endian: bool = False) -> None:
        h, w = pixels.shape[:2]
        if big_endian:
            pixels = pixels.astype(pixels.dtype.newbyteorder(">"))
        data = np.ascontiguousarray(pixels).view(np.uint8).reshape(-1)
        msg = self.t("sensor_msgs/msg/Image")(header=self.header(stamp, frame), height=h, width=w,
                                             encoding=encoding, is_bigendian=int(big_endian),
                                             step=data.size // h, data=data)
        self.write(topic, msg, stamp)

    def compressed(self, topic: str, stamp: float, frame: str, rgb: np.ndarray) -> None:
        import io

        buf = io.BytesIO()
        Image.fromarray(rgb).save(buf, format="PNG")
        msg = self.t("sensor_msgs/msg/CompressedImage")(
            header=self.header(stamp, frame), format="png",
            data=np.frombuffer(buf.getvalue(), np.uint8))
        self.write(topic, msg, stamp)

    def info(self, topic: str, stamp: float, frame: str, k: np.ndarray,
             size: tuple[int, int] = (ROS_W, ROS_H)) -> None:
        roi = self.t("sensor_msgs/msg/RegionOfInterest")(x_offset=0, y_offset=0, height=0,
                                                         width=0, do_rectify=False)
        p = np.zeros(12)
        p[[0, 2, 5, 6, 10]] = [k[0, 0], k[0, 2], k[1, 1], k[1, 2], 1]
        msg = self.t("sensor_msgs/msg/CameraInfo")(
            header=self.header(stamp, frame), height=size[1], width=size[0],
            distortion_model="plumb_bob", d=np.zeros(5), k=k.reshape(-1).astype(np.float64),
            r=np.eye(3).reshape(-1), p=p, binning_x=0, binning_y=0, roi=roi)
        self.write(topic, msg, stamp)

    def tf(self, topic: str, stamp: float, parent: str, child: str, r: np.ndarray | None = None,
           t: Any = (0, 0, 0), q: Any = None) -> None:
        q = matrix_to_quaternion(r) if q is None else q
        g = "geometry_msgs/msg/"
        tr = self.t(g + "Transform")(translation=self.t(g + "Vector3")(x=t[0], y=t[1], z=t[2]),
                                     rotation=self.t(g + "Quaternion")(x=q[0], y=q[1], z=q[2],
                                                                       w=q[3]))
        ts = self.t(g + "TransformStamped")(header=self.header(stamp, parent),
                                            child_frame_id=child, transform=tr)
        self.write(topic, self.t("tf2_msgs/msg/TFMessage")(transforms=[ts]), stamp)

    def close(self) -> Path:
        self.writer.close()
        return self.path


OPTICAL = "camera_color_optical_frame"
DEPTH_STAMPS = [1.0, 1.1, 1.2]


def rgb_at(k: int) -> np.ndarray:
    return np.random.default_rng(k).integers(0, 256, (ROS_H, ROS_W, 3), dtype=np.uint8)


def depth_mm_at(k: int) -> np.ndarray:
    d = np.full((ROS_H, ROS_W), 1000 + 100 * k, np.uint16)
    d[0, :] = 0
    d[2, 3] = 65535
    return d


def write_bag(path: Path, *, root: str = "map", tf_start: float = 0.9, extra: bool = True,
              early_frame: bool = False, storage: str = "MCAP") -> Path:
    """Colour (bgr8) 4 ms after each depth (16UC1) at 1.0, 1.1, 1.2 s; an extra colour
    at 1.05 s and an extra depth at 1.3 s without a partner; CameraInfo at 1.0 s;
    ``root -> base_link`` every 0.15 s from ``tf_start`` (dynamic), ``base_link ->
    camera_link -> optical`` static."""
    b = BagWriter(path, storage)
    b.tf("/tf_static", 0.0, "base_link", "camera_link", r=T_BASE_LINK[:3, :3],
         t=T_BASE_LINK[:3, 3])
    b.tf("/tf_static", 0.0, "camera_link", OPTICAL, q=Q_OPTICAL)
    b.info("/camera/color/camera_info", 0.6 if early_frame else 1.0, OPTICAL, K8)
    stamps = ([0.5] if early_frame else []) + DEPTH_STAMPS
    for t in np.arange(tf_start, 1.45, 0.15):
        pose = t_map_base(float(t))
        b.tf("/tf", float(t), root, "base_link", r=pose[:3, :3], t=pose[:3, 3])
    for k, t in enumerate(stamps):
        b.image("/camera/depth/image_rect_raw", t, OPTICAL, "16UC1", depth_mm_at(k))
        b.image("/camera/color/image_raw", t + 0.004, OPTICAL, "bgr8", rgb_at(k)[:, :, ::-1])
    if extra:
        b.image("/camera/color/image_raw", 1.05, OPTICAL, "bgr8", rgb_at(9)[:, :, ::-1])
        b.image("/camera/depth/image_rect_raw", 1.3, OPTICAL, "16UC1", depth_mm_at(9))
    return b.close()


def test_rosbag_frames(tmp_path: Path) -> None:
    bag = write_bag(tmp_path / "bag")
    frames = list(read_frames(bag))
    assert [f.timestamp for f in frames] == DEPTH_STAMPS
    assert [f.frame_id for f in frames] == ["1.000000000", "1.100000000", "1.200000000"]
    for k, (f, t) in enumerate(zip(frames, DEPTH_STAMPS)):
        np.testing.assert_array_equal(f.K, K8)
        np.testing.assert_array_equal(f.rgb, rgb_at(k))
        np.testing.assert_array_equal(f.depth, depth_mm_at(k).astype(np.float32) / 1000)
        # tf every 0.15 s from 0.9: 1.0 and 1.1 are interpolated, 1.2 is a sample; the
        # motion is linear in position and yaw, so interpolation is exact.
        np.testing.assert_allclose(f.T_map_camera, expected_pose(t), atol=1e-9)
    assert frames[0].depth[2, 3] == np.float32(65.535)
    # The bare .mcap file inside the bag folder reads the same.
    (mcap_file,) = bag.glob("*.mcap")
    bare = list(read_frames(mcap_file, stride=2))
    assert [f.timestamp for f in bare] == [1.0, 1.2]
    np.testing.assert_array_equal(bare[1].depth, frames[2].depth)
    # intrinsics and depth_scale replace the recorded ones.
    k2 = np.array([[20.0, 0, 4], [0, 20.0, 3], [0, 0, 1]])
    f = next(read_frames(bag, intrinsics=k2, depth_scale=500.0))
    np.testing.assert_array_equal(f.K, k2)
    np.testing.assert_array_equal(f.depth, depth_mm_at(0).astype(np.float32) / 500)


def test_rosbag_sqlite3_storage(tmp_path: Path) -> None:
    """rosbag2's other storage (.db3): the folder and the bare file."""
    bag = write_bag(tmp_path / "bag", storage="SQLITE3")
    (db3,) = bag.glob("*.db3")
    for path in (bag, db3):
        frames = list(read_frames(path))
        assert [f.timestamp for f in frames] == DEPTH_STAMPS
        np.testing.assert_allclose(frames[1].T_map_camera, expected_pose(1.1), atol=1e-9)


def test_rosbag_compressed_colour_and_float_depth(tmp_path: Path) -> None:
    b = BagWriter(tmp_path / "bag")
    b.tf("/tf_static", 0.0, "map", OPTICAL, r=np.eye(3), t=(1, 2, 3))
    b.info("/cam/info", 2.0, OPTICAL, K8)
    depth = np.linspace(0.5, 3.0, ROS_W * ROS_H, dtype=np.float32).reshape(ROS_H, ROS_W)
    depth[1, 1], depth[2, 2], depth[3, 3] = np.nan, np.inf, -np.inf
    b.image("/cam/depth", 2.0, OPTICAL, "32FC1", depth)
    b.compressed("/cam/color", 2.01, OPTICAL, rgb_at(3))
    # A 16-bit infrared image (mono16, big-endian here) is not taken for depth unless named.
    b.image("/cam/ir", 2.0, OPTICAL, "mono16", depth_mm_at(1), big_endian=True)
    bag = b.close()
    (f,) = read_frames(bag)
    np.testing.assert_array_equal(f.rgb, rgb_at(3))  # PNG is lossless
    expected = depth.copy()
    expected[2, 2] = expected[3, 3] = np.nan  # out of range (REP 118): no reading
    np.testing.assert_array_equal(f.depth, expected)
    np.testing.assert_array_equal(f.T_map_camera, rigid(np.eye(3), [1, 2, 3]))
    (ir,) = read_frames(bag, depth_topic="/cam/ir")
    np.testing.assert_array_equal(ir.depth, depth_mm_at(1).astype(np.float32) / 1000)


def test_rosbag_topic_selection(tmp_path: Path) -> None:
    b = BagWriter(tmp_path / "bag")
    b.tf("/tf_static", 0.0, "map", OPTICAL, r=np.eye(3))
    for cam in ("left", "right"):
        b.info(f"/{cam}/depth/camera_info", 1.0, OPTICAL, K8)
        b.image(f"/{cam}/depth/image", 1.0, OPTICAL, "16UC1", depth_mm_at(0))
        b.image(f"/{cam}/color/image", 1.0, OPTICAL, "rgb8", rgb_at(0 if cam == "left" else 1))
    b.image("/ir/image", 1.0, OPTICAL, "mono8", np.zeros((ROS_H, ROS_W), np.uint8))
    bag = b.close()
    with pytest.raises(SourceError, match=r"2 color topics \(/left/color/image, "
                                          r"/right/color/image\); name one with color_topic="):
        next(read_frames(bag))
    with pytest.raises(SourceError, match=r"color topic /front/color is not in the bag; the bag "
                                          r"has topics .*/ir/image \(sensor_msgs/msg/Image, mono8\)"):
        next(read_frames(bag, color_topic="/front/color", depth_topic="/left/depth/image"))
    # Named topics; the CameraInfo beside the depth topic.
    (f,) = read_frames(bag, color_topic="/right/color/image", depth_topic="/right/depth/image")
    np.testing.assert_array_equal(f.rgb, rgb_at(1))
    # A camera namespace.
    (f,) = read_frames(bag, camera="right")
    np.testing.assert_array_equal(f.rgb, rgb_at(1))
    with pytest.raises(SourceError, match="colour encoding 'mono8' is not supported"):
        next(read_frames(bag, color_topic="/ir/image", depth_topic="/left/depth/image"))
    with pytest.raises(SourceError, match=r"depth topic /left/color/camera_info is not in the bag"):
        next(read_frames(bag, camera="left", depth_topic="/left/color/camera_info"))
    with pytest.raises(SourceError, match=r"info topic /left/color/image is sensor_msgs/msg/Image"):
        next(read_frames(bag, camera="left", info_topic="/left/color/image"))


def test_rosbag_missing_poses_and_intrinsics(tmp_path: Path) -> None:
    bag = write_bag(tmp_path / "early", early_frame=True)
    with pytest.raises(SourceError, match=r"frame 0.500000000: missing pose map -> "
                                          r"camera_color_optical_frame: no transform map -> "
                                          r"base_link within 0.1 s"):
        next(read_frames(bag))
    with pytest.warns(UserWarning, match="skipping frames without a pose"):
        frames = list(read_frames(bag, on_missing="skip"))
    assert [f.timestamp for f in frames] == DEPTH_STAMPS
    with pytest.raises(SourceError, match=r"frame 0.500000000: missing intrinsics: no "
                                          r"sensor_msgs/msg/CameraInfo on /camera/color/camera_info"
                                          r" stamped at or before it \(the first is at 0.6"):
        next(read_frames(bag, tf_tolerance=1.0))
    with pytest.raises(SourceError, match="frame 'world' is not in the tf tree"):
        next(read_frames(bag, map_frame="world"))

    # No map frame: odom.
    odom = write_bag(tmp_path / "odom", root="odom")
    f = next(read_frames(odom))
    np.testing.assert_allclose(f.T_map_camera, expected_pose(1.0), atol=1e-9)

    b = BagWriter(tmp_path / "no_tf")
    b.info("/c/info", 1.0, OPTICAL, K8)
    b.image("/c/depth", 1.0, OPTICAL, "16UC1", depth_mm_at(0))
    b.image("/c/color", 1.0, OPTICAL, "rgb8", rgb_at(0))
    with pytest.raises(SourceError, match=r"missing poses: the bag has no tf"):
        next(read_frames(b.close()))


def test_rosbag_inconsistent_images(tmp_path: Path) -> None:
    b = BagWriter(tmp_path / "sizes")
    b.tf("/tf_static", 0.0, "map", OPTICAL, r=np.eye(3))
    b.info("/c/info", 1.0, OPTICAL, K8)
    b.image("/c/depth", 1.0, OPTICAL, "16UC1", depth_mm_at(0))
    b.image("/c/color", 1.0, OPTICAL, "rgb8", rgb_at(0)[:, :-1])
    with pytest.raises(FrameError, match=r"frame 1.000000000: depth on /c/depth is 8x6 but "
                                         r"colour on /c/color is 7x6"):
        next(read_frames(b.close()))

    b = BagWriter(tmp_path / "unregistered")
    b.tf("/tf_static", 0.0, "map", OPTICAL, r=np.eye(3))
    b.info("/c/info", 1.0, OPTICAL, K8)
    b.image("/c/depth", 1.0, "camera_depth_optical_frame", "16UC1", depth_mm_at(0))
    b.image("/c/color", 1.0, OPTICAL, "rgb8", rgb_at(0))
    with pytest.raises(SourceError, match="the depth must be registered to the colour image"):
        next(read_frames(b.close()))

    b = BagWriter(tmp_path / "uncalibrated")
    b.tf("/tf_static", 0.0, "map", OPTICAL, r=np.eye(3))
    b.info("/c/info", 1.0, OPTICAL, np.zeros((3, 3)))
    b.image("/c/depth", 1.0, OPTICAL, "16UC1", depth_mm_at(0))
    b.image("/c/color", 1.0, OPTICAL, "rgb8", rgb_at(0))
    with pytest.raises(FrameError, match=r"/c/info has k = \[0.0, .*not a calibrated camera"):
        next(read_frames(b.close()))

    b = BagWriter(tmp_path / "info_size")
    b.tf("/tf_static", 0.0, "map", OPTICAL, r=np.eye(3))
    b.info("/c/info", 1.0, OPTICAL, K8, size=(640, 480))
    b.image("/c/depth", 1.0, OPTICAL, "16UC1", depth_mm_at(0))
    b.image("/c/color", 1.0, OPTICAL, "rgb8", rgb_at(0))
    with pytest.raises(FrameError, match="/c/info is for 640x480 images but the depth image is "
                                         "8x6"):
        next(read_frames(b.close()))


ROSBAG_FIXTURE_PATHS = [
    "rosbag2_py/test/resources/mcap/talker",
    "rosbag2_py/test/resources/mcap/talker/talker.mcap",
    "rosbag2_tests/resources/mcap/cdr_test",
    "rosbag2_tests/resources/mcap/bag_with_topics_and_service_events",
    "rosbag2_cpp/test/rosbag2_cpp/bags/only_topics.mcap",
]


@pytest.mark.parametrize("rel", ROSBAG_FIXTURE_PATHS)
def test_real_rosbag2_without_images(rel: str) -> None:
    """Real rosbag2 MCAPs (the ros2/rosbag2 test fixtures) hold no images: the error lists
    the topics found."""
    pytest.importorskip("rosbags")
    path = need(ROSBAG_FIXTURES / rel)
    with pytest.raises(SourceError, match=r"no color topic .*; the bag has topics /") as err:
        next(read_frames(path))
    if "talker" in rel:
        assert "/topic (std_msgs/msg/String)" in str(err.value)
        assert "/rosout (rcl_interfaces/msg/Log)" in str(err.value)


# ------------------------------------------------------------------ scene MCAP keyframes


def test_keyframes_round_trip(tmp_path: Path) -> None:
    pytest.importorskip("mcap_protobuf")
    pytest.importorskip("foxglove_schemas_protobuf")
    frames = [synthetic_frame(k, t) for k, t in enumerate([0.5, 1305031102.175304, 1305031103.0])]
    out = tmp_path / "keyframes.mcap"
    assert write_keyframes(out, iter(frames), camera="head") == 3
    assert not list(tmp_path.glob(".*tmp"))  # no temporary file left
    back = list(read_frames(out))
    assert len(back) == 3
    for a, b in zip(frames, back):
        np.testing.assert_array_equal(b.rgb, a.rgb)
        np.testing.assert_array_equal(b.depth, a.depth)  # 32FC1, NaN and 0 included
        np.testing.assert_array_equal(b.K, a.K)
        np.testing.assert_allclose(b.T_map_camera, a.T_map_camera, atol=1e-12)
        assert b.timestamp == a.timestamp
    assert back[1].frame_id == "1305031102.175304000"

    # 16UC1: millimetres, rounded; NaN becomes 0 (no reading).
    mm = tmp_path / "mm.mcap"
    write_keyframes(mm, frames[:1], camera="wrist", depth_encoding="16UC1")
    (f,) = read_keyframes(mm)
    expected = np.rint(np.nan_to_num(frames[0].depth) * 1000) / 1000
    np.testing.assert_allclose(f.depth, expected, atol=1e-7)
    assert f.depth[0, 0] == 0


def _write_raw(path: Path, messages: list[tuple[str, Any, int]]) -> None:
    from mcap_protobuf.writer import Writer

    with path.open("wb") as f:
        w = Writer(f)
        for topic, msg, ns in messages:
            w.write_message(topic, msg, log_time=ns, publish_time=ns)
        w.finish()


def _keyframe_messages(frame: Frame, camera: str, *, calibration: bool = True,
                       compressed: bool = False, pose: str = "pose") -> list[tuple[str, Any, int]]:
    """The messages of one keyframe, built here (not by write_keyframes)."""
    import io

    from foxglove_schemas_protobuf.CameraCalibration_pb2 import CameraCalibration
    from foxglove_schemas_protobuf.CompressedImage_pb2 import CompressedImage
    from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
    from foxglove_schemas_protobuf.Pose_pb2 import Pose
    from foxglove_schemas_protobuf.PoseInFrame_pb2 import PoseInFrame
    from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
    from foxglove_schemas_protobuf.RawImage_pb2 import RawImage
    from foxglove_schemas_protobuf.Vector3_pb2 import Vector3
    from google.protobuf.timestamp_pb2 import Timestamp

    ns = round(frame.timestamp * 1e9)
    ts = Timestamp(seconds=ns // 10**9, nanos=ns % 10**9)
    w, h = frame.size
    base = f"/camera/{camera}"
    out: list[tuple[str, Any, int]] = []
    if compressed:
        buf = io.BytesIO()
        Image.fromarray(frame.rgb).save(buf, format="PNG")
        out.append((f"{base}/image", CompressedImage(timestamp=ts, frame_id=f"{camera}_optical",
                                                     data=buf.getvalue(), format="png"), ns))
    else:
        out.append((f"{base}/image", RawImage(timestamp=ts, width=w, height=h, encoding="bgr8",
                                              step=3 * w, data=frame.rgb[:, :, ::-1].tobytes()),
                    ns))
    out.append((f"{base}/depth", RawImage(timestamp=ts, width=w, height=h, encoding="32FC1",
                                          step=4 * w, data=frame.depth.astype("<f4").tobytes()),
                ns))
    if calibration:
        out.append((f"{base}/calibration", CameraCalibration(
            timestamp=ts, width=w, height=h, K=frame.K.reshape(-1).tolist()), ns))
    q = matrix_to_quaternion(frame.T_map_camera)
    t = frame.T_map_camera[:3, 3]
    if pose == "pose":
        out.append((f"{base}/pose", PoseInFrame(
            timestamp=ts, frame_id="map",
            pose=Pose(position=Vector3(x=t[0], y=t[1], z=t[2]),
                      orientation=Quaternion(x=q[0], y=q[1], z=q[2], w=q[3]))), ns))
    elif pose == "tf":
        out.append(("/tf", FrameTransform(timestamp=ts, parent_frame_id="map",
                                          child_frame_id=f"{camera}_optical",
                                          translation=Vector3(x=t[0], y=t[1], z=t[2]),
                                          rotation=Quaternion(x=q[0], y=q[1], z=q[2], w=q[3])),
                    ns))
    return out


def test_keyframes_other_writers(tmp_path: Path) -> None:
    """bgr8 and PNG colour, the pose from /tf, two cameras."""
    pytest.importorskip("mcap_protobuf")
    pytest.importorskip("foxglove_schemas_protobuf")
    a, b = synthetic_frame(1, 2.0), synthetic_frame(2, 2.5)
    path = tmp_path / "two.mcap"
    _write_raw(path, _keyframe_messages(a, "head", pose="tf")
               + _keyframe_messages(b, "arm", compressed=True))
    with pytest.raises(SourceError, match=r"2 cameras \(arm, head\); name one with camera="):
        next(read_frames(path))
    (fa,) = read_frames(path, camera="head")
    np.testing.assert_array_equal(fa.rgb, a.rgb)
    np.testing.assert_allclose(fa.T_map_camera, a.T_map_camera, atol=1e-12)
    (fb,) = read_frames(path, camera="arm")
    np.testing.assert_array_equal(fb.rgb, b.rgb)
    np.testing.assert_array_equal(fb.depth, b.depth)
    with pytest.raises(SourceError, match=r"no camera 'leg'.*\(cameras: arm, head\)"):
        next(read_frames(path, camera="leg"))


def test_keyframes_bad_input(tmp_path: Path) -> None:
    pytest.importorskip("mcap_protobuf")
    pytest.importorskip("foxglove_schemas_protobuf")
    a = synthetic_frame(1, 2.0)
    no_calib = tmp_path / "no_calib.mcap"
    _write_raw(no_calib, _keyframe_messages(a, "head", calibration=False))
    with pytest.raises(SourceError, match=r"camera 'head': missing intrinsics: no "
                                          r"/camera/head/calibration topic"):
        next(read_frames(no_calib))
    late = tmp_path / "late_calib.mcap"
    b = synthetic_frame(2, 3.0)
    _write_raw(late, _keyframe_messages(a, "head", calibration=False)
               + _keyframe_messages(b, "head"))
    with pytest.raises(SourceError, match=r"camera 'head': frame 2.000000000: missing "
                                          r"intrinsics: no /camera/head/calibration"):
        next(read_frames(late))
    no_pose = tmp_path / "no_pose.mcap"
    _write_raw(no_pose, _keyframe_messages(a, "head", pose="none"))
    with pytest.raises(SourceError, match=r"missing pose: no map -> head_optical on /tf"):
        next(read_frames(no_pose))
    with pytest.raises(SourceError, match=r"/camera/head/pose at 2.000000000 is in frame 'map', "
                                          r"not the map frame 'odom'"):
        next(read_frames(late, map_frame="odom"))

    # Mismatched sizes are refused when writing, and the target is left as it was.
    out = tmp_path / "out.mcap"
    out.write_bytes(b"old")
    bad = dataclasses.replace(a, depth=a.depth[:, :-1])
    with pytest.raises(FrameError, match="frame f1: depth is 6x7 but rgb is 6x8"):
        write_keyframes(out, [synthetic_frame(0, 1.0), bad])
    assert out.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        ["no_calib.mcap", "late_calib.mcap", "no_pose.mcap", "out.mcap"])
    with pytest.raises(ValueError, match="camera must be a non-empty name"):
        write_keyframes(out, [a], camera="a/b")


def test_keyframes_into_an_open_writer(tmp_path: Path) -> None:
    """write_keyframes adds to a Writer it is given, beside the caller's own topics."""
    writer_mod = pytest.importorskip("mcap_protobuf.writer")
    from foxglove_schemas_protobuf.Log_pb2 import Log

    path = tmp_path / "mixed.mcap"
    with path.open("wb") as f:
        w = writer_mod.Writer(f)
        w.write_message("/log", Log(message="hello"), log_time=0, publish_time=0)
        write_keyframes(w, [synthetic_frame(0, 1.0)], camera="head")
        w.finish()
    (f0,) = read_frames(path)
    assert f0.timestamp == 1.0


def test_mcap_without_frames(tmp_path: Path) -> None:
    pytest.importorskip("mcap_protobuf")
    from foxglove_schemas_protobuf.Log_pb2 import Log

    path = tmp_path / "log.mcap"
    _write_raw(path, [("/log", Log(message="hi"), 0)])
    with pytest.raises(SourceError, match=r"no RGB-D frames: .*the file has topics /log "
                                          r"\(foxglove.Log\)"):
        read_frames(path)
    notmcap = tmp_path / "x.mcap"
    notmcap.write_bytes(b"garbage")
    with pytest.raises(SourceError, match="cannot read as MCAP"):
        read_frames(notmcap)
    with pytest.raises(SourceError, match="not an RGB-D folder"):
        read_frames(tmp_path)
    with pytest.raises(ValueError, match="stride"):
        read_frames(path, stride=0)
    with pytest.raises(ValueError, match="T_map_world must be a 4x4 rigid transform"):
        read_frames(path, T_map_world=np.diag([1.0, 1.0, -1.0, 1.0]))
