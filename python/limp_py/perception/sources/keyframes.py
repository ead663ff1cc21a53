"""RGB-D keyframes in a scene MCAP (docs/scene-mcap.md, "RGB-D keyframes"): read them
as frames (:func:`read_keyframes`) and write frames as keyframes (:func:`write_keyframes`).

Per camera ``<name>``, topics with Foxglove protobuf schemas:

- ``/camera/<name>/image``: ``foxglove.RawImage`` (``rgb8``, ``bgr8``, ``rgba8``,
  ``bgra8``) or ``foxglove.CompressedImage`` (JPEG, PNG);
- ``/camera/<name>/depth``: ``foxglove.RawImage`` ``16UC1`` (``depth_scale`` units per
  metre, default 1000: millimetres) or ``32FC1`` (metres);
- ``/camera/<name>/calibration``: ``foxglove.CameraCalibration``, its ``K`` (row-major);
  the latest one stamped at or before the image (plus ``sync_tolerance``) applies;
- ``/camera/<name>/pose``: ``foxglove.PoseInFrame`` in the map frame, the pose of the
  optical frame (z forward, x right, y down); without this topic, ``/tf``
  ``foxglove.FrameTransform`` messages from the map frame to ``<name>_optical``.

Times are the messages' ``timestamp`` fields. Image and depth are paired by timestamp
(closest pairs first, at most ``sync_tolerance`` = 0.02 s apart); the pose at the image
time is a pose message within ``sync_tolerance`` (interpolated between the two around
it). The map frame is ``map_frame``, else the ``frame`` of the file's ``limp.scene``
metadata, else ``map``; a pose in another frame is an error. A frame's ``frame_id`` is
its timestamp, ``<sec>.<nanosec>``.
"""

from __future__ import annotations

import os
import re
import struct
import tempfile
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from limp_py.perception.frame import Frame, FrameError, SourceError
from limp_py.perception.geometry import matrix_to_quaternion
from limp_py.perception.sources._common import (
    Intrinsics,
    MissingDataError,
    OnMissing,
    PoseTrack,
    associate,
    check_depth_scale,
    check_selection,
    compressed_color,
    frames,
    load_intrinsics,
    ns_text,
    ns_to_seconds,
    paired,
    raw_color,
    raw_depth,
    seconds_to_ns,
)

if TYPE_CHECKING:
    import numpy.typing as npt
    from mcap_protobuf.writer import Writer

__all__ = ["keyframe_cameras", "read_keyframes", "write_keyframes"]

_IMAGE = re.compile(r"^/camera/([^/]+)/image$")
MM_PER_M = 1000.0


def _mcap() -> tuple[Any, Any]:
    try:
        from mcap.reader import make_reader
        from mcap_protobuf.decoder import DecoderFactory
    except ImportError as err:
        raise SourceError("reading scene MCAP keyframes needs the mcap and "
                          "mcap-protobuf-support packages") from err
    return make_reader, DecoderFactory


def channels(path: Path) -> dict[str, tuple[str, str]]:
    """``topic -> (schema name, message encoding)`` of an MCAP file (from its summary, or
    by reading it when it has none); :class:`SourceError` when it is not an MCAP."""
    from mcap.exceptions import McapError
    from mcap.records import Channel, Schema
    from mcap.stream_reader import StreamReader

    make_reader, _ = _mcap()
    try:
        with path.open("rb") as f:
            summary = make_reader(f).get_summary()
            if summary is not None:
                return {
                    ch.topic: (summary.schemas[ch.schema_id].name if ch.schema_id else "",
                               ch.message_encoding)
                    for ch in summary.channels.values()
                }
            f.seek(0)
            schemas: dict[int, str] = {}
            out: dict[str, tuple[str, str]] = {}
            for record in StreamReader(f, skip_magic=False).records:
                if isinstance(record, Schema):
                    schemas[record.id] = record.name
                elif isinstance(record, Channel):
                    out[record.topic] = (schemas.get(record.schema_id, ""),
                                         record.message_encoding)
            return out
    except (OSError, McapError, ValueError, KeyError, struct.error, EOFError) as err:
        raise SourceError(f"{path}: cannot read as MCAP: {err}") from err


def keyframe_cameras(path: str | Path) -> list[str]:
    """The camera names with a ``/camera/<name>/image`` topic in an MCAP file."""
    return sorted(m.group(1) for t in channels(Path(path)) if (m := _IMAGE.match(t)))


def _stamp(msg: Any) -> int:
    return int(msg.timestamp.seconds) * 1_000_000_000 + int(msg.timestamp.nanos)


def _listing(chans: dict[str, tuple[str, str]]) -> str:
    return ", ".join(f"{t} ({s or e})" for t, (s, e) in sorted(chans.items())) or "none"


def read_keyframes(
    path: str | Path,
    *,
    camera: str | None = None,
    map_frame: str | None = None,
    intrinsics: Intrinsics | None = None,
    depth_scale: float | None = None,
    max_frames: int | None = None,
    stride: int = 1,
    on_missing: OnMissing = "error",
    sync_tolerance: float = 0.02,
) -> Iterator[Frame]:
    """The keyframes of one camera in an MCAP file (see the module doc), lazily."""
    check_selection(stride, max_frames, on_missing)
    check_depth_scale(depth_scale)
    path = Path(path)
    make_reader, decoder_factory = _mcap()
    from google.protobuf.message import DecodeError
    from mcap.exceptions import McapError

    sync = seconds_to_ns(repr(float(sync_tolerance)))
    scale = MM_PER_M if depth_scale is None else depth_scale
    k_override = load_intrinsics(intrinsics)[0] if intrinsics is not None else None

    chans = channels(path)
    cams = sorted(m.group(1) for t in chans if (m := _IMAGE.match(t)))
    if camera is None:
        if len(cams) != 1:
            raise SourceError(
                f"{path}: " + (f"{len(cams)} cameras ({', '.join(cams)}); name one with camera="
                               if cams else "no RGB-D keyframes (no /camera/<name>/image topic)")
                + f"; the file has topics {_listing(chans)}"
            )
        camera = cams[0]
    elif camera not in cams:
        raise SourceError(f"{path}: no camera {camera!r}: no /camera/{camera}/image topic "
                          f"(cameras: {', '.join(cams) or 'none'})")
    base = f"/camera/{camera}"
    image_t, depth_t, calib_t, pose_t = (f"{base}/{s}" for s in
                                         ("image", "depth", "calibration", "pose"))
    expected = {image_t: ("foxglove.RawImage", "foxglove.CompressedImage"),
                depth_t: ("foxglove.RawImage",), calib_t: ("foxglove.CameraCalibration",),
                pose_t: ("foxglove.PoseInFrame",), "/tf": ("foxglove.FrameTransform",)}
    for topic, schemas in expected.items():
        if topic in chans and chans[topic][0] not in schemas:
            raise SourceError(f"{path}: topic {topic} has schema {chans[topic][0]!r}, not "
                              f"{' or '.join(schemas)}")
    if depth_t not in chans:
        raise SourceError(f"{path}: camera {camera!r} has no depth topic {depth_t}")
    if k_override is None and calib_t not in chans:
        raise SourceError(f"{path}: camera {camera!r}: missing intrinsics: no {calib_t} topic "
                          "(or pass intrinsics=)")
    use_tf = pose_t not in chans
    optical = f"{camera}_optical"

    # Pass 1: stamps, calibrations, poses.
    image_stamps: list[int] = []
    depth_stamps: list[int] = []
    calibs: list[tuple[int, npt.NDArray[np.float64], int, int]] = []
    track = PoseTrack()
    wanted = [image_t, depth_t, calib_t, "/tf" if use_tf else pose_t]
    try:
        with path.open("rb") as f:
            reader = make_reader(f, decoder_factories=[decoder_factory()])
            if map_frame is None:
                meta = {m.name: m.metadata for m in reader.iter_metadata()}
                map_frame = meta.get("limp.scene", {}).get("frame", "map")
            for _, channel, _, msg in reader.iter_decoded_messages(topics=wanted):
                topic = channel.topic
                if topic == image_t:
                    image_stamps.append(_stamp(msg))
                elif topic == depth_t:
                    depth_stamps.append(_stamp(msg))
                elif topic == calib_t:
                    calibs.append((_stamp(msg), np.asarray(msg.K, np.float64), int(msg.width),
                                   int(msg.height)))
                elif topic == pose_t:
                    if msg.frame_id != map_frame:
                        raise SourceError(
                            f"{path}: {pose_t} at {ns_text(_stamp(msg))} is in frame "
                            f"{msg.frame_id!r}, not the map frame {map_frame!r}")
                    p, q = msg.pose.position, msg.pose.orientation
                    track.add(_stamp(msg), (p.x, p.y, p.z), (q.x, q.y, q.z, q.w))
                elif msg.parent_frame_id == map_frame and msg.child_frame_id == optical:
                    t, q = msg.translation, msg.rotation
                    track.add(_stamp(msg), (t.x, t.y, t.z), (q.x, q.y, q.z, q.w))
    except (OSError, McapError, DecodeError, ValueError, struct.error, EOFError) as err:
        raise SourceError(f"{path}: cannot read the keyframes: {err}") from err

    calibs.sort(key=lambda c: c[0])
    calib_stamps = [c[0] for c in calibs]
    pairs = associate(image_stamps, depth_stamps, sync)
    pairs.sort(key=lambda p: image_stamps[p[0]])
    pose_source = f"{map_frame} -> {optical} on /tf" if use_tf else pose_t
    color_is_raw = chans[image_t][0] == "foxglove.RawImage"

    def build(item: tuple[tuple[int, int], Any, Any]) -> Frame:
        (ii, _), image, depth = item
        stamp = image_stamps[ii]
        name = ns_text(stamp)
        where = f"{path}: camera {camera!r}: frame {name}"
        pose = track.at(stamp, sync)
        if pose is None:
            raise MissingDataError(f"{where}: missing pose: no {pose_source} within "
                                   f"{sync_tolerance} s")
        if k_override is not None:
            k = k_override
        else:
            n = int(np.searchsorted(calib_stamps, stamp + sync, side="right"))
            if n == 0:
                raise MissingDataError(f"{where}: missing intrinsics: no {calib_t} at or before "
                                       "it")
            _, kv, w, h = calibs[n - 1]
            if kv.size != 9:
                raise FrameError(f"frame {name}: {calib_t} has {kv.size} K values, not 9")
            if (w, h) != (depth.width, depth.height):
                raise FrameError(f"frame {name}: {calib_t} is for {w}x{h} images but the depth "
                                 f"image is {depth.width}x{depth.height}")
            k = kv.reshape(3, 3)
        what = f"frame {name}: {image_t}"
        rgb = (raw_color(image.encoding, image.data, image.width, image.height, image.step,
                         False, what) if color_is_raw else compressed_color(image.data, what))
        dep = raw_depth(depth.encoding, depth.data, depth.width, depth.height, depth.step, False,
                        scale, f"frame {name}: {depth_t}")
        if dep.shape != rgb.shape[:2]:
            raise FrameError(
                f"frame {name}: {depth_t} is {dep.shape[1]}x{dep.shape[0]} but {image_t} is "
                f"{rgb.shape[1]}x{rgb.shape[0]} (width x height)")
        return Frame(rgb=rgb, depth=dep, K=k, T_map_camera=pose,
                     timestamp=ns_to_seconds(stamp), frame_id=name)

    def stream() -> Iterator[tuple[str, Any]]:
        try:
            with path.open("rb") as f:
                reader = make_reader(f, decoder_factories=[decoder_factory()])
                for _, channel, _, msg in reader.iter_decoded_messages(topics=[image_t, depth_t]):
                    yield ("image" if channel.topic == image_t else "depth"), msg
        except (OSError, McapError, DecodeError, ValueError, struct.error, EOFError) as err:
            raise SourceError(f"{path}: cannot read the keyframes: {err}") from err

    images = paired(stream(), pairs[::stride], "image", "depth")
    try:
        yield from frames(images, build, source=str(path), max_frames=max_frames,
                          on_missing=on_missing)
    finally:
        images.close()


# ---------------------------------------------------------------- writing


def write_keyframes(
    path_or_writer: str | os.PathLike[str] | Writer,
    frames: Iterable[Frame],
    camera: str = "head",
    *,
    map_frame: str = "map",
    depth_encoding: Literal["32FC1", "16UC1"] = "32FC1",
) -> int:
    """Writes ``frames`` (each validated) as the keyframes of camera ``camera``; returns
    how many. Every keyframe gets the four topics of the module doc at its timestamp
    (also the log time): ``rgb8`` image, depth (``32FC1`` metres, exact; or ``16UC1``
    millimetres, rounded, no reading as 0), calibration (``plumb_bob`` with zero
    distortion, ``P = [K | 0]``) and pose (``frame_id`` ``map_frame``).

    ``path_or_writer`` is a file path, written atomically (a temporary file beside it,
    renamed when complete), or an open ``mcap_protobuf.writer.Writer`` to add the
    keyframes to (not finished here). Frame ids are not stored: frames read back are
    named by their timestamps.
    """
    if not camera or "/" in camera:
        raise ValueError(f"camera must be a non-empty name without '/', got {camera!r}")
    if depth_encoding not in ("32FC1", "16UC1"):
        raise ValueError(f"depth_encoding must be '32FC1' or '16UC1', got {depth_encoding!r}")
    try:
        from mcap_protobuf.writer import Writer as ProtobufWriter
    except ImportError as err:
        raise SourceError("writing keyframes needs the mcap-protobuf-support and "
                          "foxglove-schemas-protobuf packages") from err
    if isinstance(path_or_writer, ProtobufWriter):
        return _write(path_or_writer, frames, camera, map_frame, depth_encoding)
    target = Path(path_or_writer)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            writer: Any = ProtobufWriter(f)
            count = _write(writer, frames, camera, map_frame, depth_encoding)
            writer.finish()
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return count


def _write(writer: Writer, frames: Iterable[Frame], camera: str, map_frame: str,
           depth_encoding: str) -> int:
    try:
        from foxglove_schemas_protobuf.CameraCalibration_pb2 import CameraCalibration
        from foxglove_schemas_protobuf.Pose_pb2 import Pose
        from foxglove_schemas_protobuf.PoseInFrame_pb2 import PoseInFrame
        from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
        from foxglove_schemas_protobuf.RawImage_pb2 import RawImage
        from foxglove_schemas_protobuf.Vector3_pb2 import Vector3
        from google.protobuf.timestamp_pb2 import Timestamp
    except ImportError as err:
        raise SourceError("writing keyframes needs the foxglove-schemas-protobuf package") from err

    optical = f"{camera}_optical"
    base = f"/camera/{camera}"
    count = 0
    for frame in frames:
        f = frame.validate()
        ns = seconds_to_ns(repr(f.timestamp))
        if ns < 0:
            raise FrameError(f"frame {f.frame_id}: timestamp {f.timestamp} is negative; MCAP "
                             "times are unsigned")
        stamp = Timestamp(seconds=ns // 1_000_000_000, nanos=ns % 1_000_000_000)
        w, h = f.size
        if depth_encoding == "32FC1":
            depth_bytes, bpp = f.depth.astype("<f4").tobytes(), 4
        else:
            mm = np.nan_to_num(f.depth, nan=0.0) * MM_PER_M
            if mm.max(initial=0) > 65535:
                raise FrameError(f"frame {f.frame_id}: depth beyond 65.535 m does not fit "
                                 "16UC1 millimetres; use depth_encoding='32FC1'")
            depth_bytes, bpp = np.rint(mm).astype("<u2").tobytes(), 2
        k = f.K
        p = [k[0, 0], 0.0, k[0, 2], 0.0, 0.0, k[1, 1], k[1, 2], 0.0, 0.0, 0.0, 1.0, 0.0]
        q = matrix_to_quaternion(f.T_map_camera[:3, :3])
        t = f.T_map_camera[:3, 3]
        messages = [
            (f"{base}/image", RawImage(timestamp=stamp, frame_id=optical, width=w, height=h,
                                       encoding="rgb8", step=3 * w, data=f.rgb.tobytes())),
            (f"{base}/depth", RawImage(timestamp=stamp, frame_id=optical, width=w, height=h,
                                       encoding=depth_encoding, step=bpp * w, data=depth_bytes)),
            (f"{base}/calibration", CameraCalibration(
                timestamp=stamp, frame_id=optical, width=w, height=h,
                distortion_model="plumb_bob", D=[0.0] * 5, K=k.reshape(-1).tolist(),
                R=np.eye(3).reshape(-1).tolist(), P=p)),
            (f"{base}/pose", PoseInFrame(
                timestamp=stamp, frame_id=map_frame,
                pose=Pose(position=Vector3(x=t[0], y=t[1], z=t[2]),
                          orientation=Quaternion(x=q[0], y=q[1], z=q[2], w=q[3])))),
        ]
        for topic, message in messages:
            writer.write_message(topic, message, log_time=ns, publish_time=ns)
        count += 1
    return count
