"""A Boston Dynamics Spot as a limp :class:`~limp_py.executor.Executor`.

Needs the optional extra ``pip install 'limp-py[spot]'`` (``bosdyn-client`` 5.x).

>>> from limp_py.spot import SpotExecutor                          # doctest: +SKIP
>>> objects = {"mug": (2.1, 0.4, 0.78), "table": (2.3, 1.5, 0.75)}  # doctest: +SKIP
>>> with SpotExecutor.connect("192.168.80.3", "user", "password",   # doctest: +SKIP
...                           map_from_odom=(1.0, -2.0, 0.3), objects=objects) as spot:
...     spot.start_path([[1.0, -2.0], [2.0, -1.0], [2.0, 0.0]])
...     while spot.tick() == "moving":
...         pass
...     spot.pick("mug")

The executor owns the robot while it lives: it takes the body lease (and keeps it alive),
checks the e-stop, powers the motors on and stands; :meth:`SpotExecutor.close` (or leaving
the ``with`` block) stops, sits and powers off (``power_off_on_close``), and returns the
lease.

Frames. limp plans in its map frame; Spot moves in one of its world frames, ``odom``
(kinematic odometry, drifts) or ``vision`` (visual odometry, drifts less).
``map_from_odom`` is the rigid transform from that world frame (whichever ``frame``
names) to the map frame: ``p_map = map_from_odom @ p_world``. Every map-frame point the
executor is given goes through its inverse before it reaches the robot; every pose it
reports goes through it.

Faults (an asserted e-stop, a lost lease, motors off, a behaviour fault such as a fall, a
refused command, a lost connection) raise :class:`SpotFault`, an
:class:`~limp_py.executor.ExecutionFault`; the robot is sent a stop command first where
the connection still allows.
"""

from __future__ import annotations

import logging
import math
import time
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal, TypeAlias

import numpy as np
import numpy.typing as npt

try:
    import bosdyn.client
    import bosdyn.client.lease as bd_lease
    from bosdyn.api import (
        arm_command_pb2,
        basic_command_pb2,
        estop_pb2,
        geometry_pb2,
        gripper_command_pb2,
        manipulation_api_pb2,
        robot_state_pb2,
    )
    from bosdyn.client import math_helpers
    from bosdyn.client.estop import EstopClient
    from bosdyn.client.exceptions import (
        Error as BosdynError,
    )
    from bosdyn.client.exceptions import (
        LeaseUseError,
        ResponseError,
        RpcError,
    )
    from bosdyn.client.frame_helpers import (
        ODOM_FRAME_NAME,
        VISION_FRAME_NAME,
        get_odom_tform_body,
        get_vision_tform_body,
    )
    from bosdyn.client.lease import LeaseClient, LeaseKeepAlive
    from bosdyn.client.manipulation_api_client import ManipulationApiClient
    from bosdyn.client.power import PowerClient
    from bosdyn.client.robot_command import (
        NotPoweredOnError,
        RobotCommandBuilder,
        RobotCommandClient,
        RobotCommandResponseError,
        blocking_stand,
    )
    from bosdyn.client.robot_command import (
        Error as RobotCommandError,
    )
    from bosdyn.client.robot_state import RobotStateClient
    from bosdyn.util import seconds_to_duration, seconds_to_timestamp
except ImportError as exc:  # pragma: no cover - exercised only without the extra
    raise ImportError(
        "limp_py.spot needs the Boston Dynamics SDK: pip install 'limp-py[spot]' "
        f"(bosdyn-client>=5,<6) ({exc})"
    ) from exc

from limp_py.executor import (
    ARRIVED,
    DONE,
    MOVING,
    Blocked,
    ExecutionFault,
    Failed,
    Observation,
    Pose2,
    Progress,
    Sighting,
    SkillResult,
    Vec3,
)

__all__ = ["FaultKind", "SpotExecutor", "SpotFault", "plan_trajectory"]

_LOG = logging.getLogger("limp_py.spot")

#: What went wrong, for a :class:`SpotFault`.
FaultKind: TypeAlias = Literal[
    "estop", "lease", "power", "behavior_fault", "refused", "overridden", "connection",
    "timeout", "robot",
]

_FeedbackStatus = basic_command_pb2.RobotCommandFeedbackStatus
_Se2Feedback = basic_command_pb2.SE2TrajectoryCommand.Feedback
_ArmCartesianFeedback = arm_command_pb2.ArmCartesianCommand.Feedback
_NamedArmFeedback = arm_command_pb2.NamedArmPositionsCommand.Feedback
_ClawFeedback = gripper_command_pb2.ClawGripperCommand.Feedback
_ManipState = manipulation_api_pb2.ManipulationFeedbackState

_GRASP_FAILURES = frozenset({
    _ManipState.MANIP_STATE_GRASP_FAILED,
    _ManipState.MANIP_STATE_GRASP_PLANNING_NO_SOLUTION,
    _ManipState.MANIP_STATE_GRASP_FAILED_TO_RAYCAST_INTO_MAP,
    _ManipState.MANIP_STATE_PLACE_FAILED,
    _ManipState.MANIP_STATE_PLACE_FAILED_TO_RAYCAST_INTO_MAP,
})


class SpotFault(ExecutionFault):
    """A fault the Spot cannot go on after.

    ``operation`` names what the executor was doing (``"start_path"``, ``"tick"``,
    ``"pick"``, ...), ``kind`` what went wrong, ``cause`` the SDK's exception if any,
    ``stop_sent`` whether the robot accepted the stop command sent before raising (None:
    none was sent, e.g. after an e-stop; False: it was refused or could not be sent, as
    after a lost lease).
    """

    def __init__(self, operation: str, message: str, kind: FaultKind = "robot",
                 cause: BaseException | None = None, stop_sent: bool | None = None) -> None:
        suffix = "; the stop command was not accepted" if stop_sent is False else ""
        super().__init__(f"Spot {operation}: {message}{suffix}")
        self.operation = operation
        self.kind: FaultKind = kind
        self.cause = cause
        self.stop_sent = stop_sent


def _classify(exc: BaseException) -> tuple[FaultKind, str]:
    """What an SDK exception means for the executor."""
    detail = f"{type(exc).__name__}: {exc}"
    if isinstance(exc, (LeaseUseError, bd_lease.LeaseResponseError, bd_lease.Error)):
        return "lease", f"lost the body lease ({detail}); another client (the tablet?) took it"
    if isinstance(exc, NotPoweredOnError):
        return "power", f"the motors are not powered on ({detail})"
    if isinstance(exc, (RobotCommandResponseError, ResponseError)):
        return "refused", f"the robot refused the request ({detail})"
    if isinstance(exc, RpcError):
        return "connection", f"lost the connection to the robot ({detail})"
    if isinstance(exc, (RobotCommandError, BosdynError)):
        return "robot", detail
    return "robot", detail


# --------------------------------------------------------------------------- frames


def _as_transform(value: Any, name: str) -> npt.NDArray[np.float64]:
    """A 4 x 4 rigid transform from None (identity), a 4 x 4 or 3 x 3 (SE2) homogeneous
    matrix, an ``(x, y, yaw)`` triple, or a bosdyn ``math_helpers.SE2Pose``/``SE3Pose``."""
    if value is None:
        return np.eye(4)
    if hasattr(value, "to_matrix") and not isinstance(value, np.ndarray):
        value = np.asarray(value.to_matrix(), dtype=float)
    m = np.asarray(value, dtype=float)
    if m.shape == (3,):
        x, y, yaw = m
        c, s = math.cos(yaw), math.sin(yaw)
        m = np.array([[c, -s, 0, x], [s, c, 0, y], [0, 0, 1, 0], [0, 0, 0, 1]], dtype=float)
    elif m.shape == (3, 3):
        se2 = m
        m = np.eye(4)
        m[:2, :2] = se2[:2, :2]
        m[:2, 3] = se2[:2, 2]
        if not np.allclose(se2[2], [0, 0, 1]):
            raise ValueError(f"{name}: a 3 x 3 SE2 matrix has last row (0, 0, 1)")
    elif m.shape != (4, 4):
        raise ValueError(f"{name} must be a 4 x 4 or 3 x 3 matrix or (x, y, yaw), "
                         f"got shape {m.shape}")
    if not np.all(np.isfinite(m)) or not np.allclose(m[3], [0, 0, 0, 1]):
        raise ValueError(f"{name} is not a homogeneous transform")
    r = m[:3, :3]
    if not np.allclose(r @ r.T, np.eye(3), atol=1e-6) or np.linalg.det(r) < 0:
        raise ValueError(f"{name} has a rotation part that is not a rotation")
    if abs(r[2, 2] - 1.0) > 1e-6:
        raise ValueError(f"{name} must keep z vertical (a rotation about z only)")
    return m


def _wrap(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))


class _Frames:
    """The map frame and Spot's world frame, related by ``map_from_world``."""

    def __init__(self, map_from_world: npt.NDArray[np.float64]) -> None:
        self.map_from_world = map_from_world
        self.world_from_map = np.linalg.inv(map_from_world)
        self.yaw = math.atan2(map_from_world[1, 0], map_from_world[0, 0])

    def point_to_world(self, p: Sequence[float]) -> Vec3:
        z = float(p[2]) if len(p) > 2 else 0.0
        w = self.world_from_map @ np.array([p[0], p[1], z, 1.0])
        return (float(w[0]), float(w[1]), float(w[2]))

    def point_to_map(self, p: Sequence[float]) -> Vec3:
        m = self.map_from_world @ np.array([p[0], p[1], p[2], 1.0])
        return (float(m[0]), float(m[1]), float(m[2]))

    def pose_to_map(self, pose: Pose2) -> Pose2:
        x, y, _ = self.point_to_map((pose[0], pose[1], 0.0))
        return (x, y, _wrap(pose[2] + self.yaw))


# --------------------------------------------------------------------------- paths


def plan_trajectory(points: npt.ArrayLike, start_yaw: float, max_speed: float,
                    max_yaw_rate: float) -> list[tuple[float, float, float, float]]:
    """Timed SE2 waypoints ``(x, y, heading, t)`` along a polyline for Spot.

    The heading follows the path (each waypoint faces along the segment that reaches it;
    the first, the current position, faces along the first segment, reached after turning
    in place from ``start_yaw``). Each segment takes the longer of its length over
    ``max_speed`` and its heading change over ``max_yaw_rate``. Repeated points are
    dropped; a path that does not move gives ``[]``.
    """
    pts = np.asarray(points, dtype=float)
    kept = [pts[0]]
    for p in pts[1:]:
        if math.hypot(p[0] - kept[-1][0], p[1] - kept[-1][1]) > 1e-6:
            kept.append(p)
    if len(kept) < 2:
        return []
    headings = [math.atan2(b[1] - a[1], b[0] - a[0]) for a, b in zip(kept, kept[1:], strict=False)]
    t = abs(_wrap(headings[0] - start_yaw)) / max_yaw_rate
    out = [(float(kept[0][0]), float(kept[0][1]), headings[0], t)]
    prev = headings[0]
    for p, q, h in zip(kept, kept[1:], headings, strict=False):
        d = math.hypot(q[0] - p[0], q[1] - p[1])
        t += max(d / max_speed, abs(_wrap(h - prev)) / max_yaw_rate)
        # Unwrap so that Spot's heading interpolation turns the short way.
        heading = out[-1][2] + _wrap(h - prev)
        out.append((float(q[0]), float(q[1]), heading, t))
        prev = h
    return out


def _advance(points: Sequence[tuple[float, float]], speeds: Sequence[float],
             position: tuple[float, float], dt: float) -> tuple[float, float, float]:
    """Where a base at ``position`` is after ``dt`` seconds along the polyline ``points``
    (segment ``i`` travelled at ``speeds[i]``), from its closest point: ``(x, y,
    heading of the segment it is on)``."""
    x, y = position
    best = (math.inf, 0, 0.0)
    for i, (a, b) in enumerate(zip(points, points[1:], strict=False)):
        ab = (b[0] - a[0], b[1] - a[1])
        length2 = ab[0] ** 2 + ab[1] ** 2
        s = 0.0 if length2 == 0 else ((x - a[0]) * ab[0] + (y - a[1]) * ab[1]) / length2
        s = max(0.0, min(1.0, s))
        d = math.hypot(a[0] + s * ab[0] - x, a[1] + s * ab[1] - y)
        if d < best[0] - 1e-9:
            best = (d, i, s)
    _, i, s = best
    a, b = points[i], points[i + 1]
    px, py = a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])
    while True:
        a, b = points[i], points[i + 1]
        heading = math.atan2(b[1] - a[1], b[0] - a[0])
        left = math.hypot(b[0] - px, b[1] - py)
        reach = speeds[i] * dt
        if reach <= left or i + 2 >= len(points):
            step = min(reach, left)
            if left > 0:
                px, py = px + (b[0] - px) * step / left, py + (b[1] - py) * step / left
            return (px, py, heading)
        dt -= left / speeds[i]
        px, py = b
        i += 1


@dataclass
class _Nav:
    """The path being followed."""

    command_id: int
    map_points: list[tuple[float, float]]
    speeds: list[float]  # commanded speed on each map segment
    goal: tuple[float, float]  # map frame
    deadline: float  # monotonic
    blocked_since: float | None = None


def _shutdown_robot(robot: Any) -> None:
    """Stops a robot object's time-sync and token threads and closes its channels."""
    try:
        robot.__exit__(None, None, None)
        robot.shutdown()
    except Exception as exc:
        _LOG.warning("Spot: shutting the robot object down failed: %s", exc)


# --------------------------------------------------------------------------- executor


class SpotExecutor:
    """Drives a Spot (with or without an arm) for limp's runtime monitor.

    ``robot``: an authenticated, time-synced ``bosdyn.client.Robot`` (see
    :meth:`connect`). ``frame``: Spot's world frame, ``"odom"`` or ``"vision"``.
    ``map_from_odom``: the transform from that world frame to limp's map frame (4 x 4,
    3 x 3 SE2, ``(x, y, yaw)`` or a bosdyn ``SE2Pose``/``SE3Pose``; identity when None).
    ``objects``: map-frame positions of the scene objects and places the skills refer to,
    id -> ``(x, y, z)``; :meth:`set_object` updates one (e.g. from perception).
    ``sensing_range``: objects within it of the base are reported by :meth:`observe`
    (all when None).

    Motion: ``max_speed`` (m/s) and ``max_yaw_rate`` (rad/s) time the trajectory and cap
    Spot's velocity; ``tick_period`` (s) is one :meth:`tick`; the path's end is reached
    within ``goal_tolerance`` (m); a goal Spot reports blocked for ``blocked_patience`` (s)
    gives :class:`~limp_py.executor.Blocked`; each trajectory may run ``command_slack`` (s)
    longer than planned before the robot and the executor give up.

    Skills: the grasp may take ``pick_timeout`` (s) and each arm or gripper motion
    ``arm_timeout``; releases happen ``release_height`` (m) above the place's point,
    within ``arm_reach`` (m, horizontally) of the body. ``carry_after_pick`` moves the
    arm to the carry pose after a grasp.

    Startup and shutdown: ``take_lease`` takes the body lease from whoever holds it (False:
    acquire it only if free); the lease is retained every ``lease_retain_period`` (s);
    ``power_off_on_close`` sits and powers off on :meth:`close`; ``rpc_timeout`` (s)
    bounds each call to the robot.
    """

    def __init__(
        self,
        robot: Any,
        *,
        frame: Literal["odom", "vision"] = "odom",
        map_from_odom: Any = None,
        objects: Mapping[str, Sequence[float]] | None = None,
        sensing_range: float | None = None,
        max_speed: float = 0.5,
        max_yaw_rate: float = 0.8,
        tick_period: float = 0.1,
        goal_tolerance: float = 0.2,
        blocked_patience: float = 1.0,
        command_slack: float = 5.0,
        stand_timeout: float = 10.0,
        power_timeout: float = 20.0,
        pick_timeout: float = 20.0,
        arm_timeout: float = 10.0,
        release_height: float = 0.25,
        arm_reach: float = 1.1,
        carry_after_pick: bool = True,
        take_lease: bool = True,
        lease_retain_period: float = 1.0,
        power_off_on_close: bool = True,
        rpc_timeout: float = 5.0,
        owns_robot: bool = False,
    ) -> None:
        if frame not in ("odom", "vision"):
            raise ValueError(f"frame must be 'odom' or 'vision', got {frame!r}")
        for name, value in (("max_speed", max_speed), ("max_yaw_rate", max_yaw_rate),
                            ("tick_period", tick_period), ("goal_tolerance", goal_tolerance)):
            if not value > 0:
                raise ValueError(f"{name} must be > 0, got {value}")
        self.robot = robot
        self.frame = frame
        self._frame_name = ODOM_FRAME_NAME if frame == "odom" else VISION_FRAME_NAME
        self._frames = _Frames(_as_transform(map_from_odom, "map_from_odom"))
        self._objects: dict[str, Vec3] = {}
        for object_id, center in (objects or {}).items():
            self.set_object(object_id, center)
        self.sensing_range = sensing_range
        self.max_speed, self.max_yaw_rate = float(max_speed), float(max_yaw_rate)
        self.tick_period, self.goal_tolerance = float(tick_period), float(goal_tolerance)
        self.blocked_patience, self.command_slack = float(blocked_patience), float(command_slack)
        self.stand_timeout, self.power_timeout = float(stand_timeout), float(power_timeout)
        self.pick_timeout, self.arm_timeout = float(pick_timeout), float(arm_timeout)
        self.release_height, self.arm_reach = float(release_height), float(arm_reach)
        self.carry_after_pick = carry_after_pick
        self.power_off_on_close = power_off_on_close
        self.rpc_timeout = float(rpc_timeout)
        self._owns_robot = owns_robot

        self._t0 = time.monotonic()
        self._next_tick: float | None = None
        self._nav: _Nav | None = None
        self._held: str | None = None
        self._lease_error: BaseException | None = None
        self._keepalive: Any = None
        self._powered = False
        self._closed = False
        self._manipulation: Any = None
        try:
            self._start(take_lease, lease_retain_period)
        except BaseException:
            self.close()
            raise

    # ------------------------------------------------------------------ setup

    @classmethod
    def connect(cls, hostname: str, username: str, password: str, *,
                client_name: str = "limp", time_sync_timeout: float = 5.0,
                **kwargs: Any) -> SpotExecutor:
        """Connects to the Spot at ``hostname`` (``create_standard_sdk``, ``authenticate``,
        time sync) and starts an executor on it (``kwargs`` as for the constructor). The
        executor owns the robot object and shuts it down on :meth:`close`."""
        try:
            with warnings.catch_warnings():
                # bosdyn-client 5.2 reads its bundled certificate with a deprecated call.
                warnings.filterwarnings("ignore", message="read_binary is deprecated",
                                        category=DeprecationWarning)
                sdk = bosdyn.client.create_standard_sdk(client_name)
            robot = sdk.create_robot(hostname)
        except Exception as exc:
            raise SpotFault("connect", f"{hostname}: {type(exc).__name__}: {exc}",
                            "connection", exc) from exc
        try:
            robot.authenticate(username, password, timeout=kwargs.get("rpc_timeout", 5.0))
            robot.time_sync.wait_for_sync(timeout_sec=time_sync_timeout)
        except Exception as exc:  # bosdyn errors; time_sync.TimedOutError and friends
            _shutdown_robot(robot)
            if isinstance(exc, BosdynError):
                kind, message = _classify(exc)
            else:
                kind, message = "connection", f"{type(exc).__name__}: {exc}"
            raise SpotFault("connect", f"{hostname}: {message}", kind, exc) from exc
        kwargs.setdefault("owns_robot", True)
        return cls(robot, **kwargs)

    def _client(self, client_class: Any) -> Any:
        return self.robot.ensure_client(client_class.default_service_name)

    def _start(self, take_lease: bool, retain_period: float) -> None:
        op = "start"
        try:
            self._estop_client = self._client(EstopClient)
            self._state_client = self._client(RobotStateClient)
            self._lease_client = self._client(LeaseClient)
            self._power_client = self._client(PowerClient)
            self._command_client = self._client(RobotCommandClient)
        except BosdynError as exc:
            raise self._fault(op, exc, stop=False) from exc
        status = self._call(op, self._estop_client.get_status, stop=False)
        if status.stop_level != estop_pb2.ESTOP_LEVEL_NONE:
            level = estop_pb2.EstopStopLevel.Name(status.stop_level)
            raise SpotFault(op, f"the e-stop is asserted ({level}): release it (and keep an "
                            "e-stop endpoint registered, e.g. the tablet or estop_gui) first",
                            "estop")
        self._check_state(op, self._call(op, self._state_client.get_robot_state,
                                         timeout=self.rpc_timeout, stop=False), motors=False)
        acquire = self._lease_client.take if take_lease else self._lease_client.acquire
        self._call(op, acquire, timeout=self.rpc_timeout, stop=False)
        self._keepalive = LeaseKeepAlive(
            self._lease_client, must_acquire=True, return_at_exit=True,
            rpc_interval_seconds=retain_period, on_failure_callback=self._on_lease_failure,
            warnings=False)
        self._call(op, self.robot.power_on, timeout_sec=self.power_timeout, stop=False)
        self._powered = True
        self._call(op, blocking_stand, self._command_client, timeout_sec=self.stand_timeout,
                   update_frequency=1.0 / self.tick_period)
        self._t0 = time.monotonic()

    def _on_lease_failure(self, exc: BaseException) -> None:
        if isinstance(exc, (LeaseUseError, bd_lease.LeaseResponseError, bd_lease.Error)):
            self._lease_error = exc

    def close(self) -> None:
        """Stops, sits and powers off (``power_off_on_close``), returns the lease, and shuts
        the robot object down when the executor made it. Safe to call twice; never raises
        (problems are logged)."""
        if self._closed:
            return
        self._closed = True
        if self._powered and self._lease_error is None:
            self._try_stop()
            if self.power_off_on_close:
                try:
                    self.robot.power_off(cut_immediately=False, timeout_sec=self.power_timeout)
                except Exception as exc:
                    _LOG.warning("Spot close: safe power off failed: %s", exc)
        if self._keepalive is not None:
            try:
                self._keepalive.shutdown()
            except Exception as exc:
                _LOG.warning("Spot close: returning the lease failed: %s", exc)
        if self._owns_robot:
            _shutdown_robot(self.robot)

    def __enter__(self) -> SpotExecutor:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    # ------------------------------------------------------------------ plumbing

    def _try_stop(self) -> bool:
        """Sends a stop command; True when the robot accepted it."""
        try:
            self._command_client.robot_command(RobotCommandBuilder.stop_command(),
                                               timeout=self.rpc_timeout)
            return True
        except Exception as exc:
            _LOG.warning("Spot: could not send the stop command: %s", exc)
            return False

    def _fault(self, op: str, exc: BaseException, *, stop: bool = True) -> SpotFault:
        kind, message = _classify(exc)
        if kind == "lease":
            self._lease_error = exc
        stop_sent = self._try_stop() if stop else None
        self._nav = None
        return SpotFault(op, message, kind, exc, stop_sent)

    def _call(self, op: str, fn: Callable[..., Any], *args: Any, stop: bool = True,
              **kwargs: Any) -> Any:
        """Calls the SDK; its errors become :class:`SpotFault` (after a stop command)."""
        try:
            return fn(*args, **kwargs)
        except (BosdynError, bd_lease.Error, RobotCommandError) as exc:
            raise self._fault(op, exc, stop=stop) from exc
        except Exception as exc:  # e.g. power.CommandTimedOutError, time-sync errors
            if type(exc).__module__.startswith("bosdyn."):
                raise self._fault(op, exc, stop=stop) from exc
            raise

    def _raise(self, op: str, message: str, kind: FaultKind, *, stop: bool = True) -> None:
        stop_sent = self._try_stop() if stop else None
        self._nav = None
        raise SpotFault(op, message, kind, stop_sent=stop_sent)

    def _check_lease(self, op: str) -> None:
        if self._closed:
            raise SpotFault(op, "the executor is closed", "lease")
        if self._lease_error is not None:
            self._raise(op, f"lost the body lease ({self._lease_error}); another client (the "
                        "tablet?) took it", "lease")

    def _lease_is_ours(self, op: str) -> bool:
        try:
            lease = self.robot.lease_wallet.get_lease()
            self._lease_client.retain_lease(lease, timeout=self.rpc_timeout)
            return True
        except (LeaseUseError, bd_lease.Error, bd_lease.LeaseResponseError) as exc:
            self._lease_error = exc
            return False
        except BosdynError as exc:
            raise self._fault(op, exc) from exc

    def _check_state(self, op: str, state: Any, *, motors: bool = True) -> Any:
        """Faults on an asserted e-stop, motors off or an active behaviour fault."""
        stopped = [s.name or "e-stop" for s in state.estop_states
                   if s.state == robot_state_pb2.EStopState.STATE_ESTOPPED]
        if stopped:
            self._raise(op, f"the e-stop is asserted ({', '.join(stopped)})", "estop",
                        stop=False)
        if motors and state.power_state.motor_power_state != robot_state_pb2.PowerState.STATE_ON:
            name = robot_state_pb2.PowerState.MotorPowerState.Name(
                state.power_state.motor_power_state)
            self._raise(op, f"the motors are not on ({name})", "power", stop=False)
        faults = [robot_state_pb2.BehaviorFault.Cause.Name(f.cause)
                  for f in state.behavior_fault_state.faults]
        if faults and motors:
            self._raise(op, f"behaviour fault ({', '.join(faults)})", "behavior_fault")
        return state

    def _state(self, op: str) -> Any:
        state = self._call(op, self._state_client.get_robot_state, timeout=self.rpc_timeout)
        return self._check_state(op, state)

    def _world_pose(self, state: Any) -> Pose2:
        snapshot = state.kinematic_state.transforms_snapshot
        if self.frame == "odom":
            tform = get_odom_tform_body(snapshot)
        else:
            tform = get_vision_tform_body(snapshot)
        se2 = tform.get_closest_se2_transform()
        return (float(se2.x), float(se2.y), float(se2.angle))

    def _map_pose(self, state: Any) -> Pose2:
        return self._frames.pose_to_map(self._world_pose(state))

    def _command(self, op: str, command: Any, end_time_secs: float | None = None) -> int:
        self._check_lease(op)
        return int(self._call(op, self._command_client.robot_command, command,
                              end_time_secs=end_time_secs, timeout=self.rpc_timeout))

    def _wait_period(self) -> None:
        now = time.monotonic()
        if self._next_tick is None or now > self._next_tick + self.tick_period:
            self._next_tick = now + self.tick_period
        else:
            self._next_tick += self.tick_period
        time.sleep(max(0.0, self._next_tick - now))

    # ------------------------------------------------------------------ objects

    def set_object(self, object_id: str, center: Sequence[float]) -> None:
        """Sets where ``object_id`` is (map frame ``(x, y, z)``)."""
        x, y, z = (float(c) for c in center)
        self._objects[object_id] = (x, y, z)

    @property
    def objects(self) -> dict[str, Vec3]:
        """The known map-frame object positions (a copy)."""
        return dict(self._objects)

    @property
    def held(self) -> str | None:
        """The object the executor believes is in the gripper."""
        return self._held

    # ------------------------------------------------------------------ Executor

    def observe(self) -> Observation:
        """The base pose from the robot state, the held object, and the known objects within
        ``sensing_range`` (a held object is reported at the base)."""
        self._check_lease("observe")
        pose = self._map_pose(self._state("observe"))
        if self._held is not None and self._held in self._objects:
            self._objects[self._held] = (pose[0], pose[1], self._objects[self._held][2])
        sightings = [
            Sighting(i, c) for i, c in self._objects.items()
            if self.sensing_range is None
            or math.hypot(c[0] - pose[0], c[1] - pose[1]) <= self.sensing_range
        ]
        return Observation(time.monotonic() - self._t0, pose, self._held, sightings, [])

    def start_path(self, path: npt.ArrayLike) -> None:
        """Sends one SE2 trajectory command through all of ``path``'s points (map frame,
        N x 2 or N x 3 with z ignored, the current position first), timed by the speed
        limits, heading along the path; replaces any path being followed."""
        op = "start_path"
        pts = np.asarray(path, dtype=float)
        if pts.ndim != 2 or pts.shape[1] not in (2, 3) or len(pts) == 0:
            raise ValueError(f"path must be an N x 2 or N x 3 array, got shape {pts.shape}")
        if not np.all(np.isfinite(pts)):
            raise ValueError("path has a non-finite coordinate")
        self._check_lease(op)
        state = self._state(op)
        world_yaw = self._world_pose(state)[2]
        world = np.array([self._frames.point_to_world((p[0], p[1]))[:2] for p in pts])
        waypoints = plan_trajectory(world, world_yaw, self.max_speed, self.max_yaw_rate)
        self._nav = None
        self._next_tick = None
        if not waypoints:
            return  # nothing to follow: the next tick says "arrived"
        total = waypoints[-1][3]
        params = RobotCommandBuilder.mobility_params()
        v, w = self.max_speed, self.max_yaw_rate
        params.vel_limit.CopyFrom(geometry_pb2.SE2VelocityLimit(
            max_vel=geometry_pb2.SE2Velocity(linear=geometry_pb2.Vec2(x=v, y=v), angular=w),
            min_vel=geometry_pb2.SE2Velocity(linear=geometry_pb2.Vec2(x=-v, y=-v), angular=-w)))
        gx, gy, gh, _ = waypoints[-1]
        command = RobotCommandBuilder.synchro_se2_trajectory_command(
            math_helpers.SE2Pose(gx, gy, gh).to_proto(), frame_name=self._frame_name,
            params=params)
        trajectory = command.synchronized_command.mobility_command.se2_trajectory_request.trajectory
        del trajectory.points[:]
        for x, y, heading, t in waypoints:
            point = trajectory.points.add()
            point.pose.CopyFrom(math_helpers.SE2Pose(x, y, heading).to_proto())
            point.time_since_reference.CopyFrom(seconds_to_duration(t))
        now = time.time()
        trajectory.reference_time.CopyFrom(seconds_to_timestamp(now))
        command_id = self._command(op, command, end_time_secs=now + total + self.command_slack)
        # The commanded speed on each segment: its length over its time slot.
        speeds = [math.hypot(b[0] - a[0], b[1] - a[1]) / max(b[3] - a[3], 1e-9)
                  for a, b in zip(waypoints, waypoints[1:], strict=False)]
        self._nav = _Nav(
            command_id=command_id,
            map_points=[self._frames.point_to_map((x, y, 0.0))[:2] for x, y, _, _ in waypoints],
            speeds=speeds,
            goal=(float(pts[-1][0]), float(pts[-1][1])),
            deadline=time.monotonic() + total + self.command_slack,
        )

    def next_pose(self) -> Pose2 | None:
        """The current pose advanced along the path at the commanded speed for one tick
        (heading along the path, turning at most ``max_yaw_rate``); ``None`` when not
        following a path."""
        nav = self._nav
        if nav is None:
            return None
        x, y, yaw = self._map_pose(self._state("next_pose"))
        px, py, heading = _advance(nav.map_points, nav.speeds, (x, y), self.tick_period)
        turn = self.max_yaw_rate * self.tick_period
        return (px, py, _wrap(yaw + max(-turn, min(turn, _wrap(heading - yaw)))))

    def tick(self) -> Progress:
        """Waits one tick period, then reads the trajectory's feedback and the robot state:
        ``"arrived"`` at the path's end, ``Blocked`` when Spot stopped short of it (the goal
        blocked, the command expired), ``"moving"`` otherwise."""
        op = "tick"
        self._wait_period()
        self._check_lease(op)
        nav = self._nav
        if nav is None:
            self._state(op)
            return ARRIVED
        response = self._call(op, self._command_client.robot_command_feedback, nav.command_id,
                              timeout=self.rpc_timeout)
        pose = self._map_pose(self._state(op))
        mobility = response.feedback.synchronized_feedback.mobility_command_feedback
        remaining = math.hypot(nav.goal[0] - pose[0], nav.goal[1] - pose[1])
        if mobility.status != _FeedbackStatus.STATUS_PROCESSING:
            name = _FeedbackStatus.Status.Name(mobility.status)
            if mobility.status == _FeedbackStatus.STATUS_COMMAND_TIMED_OUT:
                return self._blocked(f"the trajectory expired {remaining:.2f} m short of the "
                                     "path's end")
            if mobility.status == _FeedbackStatus.STATUS_COMMAND_OVERRIDDEN:
                if not self._lease_is_ours(op):
                    self._check_lease(op)  # raises the lease fault
                self._raise(op, "another command overrode the trajectory (the tablet or another "
                            "client is driving)", "overridden")
            self._raise(op, f"the trajectory command stopped processing ({name})", "robot")
        feedback = mobility.se2_trajectory_feedback
        now = time.monotonic()
        if feedback.final_goal_status == _Se2Feedback.FINAL_GOAL_STATUS_BLOCKED:
            if nav.blocked_since is None:
                nav.blocked_since = now
            if (feedback.status == _Se2Feedback.STATUS_STOPPED
                    or now - nav.blocked_since >= self.blocked_patience):
                return self._blocked(f"Spot reports the path's end blocked ({remaining:.2f} m "
                                     "left); its obstacle avoidance stopped it")
        else:
            nav.blocked_since = None
        if feedback.status == _Se2Feedback.STATUS_STOPPED:
            if remaining <= self.goal_tolerance:
                self._nav = None
                return ARRIVED
            return self._blocked(f"Spot stopped {remaining:.2f} m short of the path's end")
        if now > nav.deadline:
            return self._blocked(f"the path's end was not reached in time ({remaining:.2f} m "
                                 "left)")
        return MOVING

    def _blocked(self, reason: str) -> Blocked:
        self._nav = None
        self._command("tick", RobotCommandBuilder.stop_command())
        return Blocked(reason)

    def stop(self) -> None:
        """Sends Spot's stop command and drops the path."""
        self._nav = None
        self._command("stop", RobotCommandBuilder.stop_command())

    # ------------------------------------------------------------------ skills

    def _await(self, op: str, command_id: int, done: Callable[[Any], bool | str],
               timeout: float, what: str) -> str | None:
        """Polls ``command_id``'s feedback until ``done`` says True (-> None) or a reason
        (-> the reason), or ``timeout`` passes (-> a reason)."""
        deadline = time.monotonic() + timeout
        while True:
            self._check_lease(op)
            response = self._call(op, self._command_client.robot_command_feedback, command_id,
                                  timeout=self.rpc_timeout)
            verdict = done(response.feedback.synchronized_feedback)
            if verdict is True:
                return None
            if isinstance(verdict, str):
                return verdict
            if time.monotonic() > deadline:
                self._try_stop()
                return f"{what} did not finish within {timeout:.0f} s"
            time.sleep(self.tick_period)

    @staticmethod
    def _sub_status(feedback: Any, op: str, what: str) -> str | None:
        """A reason when the arm or gripper part of a command stopped processing."""
        if feedback.status in (_FeedbackStatus.STATUS_PROCESSING, _FeedbackStatus.STATUS_UNKNOWN):
            return None
        return f"{what} stopped ({_FeedbackStatus.Status.Name(feedback.status)})"

    def _arm_named(self, op: str, command: Any, what: str) -> str | None:
        def done(fb: Any) -> bool | str:
            arm = fb.arm_command_feedback
            reason = self._sub_status(arm, op, what)
            if reason:
                return reason
            status = arm.named_arm_position_feedback.status
            if status == _NamedArmFeedback.STATUS_COMPLETE:
                return True
            if status == _NamedArmFeedback.STATUS_STALLED_HOLDING_ITEM:
                return f"{what} stalled: the gripper still holds something"
            return False

        return self._await(op, self._command(op, command), done, self.arm_timeout, what)

    def _stow(self, op: str) -> str | None:
        command = RobotCommandBuilder.arm_stow_command(
            build_on_command=RobotCommandBuilder.claw_gripper_close_command())
        return self._arm_named(op, command, "stowing the arm")

    def _manipulation_client(self, op: str) -> Any:
        if self._manipulation is None:
            try:
                self._manipulation = self._client(ManipulationApiClient)
            except BosdynError as exc:
                raise self._fault(op, exc, stop=False) from exc
        return self._manipulation

    def pick(self, object_id: str) -> SkillResult:
        """Grasps ``object_id`` at its known 3D position (Spot's ``PickObject``), then
        moves the arm to carry. ``Failed`` when the grasp fails, finds no solution, times
        out or leaves the gripper empty (the arm is stowed again)."""
        op = "pick"
        self._check_lease(op)
        if self._held is not None:
            return Failed(f"already holding {self._held}")
        if object_id not in self._objects:
            return Failed(f"no position known for {object_id!r}")
        client = self._manipulation_client(op)
        self._state(op)
        self._nav = None
        x, y, z = self._frames.point_to_world(self._objects[object_id])
        request = manipulation_api_pb2.ManipulationApiRequest(
            pick_object=manipulation_api_pb2.PickObject(
                frame_name=self._frame_name,
                object_rt_frame=geometry_pb2.Vec3(x=x, y=y, z=z)))
        response = self._call(op, client.manipulation_api_command,
                              manipulation_api_request=request, timeout=self.rpc_timeout)
        feedback_request = manipulation_api_pb2.ManipulationApiFeedbackRequest(
            manipulation_cmd_id=response.manipulation_cmd_id)
        deadline = time.monotonic() + self.pick_timeout
        reason: str | None = None
        while True:
            self._check_lease(op)
            feedback = self._call(op, client.manipulation_api_feedback_command,
                                  manipulation_api_feedback_request=feedback_request,
                                  timeout=self.rpc_timeout)
            if feedback.current_state == _ManipState.MANIP_STATE_GRASP_SUCCEEDED:
                break
            if feedback.current_state in _GRASP_FAILURES:
                reason = f"grasping {object_id} failed ({_ManipState.Name(feedback.current_state)})"
                break
            if time.monotonic() > deadline:
                self._try_stop()  # any robot command cancels the manipulation request
                reason = f"grasping {object_id} did not finish within {self.pick_timeout:.0f} s"
                break
            time.sleep(self.tick_period)
        if reason is None and not self._state(op).manipulator_state.is_gripper_holding_item:
            reason = f"the grasp of {object_id} reported success but the gripper holds nothing"
        if reason is not None:
            stow = self._stow(op)
            if stow is not None:
                self._raise(op, f"{reason}; then {stow}", "robot")
            return Failed(reason)
        self._held = object_id
        if self.carry_after_pick:
            carry = self._arm_named(op, RobotCommandBuilder.arm_carry_command(), "moving to carry")
            if carry is not None:
                self._raise(op, f"holding {object_id}, but {carry}", "robot")
        return DONE

    def release(self, object_id: str, place_id: str) -> SkillResult:
        """Puts the held ``object_id`` on ``place_id``: the hand moves (pointing down)
        ``release_height`` above the place's point, the gripper opens, the arm stows.
        ``Failed`` when not holding it, the place is unknown or out of reach, or the arm or
        gripper does not get there (the arm is stowed again)."""
        op = "release"
        self._check_lease(op)
        if self._held != object_id:
            holding = f" (holding {self._held})" if self._held else ""
            return Failed(f"not holding {object_id}{holding}")
        if place_id not in self._objects:
            return Failed(f"no position known for {place_id!r}")
        state = self._state(op)
        self._nav = None
        bx, by, _ = self._world_pose(state)
        px, py, pz = self._objects[place_id]
        tx, ty, tz = self._frames.point_to_world((px, py, pz + self.release_height))
        reach = math.hypot(tx - bx, ty - by)
        if reach > self.arm_reach:
            return Failed(f"{place_id} is {reach:.2f} m from the body, beyond the arm's "
                          f"{self.arm_reach:.2f} m")
        yaw = math.atan2(ty - by, tx - bx)
        q = math_helpers.Quat.from_yaw(yaw).mult(math_helpers.Quat.from_pitch(math.pi / 2))
        pose_command = RobotCommandBuilder.arm_pose_command(
            tx, ty, tz, q.w, q.x, q.y, q.z, self._frame_name, seconds=min(self.arm_timeout, 3.0))

        def at_pose(fb: Any) -> bool | str:
            arm = fb.arm_command_feedback
            reason = self._sub_status(arm, op, "moving the hand above the place")
            if reason:
                return reason
            status = arm.arm_cartesian_feedback.status
            if status == _ArmCartesianFeedback.STATUS_TRAJECTORY_COMPLETE:
                return True
            if status in (_ArmCartesianFeedback.STATUS_TRAJECTORY_STALLED,
                          _ArmCartesianFeedback.STATUS_TRAJECTORY_CANCELLED):
                return ("moving the hand above the place "
                        f"{_ArmCartesianFeedback.Status.Name(status)}")
            return False

        def opened(fb: Any) -> bool | str:
            gripper = fb.gripper_command_feedback
            reason = self._sub_status(gripper, op, "opening the gripper")
            if reason:
                return reason
            return bool(gripper.claw_gripper_feedback.status == _ClawFeedback.STATUS_AT_GOAL)

        reason = self._await(op, self._command(op, pose_command), at_pose, self.arm_timeout,
                             "moving the hand above the place")
        if reason is None:
            open_command = RobotCommandBuilder.claw_gripper_open_command()
            reason = self._await(op, self._command(op, open_command), opened, self.arm_timeout,
                                 "opening the gripper")
            if reason is None:
                self._held = None
                self._objects[object_id] = (px, py, pz)
        stow = self._stow(op)
        if reason is not None:
            if stow is not None:
                self._raise(op, f"releasing {object_id} failed ({reason}); then {stow}", "robot")
            return Failed(f"releasing {object_id} on {place_id} failed: {reason}")
        if stow is not None:
            self._raise(op, f"released {object_id} on {place_id}, but {stow}", "robot")
        return DONE
