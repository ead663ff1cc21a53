"""What limp needs of a robot to carry out a plan, on the Python side.

The mirror of the Rust trait ``limp_execute::Executor`` (crates/execute/src/executor.rs):
the runtime monitor drives any object with these seven methods, one control tick at a
time, through pyo3. An executor follows a path tick by tick, says where it will be after
the next tick, picks, releases, and reports what it observes.

All positions are in the scene's map frame, metres; angles are radians; times are seconds
since the executor started.

Progress and skill results are plain values the Rust side can read without importing
this module's classes by name::

    tick()    -> "moving" | "arrived" | Blocked(reason)
    pick()    -> "done" | Failed(reason)
    release() -> "done" | Failed(reason)

A fault the robot cannot go on after (an e-stop, a lost lease, a refused command, a
dropped connection) is raised as :class:`ExecutionFault` (the Spot driver raises its
subclass :class:`limp_py.spot.SpotFault`); ``Blocked`` and ``Failed`` are outcomes the
monitor recovers from (replan, try again).

>>> from limp_py.executor import ARRIVED, Blocked, is_blocked
>>> Blocked("a box in the corridor").reason
'a box in the corridor'
>>> is_blocked(Blocked("door closed")), is_blocked(ARRIVED)
(True, False)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Final, Literal, Protocol, TypeAlias, Union, runtime_checkable

from limp_py._native import LimpError

if TYPE_CHECKING:
    import numpy as np
    import numpy.typing as npt

__all__ = [
    "ARRIVED",
    "DONE",
    "MOVING",
    "Aabb",
    "Blocked",
    "ExecutionFault",
    "Executor",
    "Failed",
    "Observation",
    "Pose2",
    "Progress",
    "Sighting",
    "SkillResult",
    "Vec3",
    "is_blocked",
    "is_failed",
]

#: Following the path: still on the way.
MOVING: Final = "moving"
#: At the path's end (within the executor's tolerance), stopped.
ARRIVED: Final = "arrived"
#: A skill succeeded: the object is held (pick) or rests at the place (release).
DONE: Final = "done"

#: ``(x, y, yaw)``: the base's planar pose in the map frame.
Pose2: TypeAlias = tuple[float, float, float]
#: ``(x, y, z)`` in the map frame.
Vec3: TypeAlias = tuple[float, float, float]
#: ``((xmin, ymin, zmin), (xmax, ymax, zmax))``: an axis-aligned box in the map frame.
Aabb: TypeAlias = tuple[Vec3, Vec3]


def _vec3(value: Any, what: str) -> Vec3:
    try:
        items = [float(c) for c in value]
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{what} must be three numbers (x, y, z), got {value!r}") from exc
    if len(items) != 3:
        raise ValueError(f"{what} must be three numbers (x, y, z), got {value!r}")
    return (items[0], items[1], items[2])


@dataclass(frozen=True)
class Sighting:
    """An object where the robot sees it: a scene object id and its box centre."""

    id: str
    center: Vec3

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _vec3(self.center, f"the centre of {self.id!r}"))


@dataclass(frozen=True)
class Blocked:
    """The way ahead is blocked; the robot stopped. The monitor may replan."""

    reason: str


@dataclass(frozen=True)
class Failed:
    """A skill did not succeed; the robot may try again or replan."""

    reason: str


#: How following the current path goes after a tick.
Progress: TypeAlias = Union[Literal["moving", "arrived"], Blocked]
#: How a skill went.
SkillResult: TypeAlias = Union[Literal["done"], Failed]


def is_blocked(progress: Progress) -> bool:
    """Whether a tick's progress is :class:`Blocked`."""
    return isinstance(progress, Blocked)


def is_failed(result: SkillResult) -> bool:
    """Whether a skill's result is :class:`Failed`."""
    return isinstance(result, Failed)


@dataclass
class Observation:
    """What the robot observes at one instant.

    ``time``: seconds since the executor started; ``pose``: the localised base pose
    ``(x, y, yaw)``; ``held``: the object in the gripper, if any; ``objects``: the objects
    seen now (those out of sensing range are not reported); ``obstacles``: boxes seen now
    that the scene does not have (a closed door, a box in a corridor).
    """

    time: float
    pose: Pose2
    held: str | None = None
    objects: list[Sighting] = field(default_factory=list)
    obstacles: list[Aabb] = field(default_factory=list)

    def __post_init__(self) -> None:
        try:
            x, y, yaw = self.pose
            self.pose = (float(x), float(y), float(yaw))
        except (TypeError, ValueError) as exc:
            raise ValueError(f"pose must be (x, y, yaw), got {self.pose!r}") from exc
        self.time = float(self.time)
        self.objects = list(self.objects)
        self.obstacles = [
            (_vec3(lo, "an obstacle's min corner"), _vec3(hi, "an obstacle's max corner"))
            for lo, hi in self.obstacles
        ]

    def sighting(self, object_id: str) -> Sighting | None:
        """The sighting of ``object_id``, if it is seen now."""
        return next((s for s in self.objects if s.id == object_id), None)


class ExecutionFault(LimpError):
    """A fault the robot cannot go on after: an e-stop, a lost lease, a refused command, a
    dropped connection. The monitor stops the run (the Rust side's ``Fault``)."""


@runtime_checkable
class Executor(Protocol):
    """A robot that carries out plans, driven tick by tick by the runtime monitor.

    Every method may raise :class:`ExecutionFault`.
    """

    def observe(self) -> Observation:
        """What the robot observes now."""
        ...

    def start_path(self, path: npt.ArrayLike | np.ndarray) -> None:
        """Starts following ``path`` (N x 2, or N x 3 with z ignored: map-frame points, the
        current position first) from the current pose; replaces any path being followed."""
        ...

    def next_pose(self) -> Pose2 | None:
        """Where the base will be after the next tick if nothing intervenes (``None`` when
        not following a path). The monitor checks it before letting the tick happen."""
        ...

    def tick(self) -> Progress:
        """Advances one control tick along the current path."""
        ...

    def stop(self) -> None:
        """Stops the base where it is and drops the current path."""
        ...

    def pick(self, object_id: str) -> SkillResult:
        """Grasps the object ``object_id`` (a scene id), which must be within reach."""
        ...

    def release(self, object_id: str, place_id: str) -> SkillResult:
        """Puts the held object ``object_id`` on or in ``place_id`` (scene ids), within
        reach."""
        ...
