"""The Executor protocol and its value types (limp_py/executor.py), with a tiny pure-Python
executor: a point robot stepping along the path at a fixed speed."""

from __future__ import annotations

import math
from dataclasses import FrozenInstanceError

import numpy as np
import numpy.typing as npt
import pytest

import limp_py
from limp_py.executor import (
    ARRIVED,
    DONE,
    MOVING,
    Blocked,
    ExecutionFault,
    Executor,
    Failed,
    Observation,
    Pose2,
    Progress,
    Sighting,
    SkillResult,
    Vec3,
    is_blocked,
    is_failed,
)


class PointRobot:
    """Steps `speed * period` along the path each tick; picks what is within `reach`."""

    def __init__(self, objects: dict[str, Vec3], *, speed: float = 1.0, period: float = 0.5,
                 reach: float = 1.0, walls: list[tuple[Vec3, Vec3]] | None = None) -> None:
        self.objects = dict(objects)
        self.speed, self.period, self.reach = speed, period, reach
        self.walls = walls or []
        self.time = 0.0
        self.pose: Pose2 = (0.0, 0.0, 0.0)
        self.held: str | None = None
        self.path: list[tuple[float, float]] = []
        self.faulted = False

    def observe(self) -> Observation:
        objects = [Sighting(i, self._center(i)) for i in self.objects]
        return Observation(self.time, self.pose, self.held, objects, list(self.walls))

    def _center(self, object_id: str) -> Vec3:
        if object_id == self.held:
            return (self.pose[0], self.pose[1], self.objects[object_id][2])
        return self.objects[object_id]

    def start_path(self, path: npt.ArrayLike) -> None:
        points = np.asarray(path, dtype=float)
        if points.ndim != 2 or points.shape[1] not in (2, 3) or len(points) == 0:
            raise ValueError(f"path must be N x 2 or N x 3, got shape {points.shape}")
        self.path = [(float(x), float(y)) for x, y in points[:, :2]]

    def _step(self) -> Pose2 | None:
        if not self.path:
            return None
        x, y, yaw = self.pose
        budget = self.speed * self.period
        for gx, gy in self.path:
            d = math.hypot(gx - x, gy - y)
            if d <= 1e-12:
                continue
            yaw = math.atan2(gy - y, gx - x)
            if d >= budget:
                return (x + budget * math.cos(yaw), y + budget * math.sin(yaw), yaw)
            budget -= d
            x, y = gx, gy
        return (x, y, yaw)

    def next_pose(self) -> Pose2 | None:
        return self._step()

    def tick(self) -> Progress:
        if self.faulted:
            raise ExecutionFault("e-stop asserted")
        nxt = self._step()
        self.time += self.period
        if nxt is None:
            return ARRIVED
        for lo, hi in self.walls:
            if lo[0] <= nxt[0] <= hi[0] and lo[1] <= nxt[1] <= hi[1]:
                self.path = []
                return Blocked(f"a box at ({lo[0]:.1f}, {lo[1]:.1f})")
        self.pose = nxt
        while self.path and math.hypot(self.path[0][0] - nxt[0], self.path[0][1] - nxt[1]) < 1e-9:
            self.path.pop(0)
        return MOVING if self.path else ARRIVED

    def stop(self) -> None:
        self.path = []

    def pick(self, object_id: str) -> SkillResult:
        if object_id not in self.objects:
            return Failed(f"unknown object {object_id!r}")
        ox, oy, _ = self.objects[object_id]
        if math.hypot(ox - self.pose[0], oy - self.pose[1]) > self.reach:
            return Failed(f"{object_id} is out of reach")
        self.held = object_id
        return DONE

    def release(self, object_id: str, place_id: str) -> SkillResult:
        if self.held != object_id:
            return Failed(f"not holding {object_id}")
        self.objects[object_id] = self.objects[place_id]
        self.held = None
        return DONE


def run_path(robot: Executor, path: list[tuple[float, float]], max_ticks: int = 100) -> Progress:
    robot.start_path(np.array(path))
    for _ in range(max_ticks):
        assert robot.next_pose() is not None
        progress = robot.tick()
        if progress != MOVING:
            return progress
    raise AssertionError("did not arrive")


def test_point_robot_is_an_executor() -> None:
    robot = PointRobot({"mug": (2.0, 0.0, 0.8)})
    assert isinstance(robot, Executor)
    assert isinstance(robot, limp_py.Executor)
    assert not isinstance(object(), Executor)


def test_a_class_missing_a_method_is_not_an_executor() -> None:
    class NoRelease:
        def observe(self) -> Observation:
            raise NotImplementedError

        def start_path(self, path: npt.ArrayLike) -> None: ...

        def next_pose(self) -> Pose2 | None:
            return None

        def tick(self) -> Progress:
            return ARRIVED

        def stop(self) -> None: ...

        def pick(self, object_id: str) -> SkillResult:
            return DONE

    assert not isinstance(NoRelease(), Executor)


def test_point_robot_follows_a_path_picks_and_releases() -> None:
    robot = PointRobot({"mug": (2.0, 0.0, 0.8), "table": (2.0, 2.0, 0.7)})
    assert robot.next_pose() is None
    assert run_path(robot, [(0.0, 0.0), (2.0, 0.0)]) == ARRIVED
    assert robot.observe().pose == pytest.approx((2.0, 0.0, 0.0))
    assert robot.pick("mug") == DONE
    assert robot.observe().held == "mug"
    assert run_path(robot, [(2.0, 0.0), (2.0, 1.5)]) == ARRIVED
    assert robot.release("mug", "table") == DONE
    obs = robot.observe()
    assert obs.held is None
    seen = obs.sighting("mug")
    assert seen is not None and seen.center == (2.0, 2.0, 0.7)
    assert robot.release("mug", "table") == Failed("not holding mug")


def test_blocked_and_failed_are_outcomes_and_faults_raise() -> None:
    wall = ((0.9, -1.0, 0.0), (1.1, 1.0, 2.0))
    robot = PointRobot({"mug": (5.0, 0.0, 0.8)}, walls=[wall])
    progress = run_path(robot, [(0.0, 0.0), (3.0, 0.0)])
    assert is_blocked(progress)
    assert isinstance(progress, Blocked) and "box" in progress.reason
    assert robot.next_pose() is None
    result = robot.pick("mug")
    assert is_failed(result) and not is_failed(DONE)
    assert robot.observe().obstacles == [wall]
    robot.faulted = True
    robot.start_path(np.array([[0.5, 0.0, 0.0], [0.0, 0.0, 0.0]]))  # N x 3: z ignored
    with pytest.raises(ExecutionFault, match="e-stop"):
        robot.tick()


def test_value_types() -> None:
    assert (MOVING, ARRIVED, DONE) == ("moving", "arrived", "done")
    assert Blocked("door") == Blocked("door") and Blocked("door") != Failed("door")
    assert hash(Failed("x")) == hash(Failed("x"))
    with pytest.raises(FrozenInstanceError):
        Blocked("door").reason = "other"  # type: ignore[misc]
    s = Sighting("mug", np.array([1, 2, 3]))  # type: ignore[arg-type]
    assert s.center == (1.0, 2.0, 3.0) and all(type(c) is float for c in s.center)
    with pytest.raises(ValueError, match="centre of 'mug'"):
        Sighting("mug", (1.0, 2.0))  # type: ignore[arg-type]
    obs = Observation(1, (0, 0, 0.5))  # type: ignore[arg-type]
    assert obs.time == 1.0 and obs.pose == (0.0, 0.0, 0.5)
    assert obs.held is None and obs.objects == [] and obs.obstacles == []
    assert obs.sighting("mug") is None
    with pytest.raises(ValueError, match="pose"):
        Observation(0.0, (0.0, 0.0))  # type: ignore[arg-type]


def test_execution_fault_is_a_limp_error() -> None:
    assert issubclass(ExecutionFault, limp_py.LimpError)
    assert limp_py.ExecutionFault is ExecutionFault
