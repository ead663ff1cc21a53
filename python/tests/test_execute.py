"""`limp_py.execute`: a plan carried out under the runtime monitor, on the Rust simulator
and on a Python executor (a point robot written here), with the same monitor."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import limp_py
from limp_py.executor import ARRIVED, DONE, MOVING, Blocked, ExecutionFault, Failed, Observation, Sighting

from conftest import SCENES

DELIVER = "F(near[sprite_can] & F(pick[sprite_can] & F(near[sink] & F release[sprite_can, sink])))"


@pytest.fixture(scope="module")
def kitchen() -> limp_py.Scene:
    return limp_py.Scene.from_spec(SCENES / "kitchen_lounge.json")


@pytest.fixture(scope="module")
def deliver(kitchen: limp_py.Scene) -> limp_py.Plan:
    return limp_py.plan(kitchen, formula=DELIVER)


def test_the_simulator_delivers_with_a_grasp_that_fails_twice(kitchen: limp_py.Scene,
                                                              deliver: limp_py.Plan) -> None:
    events = json.dumps({"format": "limp-sim-events/1",
                         "events": [{"at": 0, "fail_grasp": {"id": "sprite_1", "times": 2}}]})
    sim = limp_py.SimExecutor(kitchen, events, seed=3)
    run = limp_py.execute(deliver, kitchen, sim)
    assert run.outcome == "completed", run.events
    assert run.verified and run.violation is None
    fails = [e for e in run.events if e["kind"] == "skill" and e["outcome"].startswith("failed")]
    assert len(fails) == 2
    # Independently: the can rests on the sink, and the true trace is continuous.
    can, sink = sim.object_position("sprite_1"), sim.object_position("sink_1")
    assert can is not None and sink is not None
    assert math.dist(can[:2], sink[:2]) < 0.5
    poses = sim.trace()["poses"]
    steps = [math.dist((a["pose"]["x"], a["pose"]["y"]), (b["pose"]["x"], b["pose"]["y"]))
             for a, b in zip(poses, poses[1:])]
    assert max(steps) <= 1.0 * 0.05 + 1e-9


class PointRobot:
    """Walks the commanded path 5 cm per tick; objects are where the scene has them."""

    def __init__(self, scene: limp_py.Scene, fail_picks: int = 0) -> None:
        self.objects = {o["id"]: tuple(o["center"]) for o in scene.to_spec()["objects"]}
        x, y = scene.robot_start[:2]
        self.pose = np.array([x, y], dtype=float)
        self.path: list[np.ndarray] = []
        self.time = 0.0
        self.held: str | None = None
        self.fail_picks = fail_picks
        self.calls: list[str] = []

    def observe(self) -> Observation:
        seen = [Sighting(i, c) for i, c in self.objects.items()]
        return Observation(self.time, (float(self.pose[0]), float(self.pose[1]), 0.0), self.held, seen)

    def start_path(self, path: np.ndarray) -> None:
        self.calls.append("start_path")
        assert path.ndim == 2 and path.shape[1] == 2
        self.path = [p for p in np.asarray(path, dtype=float) if np.linalg.norm(p - self.pose) > 1e-9]

    def _next(self) -> np.ndarray | None:
        if not self.path:
            return None
        d = self.path[0] - self.pose
        n = float(np.linalg.norm(d))
        return self.path[0] if n <= 0.05 else self.pose + d / n * 0.05

    def next_pose(self) -> tuple[float, float, float] | None:
        p = self._next()
        return None if p is None else (float(p[0]), float(p[1]), 0.0)

    def tick(self) -> str | Blocked:
        self.time += 0.05
        p = self._next()
        if p is None:
            return ARRIVED
        self.pose = p
        if self.held:
            z = self.objects[self.held][2]
            self.objects[self.held] = (float(p[0]), float(p[1]), z)
        if np.linalg.norm(self.path[0] - p) < 1e-9:
            self.path.pop(0)
        return MOVING if self.path else ARRIVED

    def stop(self) -> None:
        self.path = []

    def pick(self, object_id: str) -> str | Failed:
        self.calls.append(f"pick {object_id}")
        if self.fail_picks:
            self.fail_picks -= 1
            return Failed("slipped")
        self.held = object_id
        return DONE

    def release(self, object_id: str, place_id: str) -> str | Failed:
        self.calls.append(f"release {object_id} {place_id}")
        self.objects[object_id] = self.objects[place_id]
        self.held = None
        return DONE


def test_a_python_executor_is_driven_by_the_same_monitor(kitchen: limp_py.Scene,
                                                          deliver: limp_py.Plan) -> None:
    robot = PointRobot(kitchen, fail_picks=1)
    assert isinstance(robot, limp_py.Executor)
    run = limp_py.execute(deliver, kitchen, robot)
    assert run.outcome == "completed", run.events
    assert run.verified
    assert robot.calls.count("pick sprite_1") == 2
    assert "release sprite_1 sink_1" in robot.calls
    assert math.dist(robot.objects["sprite_1"][:2], robot.objects["sink_1"][:2]) < 1e-9


def test_faults_stop_the_run_and_other_errors_propagate(kitchen: limp_py.Scene,
                                                        deliver: limp_py.Plan) -> None:
    class Faulty(PointRobot):
        def tick(self) -> str | Blocked:
            if self.time > 1.0:
                raise ExecutionFault("e-stop pressed")
            return super().tick()

    run = limp_py.execute(deliver, kitchen, Faulty(kitchen))
    assert run.outcome == "fault" and "e-stop pressed" in (run.reason or "")
    assert not run.verified

    class Buggy(PointRobot):
        def pick(self, object_id: str) -> str | Failed:
            raise ZeroDivisionError("a bug in the driver")

    with pytest.raises(ZeroDivisionError):
        limp_py.execute(deliver, kitchen, Buggy(kitchen))


def test_open_loop_ends_at_the_first_failure_and_bad_events_are_refused(
        kitchen: limp_py.Scene, deliver: limp_py.Plan) -> None:
    run = limp_py.execute(deliver, kitchen, PointRobot(kitchen, fail_picks=5), monitor=False)
    assert run.outcome == "gave_up" and "not monitored" in (run.reason or "")
    with pytest.raises(ValueError, match="mug_9"):
        limp_py.SimExecutor(kitchen, json.dumps({"format": "limp-sim-events/1", "events": [
            {"at": 1, "move_object": {"id": "mug_9", "to": [1, 1, 0.5]}}]}))
    home = limp_py.Scene.from_spec(SCENES / "home.json")
    with pytest.raises(limp_py.PlanError, match="kitchen_lounge"):
        limp_py.execute(deliver, home, limp_py.SimExecutor(home))
