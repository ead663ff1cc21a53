"""RGB-D frames from a ROS 2 bag: a rosbag2 directory (``metadata.yaml`` + ``.mcap`` or
``.db3``) or a bare ``.mcap`` file written by rosbag2, read with ``rosbags``.

What is read:

- **Colour**: ``sensor_msgs/msg/Image`` (``rgb8``, ``bgr8``, ``rgba8``, ``bgra8``) or
  ``sensor_msgs/msg/CompressedImage`` (JPEG or PNG, decoded with Pillow).
- **Depth**: ``sensor_msgs/msg/Image``, ``16UC1`` (``depth_scale`` units per metre,
  default 1000: millimetres, REP 118; also ``mono16`` on a named ``depth_topic``, since
  16-bit infrared images are ``mono16`` too) or ``32FC1`` (metres; ``±inf``, REP 118's
  "out of range", becomes ``NaN``). The depth must be registered to the colour image
  (same size and ``header.frame_id``, e.g. RealSense ``aligned_depth_to_color``).
- **Intrinsics**: ``sensor_msgs/msg/CameraInfo``, its ``k`` (row-major 3x3); the latest
  message stamped at or before the depth stamp (plus ``sync_tolerance``). Distortion
  ``d`` is ignored: read rectified images. ``intrinsics=`` replaces CameraInfo.
- **Pose**: ``tf2_msgs/msg/TFMessage`` on ``/tf`` and ``/tf_static``. ``T_map_camera`` is
  the tf tree composed from the map frame to the depth image's ``header.frame_id`` at
  the depth stamp: static transforms always apply; each dynamic transform is
  interpolated between its two samples around the stamp (linear translation, slerp
  rotation) and needs a sample within ``tf_tolerance`` (0.1 s) of the stamp, with no
  extrapolation beyond that. ``map_frame=None`` means ``map``, or ``odom`` when the tf
  tree has no ``map`` frame; a named ``map_frame`` must be in the tree.

Colour and depth are paired by ``header.stamp``, closest pairs first, at most
``sync_tolerance`` (0.02 s) apart; a frame has the depth stamp as ``timestamp`` and
``frame_id`` ``<sec>.<nanosec>`` (9 digits). Topics are chosen automatically when the
bag (or the ``camera`` namespace, topics under ``/<camera>/``) has exactly one colour,
one depth and one CameraInfo topic (with several CameraInfo topics, the one beside the
depth topic, ``<namespace>/camera_info``); otherwise name them. A frame without a pose
or intrinsics raises :class:`SourceError` naming its stamp and what is missing (or is
skipped, ``on_missing="skip"``).

The bag is read twice: once for stamps, CameraInfo and tf, once for the images of the
frames as they are yielded.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from limp_py.perception.frame import Frame, FrameError, SourceError
from limp_py.perception.sources._common import (
    COLOR_ENCODINGS,
    Intrinsics,
    MissingDataError,
    OnMissing,
    TfTree,
    associate,
    check_depth_scale,
    check_selection,
    frames,
    compressed_color,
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
    from rosbags.interfaces import Connection
    from rosbags.rosbag2 import Reader
    from rosbags.typesys.store import Typestore

__all__ = ["is_rosbag", "read_rosbag"]

IMAGE = "sensor_msgs/msg/Image"
COMPRESSED = "sensor_msgs/msg/CompressedImage"
INFO = "sensor_msgs/msg/CameraInfo"
TF = "tf2_msgs/msg/TFMessage"
TF_TOPICS = ("/tf", "/tf_static")
# Depth topics chosen automatically (a mono16 topic may be infrared: name it to use it).
AUTO_DEPTH_ENCODINGS = ("16UC1", "32FC1")
MM_PER_M = 1000.0


def is_rosbag(path: Path) -> bool:
    """Whether ``path`` is a rosbag2 directory (has ``metadata.yaml``)."""
    return path.is_dir() and (path / "metadata.yaml").is_file()


def _rosbags() -> Any:
    try:
        import rosbags.rosbag2 as rosbag2
    except ImportError as err:
        raise SourceError(
            "reading ROS 2 bags needs the rosbags package (pip install 'rosbags>=0.10')"
        ) from err
    return rosbag2


def _open(path: Path) -> Reader:
    rosbag2 = _rosbags()
    try:
        reader: Reader = rosbag2.Reader(path)
        reader.open()
    except (rosbag2.ReaderError, OSError, ValueError, KeyError) as err:
        raise SourceError(f"{path}: cannot read as a ROS 2 bag: {err}") from err
    return reader


def _typestore(path: Path, conns: Iterable[Connection]) -> Typestore:
    """Types of ``conns`` from the definitions stored in the bag (ROS 2 Humble's when
    the bag has none)."""
    from rosbags.interfaces import MessageDefinitionFormat as Fmt
    from rosbags.typesys import (
        Stores,
        TypesysError,
        get_types_from_idl,
        get_types_from_msg,
        get_typestore,
    )

    conns = list(conns)
    if any(c.msgdef.format == Fmt.NONE for c in conns):
        return get_typestore(Stores.ROS2_HUMBLE)
    typs: dict[str, Any] = {}
    sep = "=" * 80 + "\n"
    for c in conns:
        data = c.msgdef.data
        try:
            if c.msgdef.format == Fmt.MSG:
                typs.update(get_types_from_msg(data, c.msgtype))
            elif data.startswith(f"{sep}IDL: "):
                for part in data.split(sep)[1:]:
                    typs.update(get_types_from_idl(part.split("\n", 1)[1]))
            else:
                typs.update(get_types_from_idl(data))
        except TypesysError as err:
            raise SourceError(f"{path}: topic {c.topic}: cannot parse the {c.msgtype} "
                              f"definition stored in the bag: {err}") from err
    store = get_typestore(Stores.EMPTY)
    store.register(typs)
    return store


def _decode(store: Typestore, raw: bytes | memoryview, msgtype: str, where: str) -> Any:
    """A CDR message; :class:`SourceError` naming ``where`` when it does not parse."""
    from rosbags.serde import SerdeError

    try:
        return store.deserialize_cdr(raw, msgtype)
    except SerdeError as err:
        raise SourceError(f"{where}: cannot decode the {msgtype} message: {err}") from err


def _stamp(msg: Any) -> int:
    return int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)


@dataclass
class _Topics:
    color: str
    depth: str
    info: str | None


def _listing(topics: dict[str, tuple[str, str]]) -> str:
    return ", ".join(
        f"{t} ({typ}{', ' + enc if enc else ''})" for t, (typ, enc) in sorted(topics.items())
    ) or "none"


def _kind(msgtype: str, encoding: str) -> str:
    if msgtype == COMPRESSED:
        return "depth?" if "compresseddepth" in encoding.lower() else "color"
    if msgtype == IMAGE:
        if encoding in COLOR_ENCODINGS:
            return "color"
        if encoding in AUTO_DEPTH_ENCODINGS:
            return "depth"
    return "other"


def _select(path: Path, reader: Reader, store: Typestore, *, color: str | None,
            depth: str | None, info: str | None, camera: str | None,
            need_info: bool) -> _Topics:
    """The topics to read; :class:`SourceError` listing the bag's topics otherwise."""
    by_topic: dict[str, list[Connection]] = {}
    for c in reader.connections:
        by_topic.setdefault(c.topic, []).append(c)
    topics: dict[str, tuple[str, str]] = {}
    for topic, conns in by_topic.items():
        msgtype = conns[0].msgtype
        encoding = ""
        if msgtype in (IMAGE, COMPRESSED):
            gen = reader.messages(connections=conns)
            try:
                first = next(gen, None)
            finally:
                gen.close()
            if first is not None:
                msg: Any = _decode(store, first[2], msgtype, f"{path}: {topic}")
                encoding = msg.encoding if msgtype == IMAGE else msg.format
        topics[topic] = (msgtype, encoding)
    found = f"the bag has topics {_listing(topics)}"

    def named(topic: str, role: str, types: tuple[str, ...]) -> str:
        if topic not in topics:
            raise SourceError(f"{path}: {role} topic {topic} is not in the bag; {found}")
        if topics[topic][0] not in types:
            raise SourceError(f"{path}: {role} topic {topic} is {topics[topic][0]}, not "
                              f"{' or '.join(types)}")
        return topic

    prefix = f"/{camera.strip('/')}/" if camera else "/"
    scope = f" under {prefix}" if camera else ""

    def auto(role: str, kind: str, hint: str) -> str:
        cands = [t for t, (typ, enc) in topics.items()
                 if t.startswith(prefix) and _kind(typ, enc) == kind]
        if len(cands) != 1:
            what = f"no {role} topic{scope}" if not cands else (
                f"{len(cands)} {role} topics{scope} ({', '.join(sorted(cands))}); name one "
                f"with {role}_topic=")
            raise SourceError(f"{path}: {what} ({hint}); {found}")
        return cands[0]

    color_t = named(color, "color", (IMAGE, COMPRESSED)) if color else auto(
        "color", "color", f"{IMAGE} {'/'.join(COLOR_ENCODINGS)} or {COMPRESSED}")
    depth_t = named(depth, "depth", (IMAGE,)) if depth else auto(
        "depth", "depth", f"{IMAGE} {'/'.join(AUTO_DEPTH_ENCODINGS)}")
    if color_t == depth_t:
        raise SourceError(f"{path}: color and depth topic are both {color_t}")
    i = None
    if info:
        i = named(info, "info", (INFO,))
    elif need_info:
        cands = [t for t, (typ, _) in topics.items() if typ == INFO and t.startswith(prefix)]
        beside = depth_t.rsplit("/", 1)[0] + "/camera_info"
        if len(cands) == 1:
            i = cands[0]
        elif beside in cands:
            i = beside
        else:
            what = (f"missing intrinsics: no {INFO} topic{scope}" if not cands else
                    f"{len(cands)} {INFO} topics{scope} and none is {beside}; name one with "
                    "info_topic=")
            raise SourceError(f"{path}: {what} (or pass intrinsics=); {found}")
    return _Topics(color_t, depth_t, i)


@dataclass
class _Stamps:
    stamps: list[int]
    frame_ids: list[str]


def read_rosbag(
    path: str | Path,
    *,
    color_topic: str | None = None,
    depth_topic: str | None = None,
    info_topic: str | None = None,
    camera: str | None = None,
    map_frame: str | None = None,
    intrinsics: Intrinsics | None = None,
    depth_scale: float | None = None,
    max_frames: int | None = None,
    stride: int = 1,
    on_missing: OnMissing = "error",
    sync_tolerance: float = 0.02,
    tf_tolerance: float = 0.1,
) -> Iterator[Frame]:
    """The frames of a ROS 2 bag (see the module doc), lazily."""
    check_selection(stride, max_frames, on_missing)
    check_depth_scale(depth_scale)
    path = Path(path)
    sync = seconds_to_ns(repr(float(sync_tolerance)))
    tf_tol = seconds_to_ns(repr(float(tf_tolerance)))
    k_override = load_intrinsics(intrinsics)[0] if intrinsics is not None else None
    scale = MM_PER_M if depth_scale is None else depth_scale

    reader = _open(path)
    try:
        wanted = [c for c in reader.connections
                  if c.msgtype in (IMAGE, COMPRESSED, INFO) or (c.msgtype == TF
                                                               and c.topic in TF_TOPICS)]
        store = _typestore(path, wanted)
        topics = _select(path, reader, store, color=color_topic, depth=depth_topic,
                         info=info_topic, camera=camera, need_info=k_override is None)
        color_conns = [c for c in reader.connections if c.topic == topics.color]
        depth_conns = [c for c in reader.connections if c.topic == topics.depth]
        info_conns = [c for c in reader.connections if c.topic == topics.info]
        tf_conns = [c for c in reader.connections if c.msgtype == TF and c.topic in TF_TOPICS]

        # Pass 1: stamps, CameraInfo, tf.
        color, depth = _Stamps([], []), _Stamps([], [])
        infos: list[tuple[int, npt.NDArray[np.float64], int, int]] = []
        tree = TfTree()
        for conn, _, raw in reader.messages(connections=color_conns + depth_conns + info_conns
                                            + tf_conns):
            msg: Any = _decode(store, raw, conn.msgtype, f"{path}: {conn.topic}")
            if conn.msgtype == TF:
                for tr in msg.transforms:
                    t, q = tr.transform.translation, tr.transform.rotation
                    tree.add(tr.header.frame_id, tr.child_frame_id, _stamp(tr), (t.x, t.y, t.z),
                             (q.x, q.y, q.z, q.w), static=conn.topic == "/tf_static",
                             where=f"{path}: {conn.topic}")
            elif conn.topic == topics.info:
                infos.append((_stamp(msg), np.asarray(msg.k, dtype=np.float64).reshape(3, 3),
                              int(msg.width), int(msg.height)))
            else:
                s = color if conn.topic == topics.color else depth
                s.stamps.append(_stamp(msg))
                s.frame_ids.append(TfTree.name(msg.header.frame_id))
    finally:
        reader.close()

    if not depth.stamps or not color.stamps:
        raise SourceError(f"{path}: no frames: {len(color.stamps)} messages on {topics.color}, "
                          f"{len(depth.stamps)} on {topics.depth}")
    pairs = sorted(associate(depth.stamps, color.stamps, sync),
                   key=lambda p: depth.stamps[p[0]])
    if not pairs:
        raise SourceError(f"{path}: no {topics.color} and {topics.depth} messages within "
                          f"{sync_tolerance} s of each other")
    for di, ci in pairs:
        if depth.frame_ids[di] != color.frame_ids[ci]:
            raise SourceError(
                f"{path}: frame {ns_text(depth.stamps[di])}: depth on {topics.depth} is in frame "
                f"{depth.frame_ids[di]!r} but colour on {topics.color} in "
                f"{color.frame_ids[ci]!r}: the depth must be registered to the colour image"
            )
    if not tree.frames():
        raise SourceError(f"{path}: missing poses: the bag has no tf (/tf, /tf_static)")
    if map_frame is None:
        map_frame = "map" if "map" in tree.frames() or "odom" not in tree.frames() else "odom"
    map_frame = TfTree.name(map_frame)
    if map_frame not in tree.frames():
        raise SourceError(f"{path}: missing poses: frame {map_frame!r} is not in the tf tree "
                          f"(frames: {', '.join(sorted(tree.frames()))}); pass map_frame=")
    infos.sort(key=lambda x: x[0])
    info_stamps = [x[0] for x in infos]

    def build(item: tuple[tuple[int, int], bytes, bytes]) -> Frame:
        (di, _), color_raw, depth_raw = item
        stamp = depth.stamps[di]
        name = ns_text(stamp)
        try:
            pose = tree.lookup(map_frame, depth.frame_ids[di], stamp, tf_tol)
        except LookupError as err:
            raise MissingDataError(
                f"{path}: frame {name}: missing pose {map_frame} -> {depth.frame_ids[di]}: {err}"
            ) from err
        rgb = _color(_decode(store, color_raw, color_conns[0].msgtype, f"{path}: {topics.color}"),
                     topics.color, name)
        dep = _depth(_decode(store, depth_raw, IMAGE, f"{path}: {topics.depth}"), topics.depth,
                     name, scale)
        if k_override is not None:
            k = k_override
        else:
            n = int(np.searchsorted(info_stamps, stamp + sync, side="right"))
            if n == 0:
                raise MissingDataError(
                    f"{path}: frame {name}: missing intrinsics: no {INFO} on {topics.info} "
                    f"stamped at or before it"
                    + (f" (the first is at {ns_text(info_stamps[0])})" if infos else "")
                )
            _, k, w, h = infos[n - 1]
            if (w, h) != (dep.shape[1], dep.shape[0]):
                raise FrameError(f"frame {name}: {topics.info} is for {w}x{h} images but the "
                                 f"depth image is {dep.shape[1]}x{dep.shape[0]}")
            if not (k[0, 0] > 0 and k[1, 1] > 0):
                raise FrameError(f"frame {name}: {topics.info} has k = {k.reshape(-1).tolist()}"
                                 ": not a calibrated camera")
        if dep.shape != rgb.shape[:2]:
            raise FrameError(
                f"frame {name}: depth on {topics.depth} is {dep.shape[1]}x{dep.shape[0]} but "
                f"colour on {topics.color} is {rgb.shape[1]}x{rgb.shape[0]} (width x height)"
            )
        return Frame(rgb=rgb, depth=dep, K=k, T_map_camera=pose, timestamp=ns_to_seconds(stamp),
                     frame_id=name)

    def stream() -> Iterator[tuple[str, bytes]]:
        second = _open(path)
        try:
            for conn, _, raw in second.messages(connections=color_conns + depth_conns):
                yield ("depth" if conn.topic == topics.depth else "color"), bytes(raw)
        finally:
            second.close()

    # Pass 2: the images of the chosen pairs, as they are needed.
    images = paired(stream(), pairs[::stride], "depth", "color")
    try:
        yield from frames(((p, c, d) for p, d, c in images), build, source=str(path),
                          max_frames=max_frames, on_missing=on_missing)
    finally:
        images.close()


def _color(msg: Any, topic: str, name: str) -> npt.NDArray[np.uint8]:
    what = f"frame {name}: {topic}"
    if hasattr(msg, "encoding"):
        return raw_color(msg.encoding, msg.data, int(msg.width), int(msg.height), int(msg.step),
                         bool(msg.is_bigendian), what)
    return compressed_color(bytes(msg.data), what)


def _depth(msg: Any, topic: str, name: str, scale: float) -> npt.NDArray[np.float32]:
    return raw_depth(msg.encoding, msg.data, int(msg.width), int(msg.height), int(msg.step),
                     bool(msg.is_bigendian), scale, f"frame {name}: {topic}")
