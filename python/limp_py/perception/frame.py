"""The values perception passes around: an RGB-D ``Frame``, a 2-D ``Detection``, a
segmentation ``Mask``, and the typed errors.

Conventions (the same as the Rust crate ``limp-perception``):

- ``rgb`` is ``H x W x 3`` ``uint8``; ``depth`` is ``H x W`` metres (``float32``), where
  ``NaN`` or ``0`` means "no reading". Negative or infinite depth is an error.
- ``K`` is the 3x3 pinhole matrix ``[[fx, 0, cx], [0, fy, cy], [0, 0, 1]]``, pixels.
  Pixel ``(u, v)`` is column ``u``, row ``v``; its centre is at ``(u, v)`` (OpenCV).
- ``T_map_camera`` is the 4x4 rigid transform from the camera's optical frame (z
  forward, x right, y down) to the map frame (z up): ``p_map = T @ [x, y, z, 1]``.
- Boxes are ``[x0, y0, x1, y1]`` in the original image's pixels (``x`` along columns).

>>> import numpy as np
>>> f = Frame(rgb=np.zeros((2, 3, 3), np.uint8), depth=np.ones((2, 3), np.float32),
...           K=np.array([[500.0, 0, 1], [0, 500.0, 1], [0, 0, 1]]), T_map_camera=np.eye(4),
...           timestamp=0.0, frame_id="f0")
>>> f.size
(3, 2)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from limp_py._native import PerceptionError

if TYPE_CHECKING:
    import numpy.typing as npt

__all__ = [
    "Detection",
    "Frame",
    "FrameError",
    "Mask",
    "ModelError",
    "PerceptionError",
    "SourceError",
]


class FrameError(PerceptionError):
    """A frame whose images, intrinsics or pose are unusable; the message names the frame
    and the field (``frame 00003: depth is 480x640 but rgb is 480x639``)."""


class SourceError(PerceptionError):
    """An input (folder, ROS 2 bag, scene MCAP) that cannot be read as frames; the message
    names the file, topic or field."""


class ModelError(PerceptionError):
    """A detection or segmentation model that cannot be loaded or run; the message names
    the model and how to provide a local copy."""


@dataclass(frozen=True)
class Frame:
    """One RGB-D frame with its intrinsics and camera pose. ``validate()`` checks it."""

    rgb: npt.NDArray[np.uint8]
    depth: npt.NDArray[np.float32]
    K: npt.NDArray[np.float64]
    T_map_camera: npt.NDArray[np.float64]
    timestamp: float
    frame_id: str

    @property
    def size(self) -> tuple[int, int]:
        """``(width, height)`` in pixels."""
        return int(self.depth.shape[1]), int(self.depth.shape[0])

    def validate(self) -> Frame:
        """Returns the frame with ``depth`` as C-contiguous ``float32`` and ``K`` and the
        pose as ``float64``, or raises :class:`FrameError` naming the frame and field."""
        name = f"frame {self.frame_id}"
        rgb = np.asarray(self.rgb)
        depth = np.asarray(self.depth)
        if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
            raise FrameError(f"{name}: rgb must be H x W x 3 uint8, got {rgb.shape} {rgb.dtype}")
        if depth.ndim != 2:
            raise FrameError(f"{name}: depth must be H x W, got shape {depth.shape}")
        if depth.shape != rgb.shape[:2]:
            raise FrameError(
                f"{name}: depth is {depth.shape[0]}x{depth.shape[1]} but rgb is "
                f"{rgb.shape[0]}x{rgb.shape[1]} (rows x columns)"
            )
        if not np.issubdtype(depth.dtype, np.floating):
            raise FrameError(f"{name}: depth must be float metres, got {depth.dtype}")
        depth = np.ascontiguousarray(depth, dtype=np.float32)
        bad = np.isinf(depth) | (depth < 0)
        if bad.any():
            v, u = (int(i) for i in np.argwhere(bad)[0])
            raise FrameError(
                f"{name}: depth at pixel (u={u}, v={v}) is {float(depth[v, u])}; depth must be "
                "non-negative metres (NaN or 0 for no reading)"
            )
        k = np.asarray(self.K, dtype=np.float64)
        if k.shape != (3, 3) or not np.isfinite(k).all():
            raise FrameError(f"{name}: K must be a finite 3x3 matrix, got shape {k.shape}")
        if k[0, 0] <= 0 or k[1, 1] <= 0 or k[2, 2] != 1 or k[2, 0] != 0 or k[2, 1] != 0:
            raise FrameError(
                f"{name}: K must be [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] with fx, fy > 0, got "
                f"{k.tolist()}"
            )
        t = np.asarray(self.T_map_camera, dtype=np.float64)
        if t.shape != (4, 4) or not np.isfinite(t).all():
            raise FrameError(f"{name}: T_map_camera must be a finite 4x4 matrix, got shape {t.shape}")
        r = t[:3, :3]
        if not np.allclose(t[3], [0, 0, 0, 1], atol=1e-9) or not np.allclose(
            r @ r.T, np.eye(3), atol=1e-5
        ) or np.linalg.det(r) < 0:
            raise FrameError(f"{name}: T_map_camera is not a rigid transform (rotation + translation)")
        if not np.isfinite(self.timestamp):
            raise FrameError(f"{name}: timestamp is not finite")
        return Frame(rgb=rgb, depth=depth, K=k, T_map_camera=t, timestamp=float(self.timestamp),
                     frame_id=self.frame_id)


@dataclass(frozen=True)
class Detection:
    """One open-vocabulary detection: a box in original-image pixels, its score in
    ``[0, 1]`` and the query phrase it answers."""

    box_xyxy: tuple[float, float, float, float]
    score: float
    query: str


@dataclass(frozen=True)
class Mask:
    """A detection's segmentation: ``H x W`` ``bool``, the frame's size."""

    detection: Detection
    mask: npt.NDArray[np.bool_] = field(repr=False)
