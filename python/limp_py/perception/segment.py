"""Segmentation: the :class:`Segmenter` protocol and :class:`BoxSegmenter`, a model-free
segmenter that cuts a detection's box at depth discontinuities (numpy only; the SAM
segmenter is :class:`limp_py.perception.models.SamSegmenter`).

``BoxSegmenter``'s rule, per detection:

1. The box's pixels: pixel ``(u, v)`` is in box ``[x0, y0, x1, y1]`` when
   ``x0 <= u < x1`` and ``y0 <= v < y1`` (an integer box covers ``x1 - x0`` columns),
   clipped to the image.
2. The centre region is the box shrunk by a quarter of its width and height on each side
   (its inner 50 %), or the whole box when that holds no pixel.
3. The reference depth ``d`` is the median of the valid depths (finite and ``> 0``) in the
   centre region; with none the mask is empty.
4. A box pixel is a candidate when its depth is valid and within
   ``max(min_tolerance, relative_tolerance * d)`` of ``d`` (0.1 m or 10 % by default:
   depth noise grows with distance).
5. The mask is the candidates 4-connected, through candidates, to a candidate in the
   centre region: a background surface at another depth, and anything at the object's
   depth but separated from it, are cut off.

It assumes the object covers most of its box's centre region, as a detector's box does
for a compact object.

>>> import numpy as np
>>> from limp_py.perception.frame import Detection, Frame
>>> depth = np.full((4, 6), 3.0, np.float32); depth[1:3, 1:4] = 1.5
>>> f = Frame(rgb=np.zeros((4, 6, 3), np.uint8), depth=depth, K=np.array([[500.0, 0, 3],
...           [0, 500.0, 2], [0, 0, 1]]), T_map_camera=np.eye(4), timestamp=0.0, frame_id="f0")
>>> [m] = BoxSegmenter().segment(f, [Detection((0.0, 0.0, 5.0, 4.0), 0.9, "box")])
>>> m.mask.astype(int)
array([[0, 0, 0, 0, 0, 0],
       [0, 1, 1, 1, 0, 0],
       [0, 1, 1, 1, 0, 0],
       [0, 0, 0, 0, 0, 0]])
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np

from limp_py.perception.frame import Detection, Frame, Mask, PerceptionError

if TYPE_CHECKING:
    import numpy.typing as npt

__all__ = ["BoxSegmenter", "Segmenter"]


@runtime_checkable
class Segmenter(Protocol):
    """Turns detections into masks of a frame."""

    def segment(self, frame: Frame, detections: Sequence[Detection]) -> list[Mask]:
        """One ``H x W`` ``bool`` mask per detection, in order."""
        ...


def _span(lo: float, hi: float, n: int) -> tuple[int, int]:
    """The pixel indices ``i`` with ``lo <= i < hi``, clipped to ``[0, n)``, as a range."""
    start = min(max(math.ceil(lo), 0), n)
    return start, min(max(math.ceil(hi), start), n)


def _fill_runs(reached: npt.NDArray[np.bool_], allowed: npt.NDArray[np.bool_]) -> npt.NDArray[np.bool_]:
    """Every horizontal run of ``allowed`` that holds a pixel of ``reached``, whole.
    ``reached`` must be a subset of ``allowed``, and ``allowed`` must hold a pixel."""
    rows, cols = allowed.shape
    padded = np.zeros((rows, cols + 1), bool)  # the extra column ends each row's last run
    padded[:, :cols] = allowed
    flat = padded.ravel()
    starts = flat.copy()
    starts[1:] &= ~flat[:-1]
    run = np.cumsum(starts) - 1  # the run of each allowed pixel
    hit = np.zeros(int(run[-1]) + 1, bool)
    seeds = np.zeros_like(padded)
    seeds[:, :cols] = reached
    hit[run[seeds.ravel()]] = True
    filled: npt.NDArray[np.bool_] = (flat & hit[run]).reshape(rows, cols + 1)[:, :cols]
    return filled


def _connected(seeds: npt.NDArray[np.bool_], allowed: npt.NDArray[np.bool_]) -> npt.NDArray[np.bool_]:
    """The pixels of ``allowed`` 4-connected through ``allowed`` to ``seeds`` (a subset of
    ``allowed``): whole row runs, then whole column runs, until nothing changes -- as many
    rounds as the paths have turns, not pixels."""
    reached = seeds
    if not reached.any():
        return reached
    while True:
        grown = _fill_runs(_fill_runs(reached, allowed).T, allowed.T).T
        if np.array_equal(grown, reached):
            return grown
        reached = grown


class BoxSegmenter:
    """A :class:`Segmenter` without a model: each detection's box, cut where the depth
    departs from the depth at its centre by more than
    ``max(min_tolerance, relative_tolerance * depth)`` (metres); see the module's rule."""

    def __init__(self, *, min_tolerance: float = 0.1, relative_tolerance: float = 0.1) -> None:
        if not min_tolerance >= 0 or not relative_tolerance >= 0:
            raise ValueError(
                f"tolerances must be non-negative, got min_tolerance={min_tolerance}, "
                f"relative_tolerance={relative_tolerance}"
            )
        self.min_tolerance = float(min_tolerance)
        self.relative_tolerance = float(relative_tolerance)

    def __repr__(self) -> str:
        return (
            f"BoxSegmenter(min_tolerance={self.min_tolerance}, "
            f"relative_tolerance={self.relative_tolerance})"
        )

    def segment(self, frame: Frame, detections: Sequence[Detection]) -> list[Mask]:
        """One mask per detection, in order. Raises :class:`FrameError` for a bad frame and
        :class:`PerceptionError` for a box that is not finite."""
        frame = frame.validate()
        return [Mask(detection=d, mask=self._mask(frame, d)) for d in detections]

    def _mask(self, frame: Frame, detection: Detection) -> npt.NDArray[np.bool_]:
        depth = frame.depth
        height, width = depth.shape
        x0, y0, x1, y1 = (float(c) for c in detection.box_xyxy)
        if not all(math.isfinite(c) for c in (x0, y0, x1, y1)):
            raise PerceptionError(
                f"frame {frame.frame_id}: the box of detection {detection.query!r} is not "
                f"finite: {detection.box_xyxy}"
            )
        mask = np.zeros((height, width), bool)
        u0, u1 = _span(x0, x1, width)
        v0, v1 = _span(y0, y1, height)
        if u0 == u1 or v0 == v1:
            return mask
        qx, qy = (x1 - x0) / 4, (y1 - y0) / 4
        c0, c1 = _span(x0 + qx, x1 - qx, width)
        r0, r1 = _span(y0 + qy, y1 - qy, height)
        c0, c1 = max(c0, u0), min(c1, u1)
        r0, r1 = max(r0, v0), min(r1, v1)
        if c0 >= c1 or r0 >= r1:
            c0, c1, r0, r1 = u0, u1, v0, v1
        box = depth[v0:v1, u0:u1]
        valid = np.isfinite(box) & (box > 0)
        centre = np.zeros_like(valid)
        centre[r0 - v0 : r1 - v0, c0 - u0 : c1 - u0] = True
        centre_depths = box[valid & centre]
        if centre_depths.size == 0:
            return mask
        reference = float(np.median(centre_depths))
        tolerance = max(self.min_tolerance, self.relative_tolerance * reference)
        near = valid.copy()
        near[valid] = np.abs(box[valid].astype(np.float64) - reference) <= tolerance
        mask[v0:v1, u0:u1] = _connected(near & centre, near)
        return mask
