"""What the frame readers share: image and intrinsics files, timestamp association,
pose tracks and the tf tree, and the loop that selects, builds and validates frames."""

from __future__ import annotations

import io
import json
import os
import warnings
from collections.abc import Callable, Generator, Iterable, Iterator, Sequence
from decimal import Decimal, InvalidOperation
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, TypeVar, Union

import numpy as np

from limp_py.perception.frame import Frame, FrameError, SourceError
from limp_py.perception.geometry import interpolate_pose, pose_matrix

if TYPE_CHECKING:
    import numpy.typing as npt

#: A camera matrix: an Open3D ``PinholeCameraIntrinsic`` JSON file, or a 3x3 array.
Intrinsics = Union[str, "os.PathLike[str]", "npt.ArrayLike"]
#: What a reader does with a frame that has no pose or intrinsics: raise (the default)
#: or skip it with one warning.
OnMissing = Literal["error", "skip"]

T = TypeVar("T")


class MissingDataError(SourceError):
    """A frame without a camera pose or intrinsics (``on_missing="skip"`` skips it)."""


# ---------------------------------------------------------------- arguments


def check_selection(stride: int, max_frames: int | None, on_missing: str) -> None:
    """``ValueError`` for a bad ``stride``, ``max_frames`` or ``on_missing``."""
    if isinstance(stride, bool) or not isinstance(stride, int) or stride < 1:
        raise ValueError(f"stride must be an integer >= 1, got {stride!r}")
    if max_frames is not None and (
        isinstance(max_frames, bool) or not isinstance(max_frames, int) or max_frames < 0
    ):
        raise ValueError(f"max_frames must be None or an integer >= 0, got {max_frames!r}")
    if on_missing not in ("error", "skip"):
        raise ValueError(f"on_missing must be 'error' or 'skip', got {on_missing!r}")


def check_depth_scale(depth_scale: float | None) -> None:
    """``ValueError`` unless ``depth_scale`` is ``None`` or finite and positive."""
    if depth_scale is not None and not (np.isfinite(depth_scale) and depth_scale > 0):
        raise ValueError(f"depth_scale must be finite and > 0 (units per metre), got {depth_scale}")


def frames(
    candidates: Iterable[T],
    build: Callable[[T], Frame],
    *,
    source: str,
    max_frames: int | None,
    on_missing: OnMissing,
) -> Iterator[Frame]:
    """The candidates (already thinned by ``stride``) built into validated frames, at
    most ``max_frames`` of them. A :class:`FrameError` gets ``source`` in front; a
    :class:`MissingDataError` is raised, or skipped with one warning when
    ``on_missing == "skip"``."""
    produced = 0
    warned = False
    if max_frames == 0:
        return
    for candidate in candidates:
        try:
            frame = build(candidate).validate()
        except MissingDataError as err:
            if on_missing == "error":
                raise
            if not warned:
                warnings.warn(f"skipping frames without a pose or intrinsics, first: {err}",
                              stacklevel=2)
                warned = True
            continue
        except FrameError as err:
            raise FrameError(f"{source}: {err}") from err
        yield frame
        produced += 1
        if max_frames is not None and produced >= max_frames:
            return


# ---------------------------------------------------------------- images


def read_color_file(path: Path) -> npt.NDArray[np.uint8]:
    """An image file as ``H x W x 3`` ``uint8`` RGB (8-bit modes: RGB, RGBA, L, P, ...);
    a 16-bit or float image, or one Pillow cannot read, raises :class:`SourceError`."""
    from PIL import Image

    try:
        with Image.open(path) as im:
            if im.mode.startswith("I") or im.mode == "F":
                raise SourceError(
                    f"{path}: a colour image must be 8-bit, got Pillow mode {im.mode} "
                    "(is this a depth image?)"
                )
            return np.asarray(im.convert("RGB"), dtype=np.uint8)
    except (OSError, ValueError, Image.DecompressionBombError) as err:
        raise SourceError(f"{path}: cannot read the colour image: {err}") from err


def read_depth_file(path: Path, depth_scale: float) -> npt.NDArray[np.float32]:
    """A 16-bit depth image file (PNG) as ``float32`` metres: ``value / depth_scale``,
    0 stays 0 (no reading). Other modes raise :class:`SourceError`."""
    from PIL import Image

    try:
        with Image.open(path) as im:
            if im.mode not in ("I;16", "I;16B", "I;16L", "I"):
                raise SourceError(
                    f"{path}: a depth image must be 16-bit (Pillow mode I;16), got mode "
                    f"{im.mode}"
                )
            raw = np.asarray(im)
    except (OSError, ValueError, Image.DecompressionBombError) as err:
        raise SourceError(f"{path}: cannot read the depth image: {err}") from err
    if raw.ndim != 2:
        raise SourceError(f"{path}: a depth image must have one channel, got shape {raw.shape}")
    if raw.min(initial=0) < 0 or raw.max(initial=0) > 65535:
        raise SourceError(f"{path}: depth values must be 16-bit unsigned integers")
    return integer_depth(raw, depth_scale)


def integer_depth(raw: npt.NDArray[np.generic], depth_scale: float) -> npt.NDArray[np.float32]:
    """Integer depth (``depth_scale`` units per metre) as ``float32`` metres."""
    return (raw.astype(np.float64) / depth_scale).astype(np.float32)


def load_intrinsics(spec: Intrinsics) -> tuple[npt.NDArray[np.float64], tuple[int, int] | None]:
    """``(K, (width, height) or None)`` from a 3x3 array or an Open3D
    ``PinholeCameraIntrinsic`` JSON file (``width``, ``height``, ``intrinsic_matrix``: nine
    numbers, column-major). Raises :class:`SourceError` naming the file and field."""
    if isinstance(spec, (str, os.PathLike)):
        path = Path(spec)
        try:
            data = json.loads(path.read_text())
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
            raise SourceError(f"{path}: cannot read the intrinsics JSON: {err}") from err
        if not isinstance(data, dict):
            raise SourceError(f"{path}: intrinsics JSON must be an object")
        values = data.get("intrinsic_matrix")
        try:
            k = np.asarray(values, dtype=np.float64).reshape(3, 3).T
        except (TypeError, ValueError) as err:
            raise SourceError(
                f"{path}: field intrinsic_matrix must be 9 numbers (column-major 3x3), got "
                f"{values!r}"
            ) from err
        size = None
        if "width" in data or "height" in data:
            w, h = data.get("width"), data.get("height")
            if not (isinstance(w, int) and isinstance(h, int) and w > 0 and h > 0):
                raise SourceError(
                    f"{path}: fields width and height must be positive integers, got "
                    f"{w!r} and {h!r}"
                )
            size = (w, h)
        _check_k(k, str(path))
        return k, size
    try:
        k = np.asarray(spec, dtype=np.float64).reshape(3, 3)
    except (TypeError, ValueError) as err:
        raise ValueError(f"intrinsics must be a file path or a 3x3 matrix, got {spec!r}") from err
    _check_k(k, "intrinsics")
    return k, None


def _check_k(k: npt.NDArray[np.float64], what: str) -> None:
    if not (np.isfinite(k).all() and k[0, 0] > 0 and k[1, 1] > 0 and k[0, 1] == 0
            and k[1, 0] == 0 and (k[2] == [0, 0, 1]).all()):
        raise SourceError(f"{what}: K must be [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] with fx, fy "
                          f"> 0, got {k.tolist()}")


def check_size(k_size: tuple[int, int] | None, rgb: npt.NDArray[np.uint8], frame_id: str,
               what: str) -> None:
    """:class:`FrameError` when intrinsics for ``k_size`` (width, height) meet images of
    another size."""
    if k_size is not None and (rgb.shape[1], rgb.shape[0]) != k_size:
        raise FrameError(
            f"frame {frame_id}: {what} are for {k_size[0]}x{k_size[1]} images but the colour "
            f"image is {rgb.shape[1]}x{rgb.shape[0]} (width x height)"
        )


def check_pair(rgb: npt.NDArray[np.uint8], depth: npt.NDArray[np.float32], frame_id: str,
               color_name: str, depth_name: str) -> None:
    """:class:`FrameError` naming both images when their sizes differ."""
    if depth.shape != rgb.shape[:2]:
        raise FrameError(
            f"frame {frame_id}: {depth_name} is {depth.shape[1]}x{depth.shape[0]} but "
            f"{color_name} is {rgb.shape[1]}x{rgb.shape[0]} (width x height)"
        )


# ---------------------------------------------------------------- time


def seconds_to_ns(text: str) -> int:
    """A decimal number of seconds (``1305031102.175304``) as exact integer nanoseconds."""
    try:
        value = Decimal(text)
    except InvalidOperation as err:
        raise ValueError(f"not a timestamp: {text!r}") from err
    if not value.is_finite():
        raise ValueError(f"not a timestamp: {text!r}")
    return int((value * 1_000_000_000).to_integral_value())


def ns_to_seconds(ns: int) -> float:
    """Integer nanoseconds as the float nearest the exact decimal number of seconds (so
    that ``seconds_to_ns(repr(t))`` and back gives ``t``)."""
    return float(Decimal(ns).scaleb(-9))


def ns_text(ns: int) -> str:
    """Integer nanoseconds as seconds with nine decimals (``12.500000000``)."""
    sign = "-" if ns < 0 else ""
    s, n = divmod(abs(ns), 1_000_000_000)
    return f"{sign}{s}.{n:09d}"


def associate(a: Sequence[int], b: Sequence[int], max_difference: int) -> list[tuple[int, int]]:
    """Pairs ``(i, j)`` of stamps ``a[i]``, ``b[j]`` at most ``max_difference`` apart, each
    index used once, closest pairs first (TUM's ``associate.py``), sorted by ``i``."""
    bs = np.asarray(b, dtype=np.int64)
    order = np.argsort(bs, kind="stable")
    sorted_b = bs[order]
    candidates: list[tuple[int, int, int]] = []
    for i, stamp in enumerate(a):
        lo = int(np.searchsorted(sorted_b, stamp - max_difference, side="left"))
        hi = int(np.searchsorted(sorted_b, stamp + max_difference, side="right"))
        candidates.extend((abs(int(sorted_b[k]) - stamp), i, int(order[k])) for k in range(lo, hi))
    candidates.sort()
    used_a: set[int] = set()
    used_b: set[int] = set()
    pairs = []
    for _, i, j in candidates:
        if i not in used_a and j not in used_b:
            used_a.add(i)
            used_b.add(j)
            pairs.append((i, j))
    return sorted(pairs)


def paired(
    stream: Iterable[tuple[str, T]], chosen: Sequence[tuple[int, int]], first: str,
    second: str,
) -> Generator[tuple[tuple[int, int], T, T], None, None]:
    """The messages of each pair in ``chosen``, in its order, from a stream of
    ``(role, payload)``: pair ``(i, j)`` is the ``i``-th ``first`` and the ``j``-th
    ``second`` message. Only the chosen messages are kept until their pair is complete."""
    need = {first: {i for i, _ in chosen}, second: {j for _, j in chosen}}
    got: dict[str, dict[int, T]] = {first: {}, second: {}}
    counts = {first: 0, second: 0}
    nxt = 0
    for role, payload in stream:
        idx = counts[role]
        counts[role] += 1
        if idx in need[role]:
            got[role][idx] = payload
        while nxt < len(chosen) and chosen[nxt][0] in got[first] and chosen[nxt][1] in got[second]:
            i, j = chosen[nxt]
            nxt += 1
            yield (i, j), got[first].pop(i), got[second].pop(j)
        if nxt == len(chosen):
            return


# ---------------------------------------------------------------- raw images

#: Colour encodings of raw images: (channels, the R, G, B channel indices).
COLOR_ENCODINGS = {"rgb8": (3, [0, 1, 2]), "bgr8": (3, [2, 1, 0]), "rgba8": (4, [0, 1, 2]),
                   "bgra8": (4, [2, 1, 0])}
#: Depth encodings of raw images: integer units (``depth_scale`` per metre) or metres.
DEPTH_ENCODINGS = ("16UC1", "mono16", "32FC1")


def _pixels(data: bytes | npt.NDArray[np.uint8], width: int, height: int, step: int,
            dtype: npt.DTypeLike, channels: int, big_endian: bool,
            what: str) -> npt.NDArray[Any]:
    dt = np.dtype(dtype).newbyteorder(">" if big_endian else "<")
    row = width * channels * dt.itemsize
    buf = np.frombuffer(data, dtype=np.uint8) if isinstance(data, bytes) else np.asarray(
        data, dtype=np.uint8)
    if step < row or buf.size < height * step:
        raise FrameError(f"{what}: a {width}x{height} image with {channels * dt.itemsize} bytes "
                         f"per pixel and step {step} needs {height * max(step, row)} bytes, "
                         f"has {buf.size}")
    rows = buf[: height * step].reshape(height, step)[:, :row]
    out = np.ascontiguousarray(rows).view(dt).reshape(height, width, channels)
    return out.astype(dt.newbyteorder("="))


def raw_color(encoding: str, data: bytes | npt.NDArray[np.uint8], width: int, height: int,
              step: int, big_endian: bool, what: str) -> npt.NDArray[np.uint8]:
    """A raw colour image (``COLOR_ENCODINGS``) as ``H x W x 3`` ``uint8`` RGB;
    :class:`SourceError` naming ``what`` for another encoding."""
    enc = COLOR_ENCODINGS.get(encoding)
    if enc is None:
        raise SourceError(f"{what}: colour encoding {encoding!r} is not supported (use "
                          f"{', '.join(COLOR_ENCODINGS)})")
    channels, order = enc
    px = _pixels(data, width, height, step, np.uint8, channels, big_endian, what)
    return np.ascontiguousarray(px[:, :, order])


def raw_depth(encoding: str, data: bytes | npt.NDArray[np.uint8], width: int, height: int,
              step: int, big_endian: bool, depth_scale: float,
              what: str) -> npt.NDArray[np.float32]:
    """A raw depth image as ``float32`` metres: ``16UC1`` / ``mono16`` divided by
    ``depth_scale``, ``32FC1`` as it is with ``±inf`` (out of range) as ``NaN``."""
    if encoding in ("16UC1", "mono16"):
        px = _pixels(data, width, height, step, np.uint16, 1, big_endian, what)
        return integer_depth(px[:, :, 0], depth_scale)
    if encoding == "32FC1":
        d = _pixels(data, width, height, step, np.float32, 1, big_endian, what)[:, :, 0]
        d = np.array(d, dtype=np.float32)
        d[np.isinf(d)] = np.nan
        return d
    raise SourceError(f"{what}: depth encoding {encoding!r} is not supported (use "
                      f"{', '.join(DEPTH_ENCODINGS)})")


def compressed_color(data: bytes, what: str) -> npt.NDArray[np.uint8]:
    """A JPEG or PNG colour image as ``H x W x 3`` ``uint8``; :class:`SourceError` naming
    ``what`` otherwise."""
    from PIL import Image

    try:
        with Image.open(io.BytesIO(data)) as im:
            if im.mode.startswith("I") or im.mode == "F":
                raise SourceError(f"{what}: a colour image must be 8-bit, got mode {im.mode}")
            return np.asarray(im.convert("RGB"), dtype=np.uint8)
    except (OSError, ValueError, Image.DecompressionBombError) as err:
        raise SourceError(f"{what}: cannot decode the compressed image: {err}") from err


# ---------------------------------------------------------------- poses


class PoseTrack:
    """Timed poses (translation + quaternion ``x y z w``) of one frame in another.

    ``at(t, tolerance)``: a pose exists at ``t`` when a sample lies within ``tolerance``
    of it; it is the sample itself at a sample's stamp, the interpolation between the two
    samples around ``t`` (linear translation, slerp rotation) inside the track, and the
    end sample within ``tolerance`` past either end (no extrapolation).
    """

    def __init__(self) -> None:
        self._samples: list[tuple[int, tuple[float, ...], tuple[float, ...]]] = []
        self._stamps: npt.NDArray[np.int64] | None = None

    def add(self, stamp_ns: int, translation: Sequence[float], quaternion: Sequence[float]) -> None:
        """Adds a sample (any order)."""
        self._samples.append((stamp_ns, tuple(translation), tuple(quaternion)))
        self._stamps = None

    def __len__(self) -> int:
        return len(self._samples)

    def _sorted_stamps(self) -> npt.NDArray[np.int64]:
        if self._stamps is None:
            self._samples.sort(key=lambda s: s[0])
            self._stamps = np.array([s[0] for s in self._samples], dtype=np.int64)
        return self._stamps

    def span(self) -> tuple[int, int]:
        """The first and last stamps, nanoseconds."""
        stamps = self._sorted_stamps()
        return int(stamps[0]), int(stamps[-1])

    def at(self, stamp_ns: int, tolerance_ns: int) -> npt.NDArray[np.float64] | None:
        """The 4x4 pose at ``stamp_ns``, or ``None`` when no sample is within
        ``tolerance_ns``."""
        if not self._samples:
            return None
        stamps = self._sorted_stamps()
        k = int(np.searchsorted(stamps, stamp_ns, side="left"))
        if k < len(stamps) and stamps[k] == stamp_ns:
            return pose_matrix(self._samples[k][1], self._samples[k][2])
        before = self._samples[k - 1] if k > 0 else None
        after = self._samples[k] if k < len(stamps) else None
        nearest = min(
            (s for s in (before, after) if s is not None), key=lambda s: abs(s[0] - stamp_ns)
        )
        if abs(nearest[0] - stamp_ns) > tolerance_ns:
            return None
        if before is None or after is None:
            return pose_matrix(nearest[1], nearest[2])
        alpha = (stamp_ns - before[0]) / (after[0] - before[0])
        return interpolate_pose(before[1], before[2], after[1], after[2], alpha)


class TfTree:
    """A tf tree: each child frame has one parent, through a static transform or a
    :class:`PoseTrack`. Frame names lose a leading ``/`` (tf2's rule)."""

    def __init__(self) -> None:
        self._parent: dict[str, str] = {}
        self._static: dict[str, npt.NDArray[np.float64]] = {}
        self._dynamic: dict[str, PoseTrack] = {}

    @staticmethod
    def name(frame: str) -> str:
        """``frame`` without a leading ``/``."""
        return frame.lstrip("/")

    def add(self, parent: str, child: str, stamp_ns: int, translation: Sequence[float],
            quaternion: Sequence[float], *, static: bool, where: str) -> None:
        """Adds ``parent -> child`` at ``stamp_ns``; :class:`SourceError` (naming
        ``where``) when ``child`` already has another parent."""
        parent, child = self.name(parent), self.name(child)
        known = self._parent.get(child)
        if known is not None and known != parent:
            raise SourceError(
                f"{where}: frame {child!r} has two parents in the tf tree, {known!r} and "
                f"{parent!r}"
            )
        self._parent[child] = parent
        if static:
            self._static[child] = pose_matrix(translation, quaternion)
        else:
            self._dynamic.setdefault(child, PoseTrack()).add(stamp_ns, translation, quaternion)

    def frames(self) -> set[str]:
        """Every frame named in the tree."""
        return set(self._parent) | set(self._parent.values())

    def _chain(self, frame: str) -> list[str]:
        chain = [frame]
        while chain[-1] in self._parent:
            nxt = self._parent[chain[-1]]
            if nxt in chain:
                raise SourceError(f"the tf tree has a loop through frame {nxt!r}")
            chain.append(nxt)
        return chain

    def _edge(self, child: str, stamp_ns: int, tolerance_ns: int) -> npt.NDArray[np.float64]:
        static = self._static.get(child)
        if static is not None:
            return static
        track = self._dynamic[child]
        pose = track.at(stamp_ns, tolerance_ns)
        if pose is None:
            first, last = track.span()
            raise LookupError(
                f"no transform {self._parent[child]} -> {child} within "
                f"{tolerance_ns / 1e9:g} s (it has {len(track)} from {ns_text(first)} to "
                f"{ns_text(last)})"
            )
        return pose

    def lookup(self, target: str, source: str, stamp_ns: int,
               tolerance_ns: int) -> npt.NDArray[np.float64]:
        """``T_target_source`` at ``stamp_ns`` (4x4); ``LookupError`` saying what is
        missing."""
        target, source = self.name(target), self.name(source)
        up_source, up_target = self._chain(source), self._chain(target)
        common = next((f for f in up_source if f in up_target), None)
        if common is None:
            raise LookupError(f"frames {target!r} and {source!r} are not connected in the tf tree")

        def to_common(chain: list[str]) -> npt.NDArray[np.float64]:
            t = np.eye(4)
            for child in chain[: chain.index(common)]:
                t = self._edge(child, stamp_ns, tolerance_ns) @ t
            return t

        return np.linalg.inv(to_common(up_target)) @ to_common(up_source)
