"""The perception pipeline: RGB-D frames -> detections -> masks -> 3-D instances and an
environment map -> a :class:`limp_py.Scene` that ``limp plan`` reads.

Python runs only the networks (a :class:`Detector` and a :class:`Segmenter`); the
geometry runs in Rust (``limp-perception`` through ``limp_py._native``): each mask is
back-projected with depth-outlier rejection, views of the same object in several frames
are fused into one instance (similar label and 3-D overlap), and every frame's depth
feeds one voxel map of the environment.

What becomes of the map (docs/perception.md):

- the floor height is the 1st percentile of the map points' z unless given; points less
  than ``ground_clearance`` above it are the floor, not obstacles, and are dropped;
- an instance needs evidence from ``min_views`` distinct frames (default 2, at most the
  number of frames), and the detector must have found it in at least ``min_support``
  (default 0.3) of the frames that saw it: a frame *sees* an instance when at least a
  quarter of its points project into the image in front of the camera and agree with
  the frame's depth there (within 10 cm; the depth is kept at every 4th pixel). A false
  detection in one frame, or the same false box twice among twenty views of a cabinet,
  does not become an object;
- an instance seen under several queries takes the most specific label that names them
  all (``brown box`` over ``box``), so every one of those referents grounds to it;
- instances are named ``<label>_<k>`` (spaces as ``_``), numbered in order of their
  centres (x, then y, then z), and are not obstacles (their points already are);
- the robot starts below the first frame's camera, on the floor, unless given.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from limp_py import _native
from limp_py._native import Formula, Scene
from limp_py.perception.frame import Frame, PerceptionError
from limp_py.perception.models import Detector
from limp_py.perception.segment import BoxSegmenter, Segmenter

if TYPE_CHECKING:
    import numpy.typing as npt

__all__ = [
    "FusionSettings",
    "Instance",
    "Perception",
    "perceive",
    "queries_from_formula",
    "queries_from_instruction",
]


def queries_from_formula(formula: Formula | str) -> list[str]:
    """Every referent phrase of the formula's descriptors, in order, once each:
    ``pick[mug::isabove(table)]`` gives ``["mug", "table"]``; ``_`` reads as a space.

    >>> queries_from_formula("F(near[green_plush_toy::isinfrontof(whiteboard)])")
    ['green plush toy', 'whiteboard']
    """
    f = formula if isinstance(formula, Formula) else _native.parse_formula(formula)
    out: list[str] = []
    for referent in f.referents():
        phrase = referent.split("::", 1)[0].replace("_", " ").strip()
        if phrase and phrase not in out:
            out.append(phrase)
    return out


def queries_from_instruction(
    instruction: str, *, translator: Literal["offline", "llm"] = "offline"
) -> list[str]:
    """The referent phrases of the instruction, through the translator (offline by
    default), as the seed's pipeline queries its detector."""
    return queries_from_formula(_native.translate(instruction, translator=translator))


@dataclass(frozen=True)
class FusionSettings:
    """How views become instances (the Rust ``FusionConfig``; docs/perception.md gives
    the rule). ``None`` keeps the crate's default."""

    voxel: float | None = None
    min_overlap: float | None = None
    max_centroid_distance: float | None = None
    min_points: int | None = None
    label_similarity: float | None = None
    min_containment: float | None = None

    def kwargs(self) -> dict[str, Any]:
        return {k: v for k, v in self.__dict__.items() if v is not None}


@dataclass(frozen=True)
class Instance:
    """One fused object: what the scene will hold, with the evidence behind it."""

    id: str
    label: str
    center: tuple[float, float, float]
    size: tuple[float, float, float]
    score: float
    evidence: list[dict[str, Any]]
    points: npt.NDArray[np.float64] = field(repr=False)

    @property
    def frames(self) -> int:
        """How many distinct frames saw it."""
        return len({e["frame"] for e in self.evidence})

    def to_object(self) -> dict[str, Any]:
        """The scene-spec object (not an obstacle: the map's points carry its geometry)."""
        return {
            "id": self.id,
            "label": self.label,
            "center": list(self.center),
            "size": [max(s, 1e-3) for s in self.size],
            "score": self.score,
            "obstacle": False,
            "evidence": self.evidence,
        }


@dataclass(frozen=True)
class Perception:
    """What :func:`perceive` found: the instances, the environment points (floor
    removed), the floor height and the first camera pose."""

    instances: list[Instance]
    environment: npt.NDArray[np.float64] = field(repr=False)
    floor_z: float
    frames: int
    first_camera: npt.NDArray[np.float64] = field(repr=False)
    dropped: int = 0
    """Fused candidates left out by ``min_views`` or ``min_support``."""

    def scene(
        self,
        *,
        name: str = "perceived",
        robot_start: Sequence[float] | None = None,
        robot_yaw: float | None = None,
        robot_radius: float = 0.35,
        robot_height: float = 0.9,
        resolution: float = 0.05,
        frame: str = "map",
        description: str | None = None,
    ) -> Scene:
        """The perceived scene for ``limp_py.plan`` (write it with ``Scene.to_mcap``)."""
        if robot_start is None:
            cam = self.first_camera
            robot_start = [float(cam[0, 3]), float(cam[1, 3]), self.floor_z]
        if robot_yaw is None:
            forward = self.first_camera[:3, 2]
            robot_yaw = math.atan2(float(forward[1]), float(forward[0]))
        return Scene.from_arrays(
            self.environment,
            [i.to_object() for i in self.instances],
            [float(v) for v in robot_start],
            name=name,
            resolution=resolution,
            robot_yaw=robot_yaw,
            robot_radius=robot_radius,
            robot_height=robot_height,
            frame=frame,
            description=description
            or f"perceived from {self.frames} RGB-D frames by limp_py.perception",
        )


def perceive(
    frames: Iterable[Frame],
    queries: Sequence[str],
    *,
    detector: Detector,
    segmenter: Segmenter | None = None,
    fusion: FusionSettings | None = None,
    map_voxel: float = 0.05,
    map_stride: int = 2,
    min_views: int = 2,
    min_support: float = 0.3,
    floor_z: float | None = None,
    ground_clearance: float = 0.1,
    progress: Callable[[Frame, int], None] | None = None,
) -> Perception:
    """Runs the pipeline over ``frames`` for the ``queries`` (see the module doc).

    ``segmenter`` defaults to :class:`limp_py.perception.BoxSegmenter`, or to the
    detector itself when it also segments (the oracle). ``progress(frame, n_masks)`` is
    called after each frame. Raises :class:`FrameError` for a bad frame and
    :class:`PerceptionError` when there are no frames or no queries."""
    queries = [q.strip() for q in queries if q.strip()]
    if not queries:
        raise PerceptionError("no queries: name the objects to look for (or give an instruction)")
    if min_views < 1:
        raise PerceptionError(f"min_views must be at least 1, got {min_views}")
    if segmenter is None:
        if isinstance(detector, Segmenter):
            segmenter = detector
        else:
            segmenter = BoxSegmenter()
    fuser = _native.PerceptionFusion(**(fusion or FusionSettings()).kwargs())
    env = _native.EnvironmentMap(map_voxel)
    count = 0
    views: list[_View] = []
    first_camera: npt.NDArray[np.float64] | None = None
    for raw in frames:
        frame = raw.validate()
        count += 1
        if first_camera is None:
            first_camera = frame.T_map_camera
        env.add_frame(frame.depth, frame.K, frame.T_map_camera, map_stride)
        views.append(_View.of(frame))
        detections = detector.detect(frame, queries)
        masks = segmenter.segment(frame, detections) if detections else []
        if len(masks) != len(detections):
            raise PerceptionError(
                f"frame {frame.frame_id}: the segmenter gave {len(masks)} masks for "
                f"{len(detections)} detections"
            )
        for m in masks:
            fuser.add(
                frame.frame_id,
                m.detection.query,
                float(m.detection.score),
                frame.depth,
                frame.K,
                frame.T_map_camera,
                np.ascontiguousarray(m.mask, dtype=np.bool_),
            )
        if progress is not None:
            progress(frame, len(masks))
    if first_camera is None:
        raise PerceptionError("no frames to perceive")
    points = env.points()
    if floor_z is None:
        floor_z = float(np.percentile(points[:, 2], 1.0)) if len(points) else 0.0
    environment = points[points[:, 2] >= floor_z + ground_clearance]
    needed = min(min_views, count)
    fused = fuser.finish()
    kept = [
        c
        for c in fused
        if len(detected := {e["frame"] for e in c["evidence"]}) >= needed
        and _support(c["points"], detected, views) >= min_support
    ]
    return Perception(
        instances=_named(kept),
        environment=np.ascontiguousarray(environment),
        floor_z=floor_z,
        frames=count,
        first_camera=first_camera,
        dropped=len(fused) - len(kept),
    )


_SEEN_STRIDE = 4
_SEEN_TOLERANCE = 0.1
_SEEN_SHARE = 0.25


@dataclass(frozen=True)
class _View:
    """What a frame needs to tell later whether it saw a place: its depth at every 4th
    pixel, intrinsics and pose."""

    frame_id: str
    depth: npt.NDArray[np.float32]
    K: npt.NDArray[np.float64]
    T_camera_map: npt.NDArray[np.float64]

    @staticmethod
    def of(frame: Frame) -> _View:
        return _View(
            frame_id=frame.frame_id,
            depth=np.ascontiguousarray(frame.depth[::_SEEN_STRIDE, ::_SEEN_STRIDE]),
            K=frame.K,
            T_camera_map=np.linalg.inv(frame.T_map_camera).astype(np.float64),
        )

    def sees(self, points: npt.NDArray[np.float64]) -> bool:
        p = points @ self.T_camera_map[:3, :3].T + self.T_camera_map[:3, 3]
        z = p[:, 2]
        front = z > 0.05
        if not front.any():
            return False
        u = self.K[0, 0] * p[front, 0] / z[front] + self.K[0, 2]
        v = self.K[1, 1] * p[front, 1] / z[front] + self.K[1, 2]
        cols = np.round(u / _SEEN_STRIDE).astype(np.int64)
        rows = np.round(v / _SEEN_STRIDE).astype(np.int64)
        h, w = self.depth.shape
        inside = (cols >= 0) & (cols < w) & (rows >= 0) & (rows < h)
        d = self.depth[rows[inside], cols[inside]]
        agree = np.abs(d - z[front][inside]) <= _SEEN_TOLERANCE
        return int(agree.sum()) >= _SEEN_SHARE * len(points)


def _support(points: npt.NDArray[np.float64], detected: set[str], views: list[_View]) -> float:
    """The share of the frames that saw the instance in which it was detected."""
    sample = points[:: max(1, len(points) // 400)]
    seeing = {v.frame_id for v in views if v.sees(sample)} | detected
    return len(detected) / len(seeing)


def _label(candidate: dict[str, Any]) -> str:
    """The instance's label: of its evidence's labels, the most specific one that every
    other names by grounding's rule (``brown box`` when ``box`` and ``brown box`` both
    found it, so either referent grounds to it); when there is none, fusion's label
    (the highest summed score)."""
    labels = sorted({e["label"] for e in candidate["evidence"]})
    naming_all = [a for a in labels if all(_native.label_matches(b, a) for b in labels)]
    if naming_all:
        return max(naming_all, key=lambda a: (len(a.split()), a))
    return str(candidate["label"])


def _named(candidates: list[dict[str, Any]]) -> list[Instance]:
    """Ids ``<label>_<k>``, numbered by centre (x, y, z) within each label."""
    labelled = sorted(((_label(c), c) for c in candidates),
                      key=lambda lc: (lc[0], *lc[1]["center"]))
    numbers: dict[str, int] = {}
    out = []
    for label, c in labelled:
        stem = "_".join(label.split()) or "object"
        numbers[stem] = numbers.get(stem, 0) + 1
        out.append(
            Instance(
                id=f"{stem}_{numbers[stem]}",
                label=label,
                center=tuple(float(v) for v in c["center"]),  # type: ignore[arg-type]
                size=tuple(float(v) for v in c["size"]),  # type: ignore[arg-type]
                score=float(c["score"]),
                evidence=list(c["evidence"]),
                points=np.asarray(c["points"], dtype=np.float64),
            )
        )
    return out
