"""Frames of a known scene and a detector that knows the truth: the test bench of the
perception pipeline, without networks.

:func:`render_frames` ray-casts a scene's boxes (the Rust renderer, parry3d) from camera
poses into RGB-D :class:`Frame` objects, with seeded depth noise.
:class:`OracleDetector` renders the same scene at each frame's pose to know which pixels
belong to which object, and answers a query with the box of every visible object whose
label matches it the way grounding matches labels (``sofa`` finds ``red sofa``). It can
miss objects and invent boxes (seeded), and it also segments (its masks are the true
ones; an invented box is cut by :class:`BoxSegmenter`, as a model-free segmenter would),
so it drives the whole pipeline.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from limp_py import _native
from limp_py._native import Scene
from limp_py.perception.frame import Detection, Frame, Mask
from limp_py.perception.segment import BoxSegmenter

__all__ = ["OracleDetector", "camera_intrinsics", "camera_tour", "look_at", "render_frames"]


def camera_intrinsics(width: int, height: int, fov_x_deg: float = 70.0) -> np.ndarray:
    """A pinhole ``K`` with square pixels, the principal point at the image centre and
    horizontal field of view ``fov_x_deg``."""
    f = (width / 2) / math.tan(math.radians(fov_x_deg) / 2)
    return np.array([[f, 0.0, (width - 1) / 2], [0.0, f, (height - 1) / 2], [0.0, 0.0, 1.0]])


def look_at(eye: Sequence[float] | np.ndarray, target: Sequence[float] | np.ndarray) -> np.ndarray:
    """``T_map_camera`` of an optical camera at ``eye`` looking at ``target`` (map z up,
    image y down)."""
    return np.asarray(_native.perception_look_at(list(map(float, eye)), list(map(float, target))))


def camera_tour(
    scene: Scene,
    *,
    spacing: float = 1.5,
    headings: int = 8,
    height: float = 1.2,
    pitch_deg: float = 20.0,
    clearance: float = 0.4,
) -> list[np.ndarray]:
    """Camera poses of a robot looking around the scene: on a grid of ``spacing`` metres
    over the bounds, at every place where a disc of radius ``clearance`` meets no box
    below ``height``, ``headings`` views evenly spaced in yaw, the camera ``height``
    metres above the floor and pitched ``pitch_deg`` down."""
    lo, hi = (np.asarray(b, dtype=np.float64) for b in scene.bounds)
    boxes = [(np.asarray(o["min"]), np.asarray(o["max"])) for o in scene.to_spec()["obstacles"]]
    for o in scene.objects:
        if o["size"] is not None:
            c, half = np.asarray(o["center"]), np.asarray(o["size"]) / 2
            boxes.append((c - half, c + half))
    floor = float(scene.robot_start[2])
    low = [(b0, b1) for b0, b1 in boxes if b0[2] < floor + height]
    drop = math.tan(math.radians(pitch_deg))
    poses = []
    for x in np.arange(lo[0] + spacing / 2, hi[0], spacing):
        for y in np.arange(lo[1] + spacing / 2, hi[1], spacing):
            p = np.array([x, y])
            if any(
                np.linalg.norm(p - np.clip(p, b0[:2], b1[:2])) < clearance for b0, b1 in low
            ):
                continue
            eye = np.array([x, y, floor + height])
            for k in range(headings):
                a = 2 * math.pi * k / headings
                target = eye + np.array([math.cos(a), math.sin(a), -drop])
                poses.append(look_at(eye, target))
    return poses


def render_frames(
    scene: Scene,
    poses: Sequence[np.ndarray],
    *,
    width: int = 320,
    height: int = 240,
    K: np.ndarray | None = None,
    depth_noise: float = 0.0,
    seed: int = 0,
    floor: bool = True,
) -> list[Frame]:
    """One frame per camera pose (``T_map_camera``), ids ``000``, ``001``, ...; a floor
    slab is added under the scene when ``floor``. ``depth_noise`` is the standard
    deviation (metres) of Gaussian noise added to every reading."""
    k = camera_intrinsics(width, height) if K is None else np.asarray(K, dtype=np.float64)
    rng = np.random.default_rng(seed)
    out = []
    for n, pose in enumerate(poses):
        rgb, depth, _ = _native.perception_render(scene, k, np.asarray(pose, np.float64),
                                                  width, height, floor)
        if depth_noise > 0:
            hit = depth > 0
            depth = depth.copy()
            depth[hit] += rng.normal(0.0, depth_noise, int(hit.sum())).astype(np.float32)
            np.maximum(depth, 0.0, out=depth)
        out.append(Frame(rgb=rgb, depth=depth, K=k, T_map_camera=np.asarray(pose, np.float64),
                         timestamp=float(n), frame_id=f"{n:03d}"))
    return out


class OracleDetector:
    """Detects and segments a scene's objects from the truth (see the module doc).

    ``miss_rate``: the chance each visible object goes undetected in a frame;
    ``false_positives``: the mean number of invented boxes per frame (Poisson), each for a
    random query at a random place with a low score; ``min_pixels``: the fewest visible
    pixels an object needs to be detected. Scores are drawn in ``[0.5, 0.95]``."""

    def __init__(
        self,
        scene: Scene,
        *,
        miss_rate: float = 0.0,
        false_positives: float = 0.0,
        min_pixels: int = 30,
        seed: int = 0,
        floor: bool = True,
    ) -> None:
        self.scene = scene
        self.miss_rate = miss_rate
        self.false_positives = false_positives
        self.min_pixels = min_pixels
        self.floor = floor
        self._rng = np.random.default_rng(seed)
        self._labels = [o["label"] for o in scene.objects]
        self._truth: tuple[str, np.ndarray] | None = None  # the latest frame's
        self._masks: dict[Detection, np.ndarray] = {}
        self.invented: set[tuple[str, str, float]] = set()
        """``(frame id, query, score)`` of every invented detection so far."""

    def truth(self, frame: Frame) -> np.ndarray:
        """The frame's instance image: ``0`` background, ``i + 1`` for object ``i``."""
        if self._truth is None or self._truth[0] != frame.frame_id:
            width, height = frame.size
            _, _, instance = _native.perception_render(
                self.scene, frame.K, frame.T_map_camera, width, height, self.floor
            )
            self._truth = (frame.frame_id, instance)
        return self._truth[1]

    def detect(self, frame: Frame, queries: Sequence[str]) -> list[Detection]:
        instance = self.truth(frame)
        ids, counts = np.unique(instance[instance > 0], return_counts=True)
        out: list[tuple[Detection, np.ndarray]] = []
        for i, n in zip(ids.tolist(), counts.tolist()):
            if n < self.min_pixels:
                continue
            label = self._labels[i - 1]
            for q in queries:
                if not _native.label_matches(q, label):
                    continue
                if self._rng.random() < self.miss_rate:
                    continue
                mask = instance == i
                rows = np.flatnonzero(mask.any(axis=1))
                cols = np.flatnonzero(mask.any(axis=0))
                box = (float(cols[0]), float(rows[0]), float(cols[-1] + 1), float(rows[-1] + 1))
                out.append((Detection(box, float(self._rng.uniform(0.5, 0.95)), q), mask))
        width, height = frame.size
        for _ in range(int(self._rng.poisson(self.false_positives))):
            w = float(self._rng.uniform(10, width / 3))
            h = float(self._rng.uniform(10, height / 3))
            x0 = float(self._rng.uniform(0, width - w))
            y0 = float(self._rng.uniform(0, height - h))
            q = queries[int(self._rng.integers(len(queries)))]
            mask = np.zeros((height, width), dtype=bool)
            mask[int(y0) : int(y0 + h), int(x0) : int(x0 + w)] = True
            score = float(self._rng.uniform(0.1, 0.3))
            self.invented.add((frame.frame_id, q, score))
            out.append((Detection((x0, y0, x0 + w, y0 + h), score, q), mask))
        out.sort(key=lambda d: -d[0].score)
        self._masks = dict(out)  # the latest frame's masks, by detection
        return [d for d, _ in out]

    def segment(self, frame: Frame, detections: Sequence[Detection]) -> list[Mask]:
        """The true mask of each detection of the latest frame; any other box is cut by
        :class:`BoxSegmenter`."""
        out = []
        for d in detections:
            mask = self._masks.get(d)
            if mask is None:
                mask = BoxSegmenter().segment(frame, [d])[0].mask
            out.append(Mask(detection=d, mask=mask))
        return out
