"""Recorded RGB-D data as :class:`~limp_py.perception.frame.Frame`\\ s.

:func:`read_frames` looks at what ``path`` is and reads it lazily (nothing is read
until the first frame is asked for), each frame validated:

=================================================  ===================================
``path``                                           reader
=================================================  ===================================
folder with ``metadata.yaml`` (rosbag2)            :func:`read_rosbag`
``.mcap`` / ``.db3`` file with ROS 2 (CDR) topics  :func:`read_rosbag`
``.mcap`` file with ``/camera/<name>/image``        :func:`read_keyframes` (scene MCAP)
folder with ``rgb.txt`` and ``depth.txt``          :func:`read_tum`
folder with ``RGBD/color`` and ``RGBD/depth``      :func:`read_redwood`
=================================================  ===================================

One colour + depth file pair is :func:`frame_from_files`; :func:`write_keyframes`
writes frames into a scene MCAP. Each reader's module says what it reads and its
conventions (``folders``, ``rosbag``, ``keyframes``). Unreadable or inconsistent input
raises :class:`~limp_py.perception.frame.SourceError` naming the file, topic or field,
and images that do not fit together raise
:class:`~limp_py.perception.frame.FrameError` naming the frame; bad arguments raise
``ValueError``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from limp_py.perception.frame import Frame, SourceError
from limp_py.perception.sources._common import (
    Intrinsics,
    OnMissing,
    check_depth_scale,
    check_selection,
)
from limp_py.perception.sources.folders import (
    REDWOOD_DEPTH_SCALE,
    TUM_DEFAULT_K,
    TUM_DEPTH_SCALE,
    Y_UP_TO_Z_UP,
    frame_from_files,
    is_redwood,
    is_tum,
    read_redwood,
    read_redwood_trajectory,
    read_tum,
)
from limp_py.perception.sources.keyframes import (
    channels,
    keyframe_cameras,
    read_keyframes,
    write_keyframes,
)
from limp_py.perception.sources.rosbag import is_rosbag, read_rosbag

if TYPE_CHECKING:
    import numpy.typing as npt

__all__ = [
    "REDWOOD_DEPTH_SCALE",
    "TUM_DEFAULT_K",
    "TUM_DEPTH_SCALE",
    "Y_UP_TO_Z_UP",
    "Intrinsics",
    "OnMissing",
    "frame_from_files",
    "keyframe_cameras",
    "read_frames",
    "read_keyframes",
    "read_redwood",
    "read_redwood_trajectory",
    "read_rosbag",
    "read_tum",
    "write_keyframes",
]

# The options each reader takes beyond path, depth_scale, intrinsics, max_frames, stride.
_OPTIONS = {
    "redwood": {"on_missing"},
    "tum": {"on_missing", "sync_tolerance"},
    "rosbag": {"camera", "color_topic", "depth_topic", "info_topic", "map_frame", "on_missing",
               "sync_tolerance", "tf_tolerance"},
    "keyframes": {"camera", "map_frame", "on_missing", "sync_tolerance"},
}
_READERS = {"redwood": read_redwood, "tum": read_tum, "rosbag": read_rosbag,
            "keyframes": read_keyframes}
_NAMES = {"redwood": "a Redwood folder", "tum": "a TUM folder", "rosbag": "a ROS 2 bag",
          "keyframes": "a scene MCAP"}


def _kind(path: Path) -> str:
    if path.is_dir():
        if is_rosbag(path):
            return "rosbag"
        if is_tum(path):
            return "tum"
        if is_redwood(path):
            return "redwood"
        raise SourceError(
            f"{path}: not an RGB-D folder: expected a rosbag2 folder (metadata.yaml), a TUM "
            "folder (rgb.txt, depth.txt) or a Redwood folder (RGBD/color, RGBD/depth); for "
            "one colour + depth pair use frame_from_files"
        )
    if not path.exists():
        raise SourceError(f"{path}: no such file or folder")
    if path.suffix == ".db3":
        return "rosbag"
    if path.suffix != ".mcap":
        raise SourceError(f"{path}: not an RGB-D source: expected a folder, an .mcap or a .db3 "
                          "file; for one colour + depth pair use frame_from_files")
    chans = channels(path)
    if any(enc == "cdr" for _, enc in chans.values()):
        return "rosbag"
    if keyframe_cameras(path):
        return "keyframes"
    listing = ", ".join(f"{t} ({s or e})" for t, (s, e) in sorted(chans.items())) or "none"
    raise SourceError(f"{path}: no RGB-D frames: neither ROS 2 (CDR) topics nor scene MCAP "
                      f"keyframes (/camera/<name>/image); the file has topics {listing}")


def read_frames(
    path: str | Path,
    *,
    camera: str | None = None,
    depth_scale: float | None = None,
    intrinsics: Intrinsics | None = None,
    max_frames: int | None = None,
    stride: int = 1,
    on_missing: OnMissing = "error",
    T_map_world: npt.ArrayLike | None = None,
    color_topic: str | None = None,
    depth_topic: str | None = None,
    info_topic: str | None = None,
    map_frame: str | None = None,
    sync_tolerance: float | None = None,
    tf_tolerance: float | None = None,
) -> Iterator[Frame]:
    """The frames of a recording (a folder, a ROS 2 bag or a scene MCAP), lazily.

    - ``camera``: the keyframe camera of a scene MCAP; the topic namespace
      (``/<camera>/...``) of a ROS 2 bag. Folders hold one camera (no ``camera``).
    - ``depth_scale``: integer depth units per metre, instead of the format's (Redwood
      1000, TUM 5000, 16-bit ROS and keyframe depth 1000); float depth is metres.
    - ``intrinsics``: an Open3D intrinsics JSON or a 3x3 ``K``, instead of the recorded
      (or TUM's default) intrinsics.
    - ``stride``: every ``stride``-th frame; ``max_frames``: at most this many.
    - ``on_missing``: ``"error"`` (default) raises :class:`SourceError` for a frame
      without a pose or intrinsics; ``"skip"`` skips it with one warning (time-stamped
      sources: TUM, ROS 2 bags, keyframes).
    - ``T_map_world``: a 4x4 rigid transform applied to every pose, from the recording's
      world (or map) frame to yours; ``Y_UP_TO_Z_UP`` for the Redwood living room.
    - ROS 2 bags: ``color_topic``, ``depth_topic``, ``info_topic``, ``map_frame``,
      ``sync_tolerance`` (colour-depth pairing, s), ``tf_tolerance`` (s); keyframes:
      ``map_frame``, ``sync_tolerance``; TUM: ``sync_tolerance``. An option that does
      not apply to the source raises ``ValueError``.
    """
    check_selection(stride, max_frames, on_missing)
    check_depth_scale(depth_scale)
    world = None
    if T_map_world is not None:
        world = np.asarray(T_map_world, dtype=np.float64)
        r = world[:3, :3] if world.shape == (4, 4) else np.zeros((3, 3))
        if (world.shape != (4, 4) or not np.isfinite(world).all()
                or not np.allclose(world[3], [0, 0, 0, 1]) or not np.allclose(r @ r.T, np.eye(3))
                or np.linalg.det(r) < 0):
            raise ValueError("T_map_world must be a 4x4 rigid transform")
    path = Path(path)
    kind = _kind(path)
    given: dict[str, Any] = {
        "camera": camera, "color_topic": color_topic, "depth_topic": depth_topic,
        "info_topic": info_topic, "map_frame": map_frame, "sync_tolerance": sync_tolerance,
        "tf_tolerance": tf_tolerance,
    }
    if on_missing != "error":
        given["on_missing"] = on_missing
    options = {k: v for k, v in given.items() if v is not None}
    unused = sorted(set(options) - _OPTIONS[kind])
    if unused:
        raise ValueError(f"{', '.join(unused)} does not apply to {_NAMES[kind]} ({path})")
    reader: Any = _READERS[kind]
    frames: Iterator[Frame] = reader(path, depth_scale=depth_scale, intrinsics=intrinsics,
                                     max_frames=max_frames, stride=stride, **options)
    if world is None:
        return frames
    return _moved(frames, world)


def _moved(frames: Iterator[Frame], world: npt.NDArray[np.float64]) -> Iterator[Frame]:
    for frame in frames:
        yield dataclasses.replace(frame, T_map_camera=world @ frame.T_map_camera).validate()
