"""RGB-D frames from folders of images: the Redwood / Open3D layout, the TUM RGB-D
layout, and one explicit colour + depth pair (:func:`frame_from_files`).

**Redwood / Open3D** (``read_redwood``): the dataset root or its ``RGBD/`` folder, with

- ``RGBD/color/*.jpg|*.png`` and ``RGBD/depth/*.png`` (16-bit, ``depth_scale`` 1000:
  millimetres), paired by ``RGBD/rgbd.match`` when present (one ``depth/<f> color/<f>``
  pair per line, in either order), else by sorted file name;
- ``RGBD/trajectory.log``: the Redwood ``.log`` format, per frame a line ``i j n`` and
  the four rows of the 4x4 camera-to-world pose. Poses are taken in block order (the
  k-th block is the k-th frame, as Open3D reads them); the number of blocks must equal
  the number of frames. The pose is ``T_world_camera`` of the standard pinhole optical
  frame (z forward, x right, y down); this was checked on the Redwood living-room data
  (two frames back-projected with it agree to millimetres, where the inverse pose or
  an OpenGL-style camera disagree by centimetres; ``test_perception_sources.py``).
  Redwood records no time: frame ``k`` has ``timestamp = k / 30`` (30 Hz captures) and
  ``frame_id`` the colour file's stem (``00003``);
- intrinsics from ``intrinsics=`` or ``camera_primesense.json`` (Open3D
  ``PinholeCameraIntrinsic`` JSON) in the dataset root or ``RGBD/``.

The Redwood living-room world frame (Augmented ICL-NUIM) has y up, not the z up the map
frame has: pass ``T_map_world=Y_UP_TO_Z_UP`` to :func:`read_frames` for a z-up map.

**TUM RGB-D** (``read_tum``): ``rgb.txt`` and ``depth.txt`` (``timestamp path`` lines,
``#`` comments), ``groundtruth.txt`` (``timestamp tx ty tz qx qy qz qw``, the colour
camera's optical frame in the world). Colour and depth are associated as TUM's
``associate.py`` does (closest pairs first, at most ``sync_tolerance`` = 0.02 s apart);
the pose at the colour stamp is interpolated from the ground truth (a sample must lie
within ``sync_tolerance``). Depth factor 5000 (``depth_scale``); intrinsics from
``intrinsics=``, else TUM's default camera fx = fy = 525, cx = 319.5, cy = 239.5 (the
calibrated ``freiburg1/2/3`` cameras differ by up to 10 px: pass their values for
accuracy). ``frame_id`` is the colour stamp as written in ``rgb.txt``.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from limp_py.perception.frame import Frame, SourceError
from limp_py.perception.sources._common import (
    Intrinsics,
    MissingDataError,
    OnMissing,
    PoseTrack,
    associate,
    check_pair,
    check_depth_scale,
    check_selection,
    check_size,
    frames,
    load_intrinsics,
    ns_to_seconds,
    read_color_file,
    read_depth_file,
    seconds_to_ns,
)

if TYPE_CHECKING:
    import numpy.typing as npt

__all__ = [
    "REDWOOD_DEPTH_SCALE",
    "TUM_DEFAULT_K",
    "TUM_DEPTH_SCALE",
    "Y_UP_TO_Z_UP",
    "frame_from_files",
    "is_redwood",
    "is_tum",
    "read_redwood",
    "read_redwood_trajectory",
    "read_tum",
]

#: Redwood / Open3D depth PNGs: millimetres.
REDWOOD_DEPTH_SCALE = 1000.0
#: TUM RGB-D depth PNGs: 5000 units per metre.
TUM_DEPTH_SCALE = 5000.0
#: TUM's default camera (used when no ``intrinsics`` are given).
TUM_DEFAULT_K = np.array([[525.0, 0.0, 319.5], [0.0, 525.0, 239.5], [0.0, 0.0, 1.0]])
#: ``T_map_world`` for a world frame with y up (Redwood / ICL-NUIM): map ``(x, y, z)`` =
#: world ``(x, -z, y)``, so world +y becomes map +z.
Y_UP_TO_Z_UP = np.array(
    [[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
)
REDWOOD_FPS = 30.0
_IMAGE_SUFFIXES = (".jpg", ".jpeg", ".png")
_INTRINSICS_NAME = "camera_primesense.json"


def frame_from_files(
    color: str | Path,
    depth: str | Path,
    K: Intrinsics,
    pose: npt.ArrayLike | None = None,
    *,
    depth_scale: float,
    timestamp: float = 0.0,
    frame_id: str | None = None,
) -> Frame:
    """One validated frame from a colour image file and a 16-bit depth image file
    (``depth_scale`` units per metre: 1000 for millimetres, 5000 for TUM).

    ``K`` is a 3x3 matrix or an Open3D intrinsics JSON; ``pose`` is ``T_map_camera``
    (identity when ``None``); ``frame_id`` defaults to the colour file's stem.
    Raises :class:`SourceError` for an unreadable file and :class:`FrameError` for
    images of different sizes.
    """
    check_depth_scale(depth_scale)
    color, depth = Path(color), Path(depth)
    k, k_size = load_intrinsics(K)
    name = frame_id if frame_id is not None else color.stem
    rgb = read_color_file(color)
    check_size(k_size, rgb, name, "the intrinsics")
    depth_m = read_depth_file(depth, depth_scale)
    check_pair(rgb, depth_m, name, f"colour {color}", f"depth {depth}")
    t = np.eye(4) if pose is None else np.asarray(pose, dtype=np.float64)
    return Frame(rgb=rgb, depth=depth_m, K=k, T_map_camera=t, timestamp=timestamp,
                 frame_id=name).validate()


# ---------------------------------------------------------------- Redwood


def _redwood_dir(path: Path) -> Path:
    return path / "RGBD" if (path / "RGBD").is_dir() else path


def is_redwood(path: Path) -> bool:
    """Whether ``path`` (or its ``RGBD/``) has ``color/`` and ``depth/`` folders."""
    d = _redwood_dir(path)
    return (d / "color").is_dir() and (d / "depth").is_dir()


def read_redwood_trajectory(path: str | Path) -> list[npt.NDArray[np.float64]]:
    """The 4x4 poses of a Redwood ``.log`` file, in block order. Raises
    :class:`SourceError` naming the file and line of a malformed block."""
    path = Path(path)
    try:
        lines = [ln for ln in path.read_text().splitlines() if ln.strip()]
    except (OSError, UnicodeDecodeError) as err:
        raise SourceError(f"{path}: cannot read the trajectory: {err}") from err
    if len(lines) % 5:
        raise SourceError(
            f"{path}: a Redwood trajectory has 5 lines per frame (\"i j n\", then 4 rows of "
            f"the pose); it has {len(lines)} non-empty lines"
        )
    poses = []
    for b in range(0, len(lines), 5):
        try:
            rows = [[float(x) for x in ln.split()] for ln in lines[b + 1: b + 5]]
            pose = np.array(rows, dtype=np.float64)
            ok = len(lines[b].split()) == 3 and pose.shape == (4, 4) and np.isfinite(pose).all()
        except ValueError:
            ok = False
        if not ok:
            raise SourceError(
                f"{path}: pose {b // 5} (lines {b + 1}-{b + 5}) is not \"i j n\" and a 4x4 "
                "matrix of numbers"
            )
        poses.append(pose)
    return poses


def _redwood_pairs(d: Path) -> list[tuple[Path, Path]]:
    """(colour, depth) files, from ``rgbd.match`` or by sorted name."""
    match = d / "rgbd.match"
    if match.is_file():
        pairs = []
        for n, line in enumerate(match.read_text().splitlines(), 1):
            parts = line.split()
            if not parts:
                continue
            depth = [p for p in parts if Path(p).parts[0] == "depth"]
            color = [p for p in parts if Path(p).parts[0] == "color"]
            if len(parts) != 2 or len(depth) != 1 or len(color) != 1:
                raise SourceError(
                    f"{match}: line {n} must be a depth/<file> and a color/<file> path, got "
                    f"{line!r}"
                )
            pairs.append((d / color[0], d / depth[0]))
        return pairs
    colors = sorted(p for p in (d / "color").iterdir() if p.suffix.lower() in _IMAGE_SUFFIXES)
    depths = sorted(p for p in (d / "depth").iterdir() if p.suffix.lower() == ".png")
    if len(colors) != len(depths):
        raise SourceError(
            f"{d}: {len(colors)} colour images in color/ but {len(depths)} depth images in "
            "depth/ (and no rgbd.match to pair them)"
        )
    return list(zip(colors, depths))


def read_redwood(
    path: str | Path,
    *,
    intrinsics: Intrinsics | None = None,
    depth_scale: float | None = None,
    max_frames: int | None = None,
    stride: int = 1,
    on_missing: OnMissing = "error",
) -> Iterator[Frame]:
    """The frames of a Redwood / Open3D folder (see the module doc), lazily. Every frame
    has a pose and intrinsics (or the folder is an error), so ``on_missing`` changes
    nothing."""
    check_selection(stride, max_frames, on_missing)
    check_depth_scale(depth_scale)
    d = _redwood_dir(Path(path))
    if not is_redwood(d):
        raise SourceError(f"{path}: not a Redwood folder (no RGBD/color and RGBD/depth)")
    if intrinsics is None:
        found = [p / _INTRINSICS_NAME for p in (d.parent, d) if (p / _INTRINSICS_NAME).is_file()]
        if not found:
            raise SourceError(
                f"{path}: missing intrinsics: no {_INTRINSICS_NAME} in {d.parent} or {d}; pass "
                "intrinsics= (an Open3D intrinsics JSON or a 3x3 K)"
            )
        intrinsics = found[0]
    k, k_size = load_intrinsics(intrinsics)
    scale = REDWOOD_DEPTH_SCALE if depth_scale is None else depth_scale
    pairs = _redwood_pairs(d)
    log = d / "trajectory.log"
    if not log.is_file():
        raise SourceError(f"{path}: missing poses: no {log.name} in {d}")
    poses = read_redwood_trajectory(log)
    if len(poses) != len(pairs):
        first = pairs[len(poses)][0].stem if len(poses) < len(pairs) else None
        raise SourceError(
            f"{log}: {len(poses)} poses for {len(pairs)} frames"
            + (f"; frame {first} (colour {pairs[len(poses)][0].name}) is the first without a pose"
               if first is not None else "; every frame needs exactly one pose")
        )
    items = list(enumerate(zip(pairs, poses)))

    def build(item: tuple[int, tuple[tuple[Path, Path], npt.NDArray[np.float64]]]) -> Frame:
        index, ((color, depth), pose) = item
        rgb = read_color_file(color)
        check_size(k_size, rgb, color.stem, "the intrinsics")
        depth_m = read_depth_file(depth, scale)
        check_pair(rgb, depth_m, color.stem, f"colour {color.name}", f"depth {depth.name}")
        return Frame(rgb=rgb, depth=depth_m, K=k, T_map_camera=pose,
                     timestamp=index / REDWOOD_FPS, frame_id=color.stem)

    yield from frames(items[::stride], build, source=str(d), max_frames=max_frames,
                      on_missing="error")


# ---------------------------------------------------------------- TUM


def is_tum(path: Path) -> bool:
    """Whether ``path`` has TUM's ``rgb.txt`` and ``depth.txt``."""
    return (path / "rgb.txt").is_file() and (path / "depth.txt").is_file()


def _tum_list(path: Path, columns: int) -> list[tuple[int, str, list[str]]]:
    """``(stamp_ns, stamp_text, rest)`` of each line of a TUM list file."""
    out = []
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as err:
        raise SourceError(f"{path}: cannot read: {err}") from err
    for n, line in enumerate(text.splitlines(), 1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        parts = re.split(r"[\s,]+", line)
        try:
            if len(parts) != columns:
                raise ValueError(f"expected {columns} columns, got {len(parts)}")
            out.append((seconds_to_ns(parts[0]), parts[0], parts[1:]))
        except ValueError as err:
            raise SourceError(f"{path}: line {n}: {err}: {line!r}") from err
    return out


def read_tum(
    path: str | Path,
    *,
    intrinsics: Intrinsics | None = None,
    depth_scale: float | None = None,
    max_frames: int | None = None,
    stride: int = 1,
    on_missing: OnMissing = "error",
    sync_tolerance: float = 0.02,
) -> Iterator[Frame]:
    """The frames of a TUM RGB-D folder (see the module doc), lazily."""
    check_selection(stride, max_frames, on_missing)
    check_depth_scale(depth_scale)
    root = Path(path)
    if not is_tum(root):
        raise SourceError(f"{path}: not a TUM folder (no rgb.txt and depth.txt)")
    k, k_size = load_intrinsics(TUM_DEFAULT_K if intrinsics is None else intrinsics)
    scale = TUM_DEPTH_SCALE if depth_scale is None else depth_scale
    tol = seconds_to_ns(repr(float(sync_tolerance)))
    rgb_list = _tum_list(root / "rgb.txt", 2)
    depth_list = _tum_list(root / "depth.txt", 2)
    gt_path = root / "groundtruth.txt"
    if not gt_path.is_file():
        raise SourceError(f"{path}: missing poses: no groundtruth.txt")
    track = PoseTrack()
    for stamp, _, values in _tum_list(gt_path, 8):
        try:
            nums = [float(v) for v in values]
        except ValueError as err:
            raise SourceError(f"{gt_path}: stamp {stamp}: {err}") from err
        track.add(stamp, nums[:3], nums[3:])
    pairs = associate([s for s, _, _ in rgb_list], [s for s, _, _ in depth_list], tol)
    if not pairs:
        raise SourceError(
            f"{path}: no colour and depth images within {sync_tolerance} s of each other "
            f"({len(rgb_list)} colour, {len(depth_list)} depth)"
        )

    def build(pair: tuple[int, int]) -> Frame:
        stamp, name, (file,) = rgb_list[pair[0]]
        pose = track.at(stamp, tol)
        if pose is None:
            raise MissingDataError(
                f"{root}: frame {name}: missing pose: no groundtruth.txt sample within "
                f"{sync_tolerance} s"
            )
        rgb = read_color_file(root / file)
        check_size(k_size, rgb, name, "the intrinsics")
        depth_file = depth_list[pair[1]][2][0]
        depth = read_depth_file(root / depth_file, scale)
        check_pair(rgb, depth, name, f"colour {file}", f"depth {depth_file}")
        return Frame(rgb=rgb, depth=depth, K=k, T_map_camera=pose, timestamp=ns_to_seconds(stamp),
                     frame_id=name)

    yield from frames(pairs[::stride], build, source=str(root), max_frames=max_frames,
                      on_missing=on_missing)
