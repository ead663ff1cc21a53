"""The Spot driver (limp_py/spot.py) against a fake Spot on loopback gRPC.

The fake serves the robot's services that the SDK's clients call (auth, directory, time
sync, lease, e-stop, power, robot state, robot command, manipulation API) on one
insecure port of 127.0.0.1, with `grpc.server`, as Boston Dynamics' own client tests do.
The one change to the SDK is test-only: `Robot.ensure_secure_channel` is patched to give
an insecure channel to that port, so `SpotExecutor.connect` runs the real SDK path
(authenticate, directory lookups, time sync, lease keep-alive, command time conversion).
The fake keeps the robot's state (the base moves along the commanded trajectory in real
time) and records every request. Skipped when bosdyn-client is not installed.
"""

from __future__ import annotations

import math
import threading
import time
from collections import Counter
from collections.abc import Iterator
from concurrent import futures
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pytest

pytest.importorskip(
    "bosdyn.client",
    reason="bosdyn-client is not installed; pip install 'limp-py[spot]' to test the Spot driver",
)

import grpc  # noqa: E402
from bosdyn.api import (  # noqa: E402
    arm_command_pb2,
    auth_pb2,
    auth_service_pb2_grpc,
    basic_command_pb2,
    directory_pb2,
    directory_service_pb2_grpc,
    estop_pb2,
    estop_service_pb2_grpc,
    geometry_pb2,
    header_pb2,
    lease_pb2,
    lease_service_pb2_grpc,
    manipulation_api_pb2,
    manipulation_api_service_pb2_grpc,
    power_pb2,
    power_service_pb2_grpc,
    robot_command_pb2,
    robot_command_service_pb2_grpc,
    robot_state_pb2,
    robot_state_service_pb2_grpc,
    time_sync_pb2,
    time_sync_service_pb2_grpc,
)
from bosdyn.api.spot import robot_command_pb2 as spot_command_pb2  # noqa: E402
from bosdyn.client import math_helpers  # noqa: E402
from bosdyn.client.auth import AuthClient  # noqa: E402
from bosdyn.client.directory import DirectoryClient  # noqa: E402
from bosdyn.client.estop import EstopClient  # noqa: E402
from bosdyn.client.lease import LeaseClient  # noqa: E402
from bosdyn.client.manipulation_api_client import ManipulationApiClient  # noqa: E402
from bosdyn.client.power import PowerClient  # noqa: E402
from bosdyn.client.robot import Robot  # noqa: E402
from bosdyn.client.robot_command import RobotCommandClient  # noqa: E402
from bosdyn.client.robot_state import RobotStateClient  # noqa: E402
from bosdyn.client.time_sync import TimeSyncClient  # noqa: E402
from bosdyn.util import duration_to_seconds, timestamp_to_sec  # noqa: E402

from limp_py.executor import ARRIVED, DONE, MOVING, Blocked, Executor, Failed  # noqa: E402
from limp_py.spot import SpotExecutor, SpotFault, plan_trajectory  # noqa: E402

_FB = basic_command_pb2.RobotCommandFeedbackStatus
_SE2 = basic_command_pb2.SE2TrajectoryCommand.Feedback
_RC = robot_command_pb2.RobotCommandResponse
_MANIP = manipulation_api_pb2.ManipulationFeedbackState
_SERVICES = [AuthClient, DirectoryClient, TimeSyncClient, LeaseClient, EstopClient, PowerClient,
             RobotStateClient, RobotCommandClient, ManipulationApiClient]


def _wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


def _compose(a: tuple[float, float, float], b: tuple[float, float, float]) -> tuple[float, float, float]:
    """SE2 a * b."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], _wrap(a[2] + b[2]))


def _inverse(a: tuple[float, float, float]) -> tuple[float, float, float]:
    c, s = math.cos(a[2]), math.sin(a[2])
    return (-c * a[0] - s * a[1], s * a[0] - c * a[1], -a[2])


@dataclass
class Cmd:
    """A robot command the fake received."""

    kind: str
    request: robot_command_pb2.RobotCommand
    received: float
    accepted: bool
    id: int = 0
    overridden: bool = False
    end_time: float | None = None
    knots: list[tuple[float, float, float, float]] = field(default_factory=list)  # t, x, y, yaw


class FakeSpot:
    """The robot's state and every request it received (thread-safe)."""

    def __init__(self) -> None:
        self.lock = threading.RLock()
        self.commands: list[Cmd] = []
        self.feedback_polls: Counter[str] = Counter()
        self.manipulation: list[manipulation_api_pb2.ManipulationApiRequest] = []
        self.manip_polls = 0
        self.lease_ops: list[str] = []
        self.power_requests: list[int] = []
        self.logins: list[tuple[str, str]] = []
        self.authorities: list[str] = []
        self.pose = (0.0, 0.0, 0.0)  # odom_tform_body when not moving
        self.vision_from_odom = (0.0, 0.0, 0.0)
        self.motion: Cmd | None = None
        self.estop_level = estop_pb2.ESTOP_LEVEL_NONE
        self.motors_on = False
        self.lease_seq = 0
        self.lease_revoked = False
        self.refuse: dict[str, int] = {}  # command kind -> RobotCommandResponse status
        self.block_after: float | None = None  # s into a trajectory: stop, goal blocked
        self.grasp_outcomes: list[int] = []  # per grasp request; default success
        self.skill_duration = 0.1
        self.services = list(_SERVICES)  # those the directory lists
        self.holding = False
        self._ids = 0
        self._manip: dict[int, tuple[float, int]] = {}

    # ---------------------------------------------------------------- helpers

    def kinds(self, accepted_only: bool = False) -> list[str]:
        with self.lock:
            return [c.kind for c in self.commands if c.accepted or not accepted_only]

    def trajectories(self) -> list[Cmd]:
        with self.lock:
            return [c for c in self.commands if c.kind == "trajectory" and c.accepted]

    def pose_at(self, t: float) -> tuple[float, float, float]:
        m = self.motion
        if m is None:
            return self.pose
        if self.block_after is not None:
            t = min(t, m.received + self.block_after)
        knots = m.knots
        if t >= knots[-1][0]:
            return (knots[-1][1], knots[-1][2], _wrap(knots[-1][3]))
        for (t0, x0, y0, h0), (t1, x1, y1, h1) in zip(knots, knots[1:]):
            if t0 <= t < t1:
                f = (t - t0) / (t1 - t0)
                return (x0 + f * (x1 - x0), y0 + f * (y1 - y0), _wrap(h0 + f * (h1 - h0)))
        return (knots[0][1], knots[0][2], _wrap(knots[0][3]))

    def freeze(self) -> None:
        with self.lock:
            self.pose = self.pose_at(time.time())
            if self.motion is not None:
                self.motion.overridden = True
            self.motion = None

    def revoke_lease(self) -> None:
        """Another client (the tablet) takes the lease: the robot stops obeying us."""
        with self.lock:
            self.lease_revoked = True
            self.freeze()
            for c in self.commands:
                c.overridden = True

    def assert_estop(self) -> None:
        with self.lock:
            self.freeze()
            self.estop_level = estop_pb2.ESTOP_LEVEL_CUT
            self.motors_on = False

    def odom_from_vision(self) -> tuple[float, float, float]:
        return _inverse(self.vision_from_odom)

    @staticmethod
    def header(response: Any, request: Any, received: float) -> None:
        response.header.request_header.CopyFrom(request.header)
        response.header.request_received_timestamp.FromNanoseconds(int(received * 1e9))
        response.header.response_timestamp.FromNanoseconds(time.time_ns())
        response.header.error.code = header_pb2.CommonError.CODE_OK

    def lease_result(self, lease: lease_pb2.Lease) -> lease_pb2.LeaseUseResult:
        result = lease_pb2.LeaseUseResult(attempted_lease=lease)
        ok = (not self.lease_revoked and lease.resource == "body"
              and list(lease.sequence)[:1] == [self.lease_seq])
        if ok:
            result.status = lease_pb2.LeaseUseResult.STATUS_OK
        else:  # the tablet holds a newer lease
            result.status = lease_pb2.LeaseUseResult.STATUS_OLDER
            result.latest_known_lease.CopyFrom(lease_pb2.Lease(
                resource="body", epoch="fake-epoch", sequence=[self.lease_seq + 1]))
            result.owner.client_name = "tablet"
        return result

    def current_lease(self) -> lease_pb2.Lease:
        return lease_pb2.Lease(resource="body", epoch="fake-epoch", sequence=[self.lease_seq],
                               client_names=["limp"])

    # ---------------------------------------------------------------- services

    def get_auth_token(self, request: Any, received: float) -> Any:
        self.logins.append((request.username, request.password))
        status = auth_pb2.GetAuthTokenResponse
        response = status(status=status.STATUS_OK if request.password == "secret"
                          else status.STATUS_INVALID_LOGIN, token="fake-token")
        self.header(response, request, received)
        return response

    def entries(self) -> list[directory_pb2.ServiceEntry]:
        return [directory_pb2.ServiceEntry(name=c.default_service_name, type=c.service_type,
                                           authority=f"{c.default_service_name}.spot.robot")
                for c in self.services]

    def list_service_entries(self, request: Any, received: float) -> Any:
        response = directory_pb2.ListServiceEntriesResponse(service_entries=self.entries())
        self.header(response, request, received)
        return response

    def get_service_entry(self, request: Any, received: float) -> Any:
        response = directory_pb2.GetServiceEntryResponse(
            status=directory_pb2.GetServiceEntryResponse.STATUS_OK)
        for e in self.entries():
            if e.name == request.service_name:
                response.service_entry.CopyFrom(e)
        self.header(response, request, received)
        return response

    def time_sync_update(self, request: Any, received: float) -> Any:
        response = time_sync_pb2.TimeSyncUpdateResponse(clock_identifier="fake-clock")
        response.state.status = time_sync_pb2.TimeSyncState.STATUS_OK
        response.state.best_estimate.round_trip_time.FromNanoseconds(100_000)
        response.state.best_estimate.clock_skew.FromNanoseconds(0)
        self.header(response, request, received)
        return response

    def take_lease(self, request: Any, received: float) -> Any:
        with self.lock:
            self.lease_ops.append("take")
            self.lease_seq += 1
            self.lease_revoked = False
            response = lease_pb2.TakeLeaseResponse(status=lease_pb2.TakeLeaseResponse.STATUS_OK,
                                                   lease=self.current_lease())
            self.header(response, request, received)
            return response

    def acquire_lease(self, request: Any, received: float) -> Any:
        with self.lock:
            self.lease_ops.append("acquire")
            self.lease_seq += 1
            response = lease_pb2.AcquireLeaseResponse(
                status=lease_pb2.AcquireLeaseResponse.STATUS_OK, lease=self.current_lease())
            self.header(response, request, received)
            return response

    def retain_lease(self, request: Any, received: float) -> Any:
        with self.lock:
            self.lease_ops.append("retain")
            response = lease_pb2.RetainLeaseResponse(lease_use_result=self.lease_result(request.lease))
            self.header(response, request, received)
            return response

    def return_lease(self, request: Any, received: float) -> Any:
        with self.lock:
            self.lease_ops.append("return")
            response = lease_pb2.ReturnLeaseResponse(status=lease_pb2.ReturnLeaseResponse.STATUS_OK)
            self.header(response, request, received)
            return response

    def get_estop_system_status(self, request: Any, received: float) -> Any:
        response = estop_pb2.GetEstopSystemStatusResponse()
        response.status.stop_level = self.estop_level
        self.header(response, request, received)
        return response

    def power_command(self, request: Any, received: float) -> Any:
        with self.lock:
            self.power_requests.append(request.request)
            response = power_pb2.PowerCommandResponse(lease_use_result=self.lease_result(request.lease))
            if self.estop_level != estop_pb2.ESTOP_LEVEL_NONE:
                response.status = power_pb2.STATUS_ESTOPPED
            else:
                self.motors_on = request.request == power_pb2.PowerCommandRequest.REQUEST_ON_MOTORS
                response.status = power_pb2.STATUS_SUCCESS
            self.header(response, request, received)
            return response

    def get_robot_state(self, request: Any, received: float) -> Any:
        with self.lock:
            now = time.time()
            odom_tform_body = self.pose_at(now)
            vision_tform_body = _compose(self.vision_from_odom, odom_tform_body)
            state = robot_state_pb2.RobotState()
            state.power_state.motor_power_state = (robot_state_pb2.PowerState.STATE_ON if self.motors_on
                                                   else robot_state_pb2.PowerState.STATE_OFF)
            estopped = self.estop_level != estop_pb2.ESTOP_LEVEL_NONE
            state.estop_states.add(
                name="hardware_estop", type=robot_state_pb2.EStopState.TYPE_HARDWARE,
                state=(robot_state_pb2.EStopState.STATE_ESTOPPED if estopped
                       else robot_state_pb2.EStopState.STATE_NOT_ESTOPPED))
            snapshot = state.kinematic_state.transforms_snapshot
            snapshot.child_to_parent_edge_map["body"].parent_tform_child.rotation.w = 1.0
            for name, world_tform_body in (("odom", odom_tform_body), ("vision", vision_tform_body)):
                x, y, yaw = _inverse(world_tform_body)  # body_tform_world
                edge = snapshot.child_to_parent_edge_map[name]
                edge.parent_frame_name = "body"
                se3 = math_helpers.SE2Pose(x, y, yaw).get_closest_se3_transform()
                edge.parent_tform_child.CopyFrom(se3.to_proto())
            state.manipulator_state.is_gripper_holding_item = self.holding
            response = robot_state_pb2.RobotStateResponse(robot_state=state)
            self.header(response, request, received)
            return response

    @staticmethod
    def classify(command: robot_command_pb2.RobotCommand) -> str:
        if command.HasField("full_body_command"):
            body = command.full_body_command
            return ("stop" if body.HasField("stop_request") else
                    "safe_power_off" if body.HasField("safe_power_off_request") else "full_body")
        sync = command.synchronized_command
        if sync.HasField("mobility_command"):
            mobility = sync.mobility_command
            return ("trajectory" if mobility.HasField("se2_trajectory_request") else
                    "stand" if mobility.HasField("stand_request") else "mobility")
        if sync.HasField("arm_command"):
            arm = sync.arm_command
            if arm.HasField("arm_cartesian_command"):
                return "arm_pose"
            if arm.HasField("named_arm_position_command"):
                named = arm_command_pb2.NamedArmPositionsCommand
                return {named.POSITIONS_STOW: "stow", named.POSITIONS_CARRY: "carry"}.get(
                    arm.named_arm_position_command.position, "arm")
        if sync.HasField("gripper_command"):
            points = sync.gripper_command.claw_gripper_command.trajectory.points
            return "gripper_open" if points and points[0].point < -0.1 else "gripper_close"
        return "unknown"

    def robot_command(self, request: Any, received: float) -> Any:
        with self.lock:
            kind = self.classify(request.command)
            cmd = Cmd(kind, request.command, received, accepted=False)
            self.commands.append(cmd)
            response = robot_command_pb2.RobotCommandResponse(
                lease_use_result=self.lease_result(request.lease))
            self.header(response, request, received)
            if response.lease_use_result.status != lease_pb2.LeaseUseResult.STATUS_OK:
                response.status = _RC.STATUS_UNKNOWN
                return response
            if kind in self.refuse:
                response.status = self.refuse[kind]
                response.message = "refused by the fake"
                return response
            if not self.motors_on and kind not in ("stop", "safe_power_off"):
                response.status = _RC.STATUS_NOT_POWERED_ON
                return response
            self._ids += 1
            cmd.id, cmd.accepted = self._ids, True
            if kind in ("trajectory", "stop", "stand", "safe_power_off"):
                self.freeze()
            if kind == "trajectory":
                traj_req = request.command.synchronized_command.mobility_command.se2_trajectory_request
                end = traj_req.end_time
                cmd.end_time = timestamp_to_sec(end) if end.seconds else None
                to_odom = (self.odom_from_vision() if traj_req.se2_frame_name == "vision"
                           else (0.0, 0.0, 0.0))
                ref = timestamp_to_sec(traj_req.trajectory.reference_time)
                knots = [(received, *self.pose)]
                for p in traj_req.trajectory.points:
                    x, y, h = _compose(to_odom, (p.pose.position.x, p.pose.position.y, p.pose.angle))
                    t = max(ref + duration_to_seconds(p.time_since_reference), knots[-1][0] + 1e-6)
                    prev = knots[-1][3]
                    knots.append((t, x, y, prev + _wrap(h - prev)))
                cmd.knots = knots
                self.motion = cmd
            elif kind == "safe_power_off":
                self.motors_on = False
            elif kind == "gripper_open":
                self.holding = False
            response.status = _RC.STATUS_OK
            response.robot_command_id = cmd.id
            return response

    def robot_command_feedback(self, request: Any, received: float) -> Any:
        with self.lock:
            now = time.time()
            cmd = next(c for c in self.commands if c.id == request.robot_command_id and c.accepted)
            self.feedback_polls[cmd.kind] += 1
            response = robot_command_pb2.RobotCommandFeedbackResponse()
            self.header(response, request, received)
            sync = response.feedback.synchronized_feedback
            done = now >= cmd.received + self.skill_duration
            if cmd.kind == "trajectory":
                mobility = sync.mobility_command_feedback
                traj = mobility.se2_trajectory_feedback
                mobility.status = _FB.STATUS_PROCESSING
                blocked = (self.block_after is not None
                           and now >= cmd.received + self.block_after)
                if cmd.overridden:
                    mobility.status = _FB.STATUS_COMMAND_OVERRIDDEN
                elif blocked:
                    traj.status = _SE2.STATUS_STOPPED
                    traj.final_goal_status = _SE2.FINAL_GOAL_STATUS_BLOCKED
                    traj.body_movement_status = _SE2.BODY_STATUS_SETTLED
                elif now >= cmd.knots[-1][0]:
                    traj.status = _SE2.STATUS_STOPPED
                    traj.final_goal_status = _SE2.FINAL_GOAL_STATUS_ACHIEVABLE
                    traj.body_movement_status = _SE2.BODY_STATUS_SETTLED
                elif cmd.end_time is not None and now > cmd.end_time:
                    mobility.status = _FB.STATUS_COMMAND_TIMED_OUT
                else:
                    traj.status = _SE2.STATUS_IN_PROGRESS
                    traj.final_goal_status = _SE2.FINAL_GOAL_STATUS_IN_PROGRESS
                    traj.body_movement_status = _SE2.BODY_STATUS_MOVING
            elif cmd.kind == "stand":
                sync.mobility_command_feedback.status = _FB.STATUS_PROCESSING
                stand = sync.mobility_command_feedback.stand_feedback
                stand.status = basic_command_pb2.StandCommand.Feedback.STATUS_IS_STANDING
            elif cmd.kind in ("stop", "safe_power_off", "full_body"):
                response.feedback.full_body_feedback.status = _FB.STATUS_PROCESSING
            elif cmd.kind == "arm_pose":
                arm = sync.arm_command_feedback
                arm.status = _FB.STATUS_PROCESSING
                status = arm_command_pb2.ArmCartesianCommand.Feedback
                arm.arm_cartesian_feedback.status = (status.STATUS_TRAJECTORY_COMPLETE if done
                                                     else status.STATUS_IN_PROGRESS)
            elif cmd.kind in ("stow", "carry"):
                arm = sync.arm_command_feedback
                arm.status = _FB.STATUS_PROCESSING
                named = arm_command_pb2.NamedArmPositionsCommand.Feedback
                arm.named_arm_position_feedback.status = (named.STATUS_COMPLETE if done
                                                          else named.STATUS_IN_PROGRESS)
            elif cmd.kind.startswith("gripper"):
                gripper = sync.gripper_command_feedback
                gripper.status = _FB.STATUS_PROCESSING
                claw = gripper.claw_gripper_feedback
                claw.status = claw.STATUS_AT_GOAL if done else claw.STATUS_IN_PROGRESS
            return response

    def manipulation_api(self, request: Any, received: float) -> Any:
        with self.lock:
            self.manipulation.append(request)
            response = manipulation_api_pb2.ManipulationApiResponse(
                lease_use_result=self.lease_result(request.lease))
            self._ids += 1
            outcome = (self.grasp_outcomes.pop(0) if self.grasp_outcomes
                       else _MANIP.MANIP_STATE_GRASP_SUCCEEDED)
            self._manip[self._ids] = (received, outcome)
            response.manipulation_cmd_id = self._ids
            self.header(response, request, received)
            return response

    def manipulation_api_feedback(self, request: Any, received: float) -> Any:
        with self.lock:
            self.manip_polls += 1
            start, outcome = self._manip[request.manipulation_cmd_id]
            response = manipulation_api_pb2.ManipulationApiFeedbackResponse(
                manipulation_cmd_id=request.manipulation_cmd_id)
            if outcome is None or time.time() < start + self.skill_duration:
                response.current_state = _MANIP.MANIP_STATE_GRASPING_OBJECT
            else:
                response.current_state = outcome
                if outcome == _MANIP.MANIP_STATE_GRASP_SUCCEEDED:
                    self.holding = True
            self.header(response, request, received)
            return response


def _servicer(base: type, methods: dict[str, str], fake: FakeSpot) -> Any:
    """A servicer of `base` whose gRPC methods call the fake's (name -> fake method)."""

    def make(fn_name: str) -> Any:
        def method(self: Any, request: Any, context: Any) -> Any:
            return getattr(fake, fn_name)(request, time.time())
        return method

    return type(f"Fake{base.__name__}", (base,), {m: make(f) for m, f in methods.items()})()


def serve(fake: FakeSpot) -> tuple[grpc.Server, int]:
    server = grpc.server(futures.ThreadPoolExecutor(max_workers=16))
    for module, name, methods in [
        (auth_service_pb2_grpc, "AuthService", {"GetAuthToken": "get_auth_token"}),
        (directory_service_pb2_grpc, "DirectoryService",
         {"ListServiceEntries": "list_service_entries", "GetServiceEntry": "get_service_entry"}),
        (time_sync_service_pb2_grpc, "TimeSyncService", {"TimeSyncUpdate": "time_sync_update"}),
        (lease_service_pb2_grpc, "LeaseService",
         {"TakeLease": "take_lease", "AcquireLease": "acquire_lease",
          "RetainLease": "retain_lease", "ReturnLease": "return_lease"}),
        (estop_service_pb2_grpc, "EstopService",
         {"GetEstopSystemStatus": "get_estop_system_status"}),
        (power_service_pb2_grpc, "PowerService", {"PowerCommand": "power_command"}),
        (robot_state_service_pb2_grpc, "RobotStateService", {"GetRobotState": "get_robot_state"}),
        (robot_command_service_pb2_grpc, "RobotCommandService",
         {"RobotCommand": "robot_command", "RobotCommandFeedback": "robot_command_feedback"}),
        (manipulation_api_service_pb2_grpc, "ManipulationApiService",
         {"ManipulationApi": "manipulation_api",
          "ManipulationApiFeedback": "manipulation_api_feedback"}),
    ]:
        servicer = _servicer(getattr(module, f"{name}Servicer"), methods, fake)
        getattr(module, f"add_{name}Servicer_to_server")(servicer, server)
    port = server.add_insecure_port("127.0.0.1:0")
    server.start()
    return server, port


@pytest.fixture
def fake(monkeypatch: pytest.MonkeyPatch) -> Iterator[FakeSpot]:
    spot = FakeSpot()
    server, port = serve(spot)

    def loopback_channel(self: Robot, authority: str, options: Any = None) -> grpc.Channel:
        spot.authorities.append(authority)
        if authority not in self.channels_by_authority:
            self.channels_by_authority[authority] = grpc.insecure_channel(f"{self.address}:{port}")
        return self.channels_by_authority[authority]

    monkeypatch.setattr(Robot, "ensure_secure_channel", loopback_channel)
    spot.server = server  # type: ignore[attr-defined]
    yield spot
    server.stop(None)


OBJECTS = {"mug": (1.0, -1.2, 0.8), "table": (0.4, -1.4, 0.7), "far_shelf": (9.0, 9.0, 1.0)}
MAP_FROM_ODOM = (1.0, -2.0, math.pi / 2)


def connect(fake: FakeSpot, **kwargs: Any) -> SpotExecutor:
    options: dict[str, Any] = dict(
        map_from_odom=MAP_FROM_ODOM, objects=OBJECTS, tick_period=0.05, max_speed=2.0,
        max_yaw_rate=4.0, lease_retain_period=0.1, rpc_timeout=2.0, pick_timeout=2.0,
        arm_timeout=2.0, command_slack=1.0, blocked_patience=0.2)
    options.update(kwargs)
    return SpotExecutor.connect("127.0.0.1", "operator", "secret", **options)


def follow(spot: SpotExecutor, path: Any, max_ticks: int = 200) -> Any:
    spot.start_path(np.asarray(path, dtype=float))
    for _ in range(max_ticks):
        progress = spot.tick()
        if progress != MOVING:
            return progress
    raise AssertionError("the path did not end")


def map_to_odom(p: tuple[float, float]) -> tuple[float, float]:
    x, y, _ = _compose(_inverse(MAP_FROM_ODOM), (p[0], p[1], 0.0))
    return (x, y)


# ------------------------------------------------------------------------ tests


def test_connect_takes_the_lease_powers_on_stands_and_close_releases(fake: FakeSpot) -> None:
    with connect(fake) as spot:
        assert isinstance(spot, Executor)
        assert fake.logins == [("operator", "secret")]
        assert "auth.spot.robot" in fake.authorities and "api.spot.robot" in fake.authorities
        assert "robot-command.spot.robot" in fake.authorities  # resolved through the directory
        assert fake.lease_ops[0] == "take"
        assert fake.power_requests == [power_pb2.PowerCommandRequest.REQUEST_ON_MOTORS]
        assert fake.kinds() == ["stand"]
        obs = spot.observe()
        assert obs.pose == pytest.approx(MAP_FROM_ODOM)  # the robot at the odom origin
        assert obs.held is None and {s.id for s in obs.objects} == set(OBJECTS)
        time.sleep(0.3)
        assert "retain" in fake.lease_ops  # kept alive
    assert fake.kinds()[-2:] == ["stop", "safe_power_off"]
    assert fake.lease_ops[-1] == "return" and not fake.motors_on
    spot.close()  # twice is fine


def test_a_bad_login_is_reported_and_the_lease_can_be_acquired(fake: FakeSpot) -> None:
    with pytest.raises(SpotFault) as caught:
        SpotExecutor.connect("127.0.0.1", "operator", "wrong")
    assert caught.value.operation == "connect" and "InvalidLoginError" in str(caught.value)
    assert fake.lease_ops == []
    with connect(fake, take_lease=False):
        assert fake.lease_ops[0] == "acquire"


def test_start_path_sends_one_trajectory_through_the_map_frame(fake: FakeSpot) -> None:
    path = [(1.0, -2.0), (1.0, -1.0), (0.0, -1.0)]  # map frame, the robot's position first
    with connect(fake) as spot:
        progress = follow(spot, path)
        assert progress == ARRIVED
        (cmd,) = fake.trajectories()
        request = cmd.request.synchronized_command.mobility_command.se2_trajectory_request
        assert request.se2_frame_name == "odom"
        points = request.trajectory.points
        assert len(points) == 3
        for p, q in zip(points, path):
            assert (p.pose.position.x, p.pose.position.y) == pytest.approx(map_to_odom(q), abs=1e-9)
        # map +y is odom +x (map_from_odom turns by 90 degrees): heading 0, then +90 degrees
        assert [_wrap(p.pose.angle) for p in points] == pytest.approx([0.0, 0.0, math.pi / 2])
        times = [duration_to_seconds(p.time_since_reference) for p in points]
        assert times[0] == pytest.approx(0.0)
        assert times[1] == pytest.approx(1.0 / 2.0)  # 1 m at 2 m/s
        assert times[2] == pytest.approx(times[1] + max(0.5, (math.pi / 2) / 4.0))
        assert cmd.end_time is not None and cmd.end_time > cmd.received + times[-1]
        params = spot_command_pb2.MobilityParams()
        cmd.request.synchronized_command.mobility_command.params.Unpack(params)
        assert params.vel_limit.max_vel.linear.x == pytest.approx(2.0)
        assert params.vel_limit.max_vel.angular == pytest.approx(4.0)
        assert fake.feedback_polls["trajectory"] >= 10  # polled every tick until arrival
        pose = spot.observe().pose
        assert pose[:2] == pytest.approx((0.0, -1.0), abs=1e-6)
        assert pose[2] == pytest.approx(math.pi, abs=1e-6)  # facing map -x, along the last segment
        assert spot.next_pose() is None
        assert spot.tick() == ARRIVED  # nothing to follow


def test_vision_frame_and_n_by_3_paths(fake: FakeSpot) -> None:
    fake.vision_from_odom = (5.0, 1.0, 0.5)
    vision_from_map = _compose(fake.vision_from_odom, _inverse(MAP_FROM_ODOM))
    map_from_vision = _inverse(vision_from_map)
    with connect(fake, frame="vision", map_from_odom=np.array([
        [math.cos(map_from_vision[2]), -math.sin(map_from_vision[2]), 0, map_from_vision[0]],
        [math.sin(map_from_vision[2]), math.cos(map_from_vision[2]), 0, map_from_vision[1]],
        [0, 0, 1, 0], [0, 0, 0, 1]])) as spot:
        assert spot.observe().pose == pytest.approx(MAP_FROM_ODOM)
        assert follow(spot, [(1.0, -2.0, 0.3), (2.0, -2.0, 0.3)]) == ARRIVED
        (cmd,) = fake.trajectories()
        request = cmd.request.synchronized_command.mobility_command.se2_trajectory_request
        assert request.se2_frame_name == "vision"
        goal = request.trajectory.points[-1].pose.position
        expected = _compose(vision_from_map, (2.0, -2.0, 0.0))
        assert (goal.x, goal.y) == pytest.approx(expected[:2])
        assert spot.observe().pose[:2] == pytest.approx((2.0, -2.0), abs=1e-6)


def test_next_pose_looks_one_tick_ahead_along_the_path(fake: FakeSpot) -> None:
    fake.block_after = 0.0  # the base stays where it is: the look-ahead is exact
    with connect(fake, max_speed=1.0, tick_period=0.1) as spot:
        assert spot.next_pose() is None
        spot.start_path(np.array([(1.0, -2.0), (1.0, 0.0)]))  # map +y, i.e. the robot's heading
        assert spot.next_pose() == pytest.approx((1.0, -1.9, math.pi / 2))  # 1 m/s for 0.1 s
        spot.stop()
        assert fake.kinds()[-1] == "stop"
        assert spot.next_pose() is None


def test_next_pose_while_moving_stays_on_the_path(fake: FakeSpot) -> None:
    with connect(fake, max_speed=1.0, tick_period=0.1) as spot:
        spot.start_path(np.array([(1.0, -2.0), (1.0, 0.0)]))
        assert spot.tick() == MOVING
        ahead = spot.next_pose()
        assert ahead is not None and ahead[0] == pytest.approx(1.0, abs=1e-6)
        assert -2.0 < ahead[1] < -1.5


def test_look_ahead_turns_corners() -> None:
    from limp_py.spot import _advance

    corner = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)]
    assert _advance(corner, [1.0, 1.0], (0.95, 0.02), 0.1) == pytest.approx((1.0, 0.05, math.pi / 2))
    assert _advance(corner, [1.0, 0.5], (0.95, 0.0), 0.1) == pytest.approx((1.0, 0.025, math.pi / 2))
    assert _advance(corner, [1.0, 1.0], (1.0, 0.99), 0.1) == pytest.approx((1.0, 1.0, math.pi / 2))
    assert _advance(corner, [2.0, 1.0], (0.0, -0.5), 0.1) == pytest.approx((0.2, 0.0, 0.0))


def test_a_blocked_goal_gives_blocked_and_stops(fake: FakeSpot) -> None:
    fake.block_after = 0.2
    with connect(fake) as spot:
        progress = follow(spot, [(1.0, -2.0), (1.0, 2.0)])
        assert isinstance(progress, Blocked)
        assert "blocked" in progress.reason and "m left" in progress.reason
        assert fake.kinds()[-1] == "stop"
        assert spot.next_pose() is None
        assert spot.observe().pose[1] < 0.0  # stopped short


def test_a_failed_grasp_gives_failed_and_a_second_attempt_succeeds(fake: FakeSpot) -> None:
    fake.grasp_outcomes = [_MANIP.MANIP_STATE_GRASP_FAILED]
    with connect(fake) as spot:
        result = spot.pick("mug")
        assert isinstance(result, Failed) and "MANIP_STATE_GRASP_FAILED" in result.reason
        assert spot.held is None and fake.kinds()[-1] == "stow"  # the arm is stowed again
        assert spot.pick("mug") == DONE
        assert spot.held == "mug" and spot.observe().held == "mug"
        assert fake.kinds()[-1] == "carry"
        assert len(fake.manipulation) == 2 and fake.manip_polls >= 4
        pick = fake.manipulation[-1].pick_object
        assert pick.frame_name == "odom"
        mx, my, mz = OBJECTS["mug"]
        assert (pick.object_rt_frame.x, pick.object_rt_frame.y) == pytest.approx(map_to_odom((mx, my)))
        assert pick.object_rt_frame.z == pytest.approx(mz)
        assert spot.pick("table") == Failed("already holding mug")


@pytest.mark.parametrize("outcome", [_MANIP.MANIP_STATE_GRASP_PLANNING_NO_SOLUTION, None])
def test_no_grasp_solution_or_timeout_gives_failed(fake: FakeSpot, outcome: Any) -> None:
    fake.grasp_outcomes = [outcome]  # None: the grasp never finishes
    with connect(fake, pick_timeout=0.3) as spot:
        result = spot.pick("mug")
        assert isinstance(result, Failed)
        if outcome is None:
            assert "did not finish" in result.reason and "stop" in fake.kinds()
        else:
            assert "NO_SOLUTION" in result.reason
        assert spot.pick("unknown_thing") == Failed("no position known for 'unknown_thing'")


def test_a_robot_without_an_arm_faults_on_pick(fake: FakeSpot) -> None:
    fake.services.remove(ManipulationApiClient)
    with connect(fake) as spot:
        with pytest.raises(SpotFault, match="manipulation") as caught:
            spot.pick("mug")
        assert caught.value.operation == "pick"


def test_release_moves_the_hand_above_the_place_opens_and_stows(fake: FakeSpot) -> None:
    with connect(fake, release_height=0.3) as spot:
        assert spot.release("mug", "table") == Failed("not holding mug")
        assert spot.pick("mug") == DONE
        assert spot.release("mug", "far_shelf") == Failed(
            "far_shelf is 13.60 m from the body, beyond the arm's 1.10 m")
        assert spot.release("mug", "table") == DONE
        assert fake.kinds()[-3:] == ["arm_pose", "gripper_open", "stow"]
        pose_cmd = next(c for c in fake.commands if c.kind == "arm_pose").request
        cart = pose_cmd.synchronized_command.arm_command.arm_cartesian_command
        assert cart.root_frame_name == "odom"
        hand = cart.pose_trajectory_in_task.points[0].pose
        tx, ty, tz = OBJECTS["table"]
        assert (hand.position.x, hand.position.y) == pytest.approx(map_to_odom((tx, ty)))
        assert hand.position.z == pytest.approx(tz + 0.3)
        # the hand points down
        rot = math_helpers.Quat.from_proto(hand.rotation).to_matrix()
        assert rot[:, 0] == pytest.approx([0.0, 0.0, -1.0], abs=1e-9)
        assert spot.held is None and spot.objects["mug"] == OBJECTS["table"]
        sighting = spot.observe().sighting("mug")
        assert sighting is not None and sighting.center == OBJECTS["table"]


def test_a_lost_lease_while_moving_raises_spot_fault_and_stops(fake: FakeSpot) -> None:
    with connect(fake) as spot:
        spot.start_path(np.array([(1.0, -2.0), (1.0, 3.0)]))
        assert spot.tick() == MOVING
        fake.revoke_lease()
        with pytest.raises(SpotFault) as caught:
            for _ in range(40):
                spot.tick()
        assert caught.value.kind == "lease" and caught.value.operation == "tick"
        assert "lease" in str(caught.value)
        assert fake.kinds()[-1] == "stop"  # sent (the robot refused it: not our lease any more)
        assert caught.value.stop_sent is False and not fake.commands[-1].accepted
        with pytest.raises(SpotFault, match="lease"):
            spot.start_path(np.array([(1.0, -2.0), (1.0, 3.0)]))
    assert "safe_power_off" not in fake.kinds()  # no commands after the lease is gone


def test_a_lost_lease_before_a_command_raises_spot_fault(fake: FakeSpot) -> None:
    with connect(fake, lease_retain_period=5.0) as spot:
        fake.revoke_lease()
        with pytest.raises(SpotFault) as caught:
            spot.start_path(np.array([(1.0, -2.0), (1.0, 3.0)]))
        assert caught.value.kind == "lease" and caught.value.operation == "start_path"
        # The stop was tried, but the SDK's lease wallet knows the lease is gone now and
        # sends nothing more: the tablet (the new owner) commands the robot.
        assert caught.value.stop_sent is False
        assert "the stop command was not accepted" in str(caught.value)
        assert fake.kinds()[-1] == "trajectory" and not fake.commands[-1].accepted


def test_a_refused_command_raises_spot_fault_and_stops(fake: FakeSpot) -> None:
    fake.refuse["trajectory"] = _RC.STATUS_UNKNOWN_FRAME
    with connect(fake) as spot:
        with pytest.raises(SpotFault) as caught:
            spot.start_path(np.array([(1.0, -2.0), (1.0, 3.0)]))
        assert caught.value.kind == "refused" and "start_path" in str(caught.value)
        assert "UnknownFrameError" in str(caught.value)
        assert fake.kinds()[-2:] == ["trajectory", "stop"]
        assert fake.commands[-2].accepted is False and fake.commands[-1].accepted is True
        assert caught.value.stop_sent is True
        assert spot.next_pose() is None


def test_an_asserted_estop_refuses_to_start(fake: FakeSpot) -> None:
    fake.estop_level = estop_pb2.ESTOP_LEVEL_CUT
    with pytest.raises(SpotFault) as caught:
        connect(fake)
    assert caught.value.kind == "estop" and "ESTOP_LEVEL_CUT" in str(caught.value)
    assert fake.lease_ops == [] and fake.power_requests == [] and fake.kinds() == []


def test_an_estop_while_moving_raises_spot_fault(fake: FakeSpot) -> None:
    with connect(fake) as spot:
        spot.start_path(np.array([(1.0, -2.0), (1.0, 3.0)]))
        assert spot.tick() == MOVING
        fake.assert_estop()
        with pytest.raises(SpotFault) as caught:
            spot.tick()
        assert caught.value.kind == "estop" and "hardware_estop" in str(caught.value)
        assert caught.value.stop_sent is None  # the motors are cut: nothing to stop


def test_a_lost_connection_raises_spot_fault(fake: FakeSpot) -> None:
    spot = connect(fake, rpc_timeout=1.0, power_off_on_close=False)
    try:
        spot.start_path(np.array([(1.0, -2.0), (1.0, 3.0)]))
        fake.server.stop(None)  # type: ignore[attr-defined]
        with pytest.raises(SpotFault) as caught:
            spot.tick()
        assert caught.value.kind == "connection" and caught.value.operation == "tick"
    finally:
        spot.close()


def test_plan_trajectory_times_and_headings() -> None:
    pts = [(0.0, 0.0), (0.0, 0.0), (1.0, 0.0), (1.0, 1.0)]
    waypoints = plan_trajectory(pts, math.pi / 2, max_speed=0.5, max_yaw_rate=1.0)
    assert [w[:2] for w in waypoints] == [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)]
    assert [w[2] for w in waypoints] == pytest.approx([0.0, 0.0, math.pi / 2])
    assert [w[3] for w in waypoints] == pytest.approx([math.pi / 2, math.pi / 2 + 2.0,
                                                       math.pi / 2 + 4.0])
    assert plan_trajectory([(1.0, 1.0), (1.0, 1.0)], 0.0, 1.0, 1.0) == []
    # turning through +-pi goes the short way
    turn = plan_trajectory([(0, 0), (-1, 0.01), (-2, -0.01)], math.pi, 1.0, 1.0)
    assert abs(turn[2][2] - turn[1][2]) < 0.1


def test_bad_arguments() -> None:
    with pytest.raises(ValueError, match="frame"):
        SpotExecutor(object(), frame="map")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="z vertical"):
        SpotExecutor(object(), map_from_odom=np.diag([1.0, -1.0, -1.0, 1.0]))
    with pytest.raises(ValueError, match="max_speed"):
        SpotExecutor(object(), max_speed=0.0)
