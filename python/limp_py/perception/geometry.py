"""Frame geometry: back-projection of a :class:`Frame` into the map frame (the Rust core's),
and the rigid-transform helpers the frame readers use (quaternions ``x y z w``,
interpolation between two poses).

A pixel ``(u, v)`` (column, row; centre at ``(u, v)``) with depth ``d`` is the
optical-frame point ``((u - cx) d / fx, (v - cy) d / fy, d)``, which ``T_map_camera``
takes to the map frame; the tests check it by hand and on the real Redwood frames.

>>> import numpy as np
>>> from limp_py.perception.frame import Frame
>>> f = Frame(rgb=np.zeros((1, 2, 3), np.uint8), depth=np.array([[2.0, 0.0]], np.float32),
...           K=np.array([[2.0, 0, 0], [0, 2.0, 0], [0, 0, 1]]), T_map_camera=np.eye(4),
...           timestamp=0.0, frame_id="f")
>>> back_project(f).tolist()
[[0.0, 0.0, 2.0]]
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from limp_py import _native

if TYPE_CHECKING:
    import numpy.typing as npt

    from limp_py.perception.frame import Frame

__all__ = [
    "back_project",
    "interpolate_pose",
    "matrix_to_quaternion",
    "pose_matrix",
    "quaternion_to_matrix",
]


def back_project(frame: Frame, *, stride: int = 1) -> npt.NDArray[np.float64]:
    """The map-frame points of ``frame``'s pixels with a reading, ``N x 3`` ``float64``,
    computed by the Rust core (``limp-perception``).

    Pixels ``(u, v)`` with ``u % stride == 0`` and ``v % stride == 0`` are used, in
    row-major order (row ``v``, then column ``u``). Raises ``PerceptionError`` for a
    zero stride, negative or infinite depth, or a pose that is not rigid.
    """
    return _native.perception_back_project(
        np.ascontiguousarray(frame.depth, dtype=np.float32),
        np.asarray(frame.K, dtype=np.float64),
        np.asarray(frame.T_map_camera, dtype=np.float64),
        None,
        stride,
    )


def quaternion_to_matrix(q: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """The 3x3 rotation of the quaternion ``(x, y, z, w)``, normalised first; a zero or
    non-finite quaternion raises ``ValueError``."""
    x, y, z, w = (float(c) for c in np.asarray(q, dtype=np.float64).reshape(4))
    n = x * x + y * y + z * z + w * w
    if not np.isfinite(n) or n < 1e-12:
        raise ValueError(f"quaternion (x, y, z, w) = {(x, y, z, w)} is not a rotation")
    s = 2.0 / n
    return np.array(
        [
            [1 - s * (y * y + z * z), s * (x * y - z * w), s * (x * z + y * w)],
            [s * (x * y + z * w), 1 - s * (x * x + z * z), s * (y * z - x * w)],
            [s * (x * z - y * w), s * (y * z + x * w), 1 - s * (x * x + y * y)],
        ]
    )


def matrix_to_quaternion(r: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """The unit quaternion ``(x, y, z, w)`` with ``w >= 0`` of a 3x3 rotation matrix."""
    m = np.asarray(r, dtype=np.float64)[:3, :3]
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0:
        s = 2.0 * np.sqrt(trace + 1.0)
        q = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, s / 4]
    elif m[0, 0] >= m[1, 1] and m[0, 0] >= m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = [s / 4, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s]
    elif m[1, 1] >= m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = [(m[0, 1] + m[1, 0]) / s, s / 4, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = [(m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, s / 4, (m[1, 0] - m[0, 1]) / s]
    out = np.array(q, dtype=np.float64)
    out /= np.linalg.norm(out)
    return -out if out[3] < 0 else out


def pose_matrix(translation: npt.ArrayLike, quaternion: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """The 4x4 rigid transform with ``translation`` ``(x, y, z)`` and rotation
    ``quaternion`` ``(x, y, z, w)``."""
    t = np.eye(4)
    t[:3, :3] = quaternion_to_matrix(quaternion)
    t[:3, 3] = np.asarray(translation, dtype=np.float64).reshape(3)
    return t


def interpolate_pose(
    t0: npt.ArrayLike, q0: npt.ArrayLike, t1: npt.ArrayLike, q1: npt.ArrayLike, alpha: float
) -> npt.NDArray[np.float64]:
    """The 4x4 pose a fraction ``alpha`` in ``[0, 1]`` of the way from pose 0 to pose 1:
    translations ``t0, t1`` interpolated linearly, quaternions ``q0, q1`` ``(x, y, z, w)``
    by spherical linear interpolation along the shorter arc (tf2's rule)."""
    a = np.asarray(q0, dtype=np.float64) / np.linalg.norm(q0)
    b = np.asarray(q1, dtype=np.float64) / np.linalg.norm(q1)
    dot = float(a @ b)
    if dot < 0:
        b, dot = -b, -dot
    if dot > 1.0 - 1e-9:  # under 1e-4 rad apart: slerp's sin(theta) would lose digits
        q = a + alpha * (b - a)
    else:
        theta = np.arccos(min(dot, 1.0))
        q = (np.sin((1 - alpha) * theta) * a + np.sin(alpha * theta) * b) / np.sin(theta)
    trans = (1 - alpha) * np.asarray(t0, dtype=np.float64) + alpha * np.asarray(t1, np.float64)
    return pose_matrix(trans, q)
