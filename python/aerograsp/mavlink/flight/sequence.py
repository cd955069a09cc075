"""The flight sequence of ``aerograsp fly``: connect, prepare, approach, settle, stream, hold.

ArduPilot Copter: GUIDED, arm (retried while pre-arm checks fail), MAV_CMD_NAV_TAKEOFF to
the start's height, fly to the start, settle. PX4: stream a hold setpoint at the current
position for 1.5 s first (PX4 only accepts OFFBOARD once setpoints have arrived for more
than a second, and leaves it when they drop below 2 Hz), then OFFBOARD, arm, climb and fly
to the start, settle. Both: stream the plan in real time at ``rate`` and hold the final
setpoint for ``hold_time``; PX4 is then switched to HOLD (its offboard stream stops),
ArduPilot stays in GUIDED at the final point.

Everything runs in one polling loop (:meth:`Flight.service`): our heartbeat, the setpoint
stream, receiving, the link-loss and mode checks, the progress line. Every wait is bounded
by a timeout. Two clocks: the *stream clock*, which is the vehicle's own clock seen through
its telemetry (:mod:`.clock`; ``time_boot_ms`` of the setpoints, plan time, settle and
hold durations, the time of a measured position), and the wall clock (link timeouts).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable, List, Optional, Tuple

import numpy as np

from ..autopilot.profiles import AutopilotProfile
from ..errors import LinkLostError, VehicleAbortError
from ..setpoints.trajectory import PlanTrajectory
from ..transport.dialect import mavlink
from ..transport.frames import (LocalOrigin, NedSetpoint, SetpointEncoder, position_ned_to_w, position_w_to_ned,
                                 vector_ned_to_w, vector_w_to_ned, yaw_ned_to_w, yaw_rate_w_to_ned, yaw_w_to_ned)
from ..transport.link import VehicleLink, result_name
from .approach import ApproachPath, approach_waypoints, yaw_or
from .clock import VehicleClock
from .progress import FlightProgress
from .track import FlightRecorder

#: Modes a pilot (or a failsafe) may have chosen on purpose: we never override them with a hold.
DELIBERATE_MODES = ("LAND", "RTL", "SMART_RTL", "AUTO_RTL", "BRAKE", "LOITER")
PX4_PRESTREAM = 1.5  # s of setpoints before asking for OFFBOARD


@dataclass
class FlyConfig:
    """Options of a flight (units: s, m, m/s, Hz; ``speedup``: the vehicle's clock rate)."""

    rate: float = 50.0
    speedup: float = 1.0
    origin: LocalOrigin = field(default_factory=LocalOrigin)
    telemetry_rate: float = 50.0
    approach_speed: float = 1.0
    min_takeoff_altitude: float = 1.0
    settle_tolerance: float = 0.1
    settle_speed: float = 0.1
    settle_time: float = 1.0
    settle_timeout: float = 30.0
    hold_time: float = 2.0
    heartbeat_wait: float = 30.0
    arm_timeout: float = 60.0
    command_timeout: float = 5.0
    takeoff_timeout: float = 60.0


@dataclass
class Segment:
    """A stretch of the stream: ``point(t_stream)`` -> (setpoint, W reference position, phase)."""

    stage: str
    t0: float
    point: Callable[[float], Tuple[NedSetpoint, np.ndarray, str]]
    streamed: bool = True


def ned_setpoint(p_w, v_w, a_w, yaw_w: float, yaw_rate_w: float, origin: LocalOrigin) -> NedSetpoint:
    """A W-frame point with derivatives as a NED setpoint."""
    p, v, a = position_w_to_ned(p_w, origin), vector_w_to_ned(v_w), vector_w_to_ned(a_w)
    return NedSetpoint(tuple(map(float, p)), tuple(map(float, v)), tuple(map(float, a)),
                       float(yaw_w_to_ned(yaw_w)), float(yaw_rate_w_to_ned(yaw_rate_w)))


class Flight:
    """One flight of ``trajectory`` on the vehicle behind ``link``."""

    def __init__(self, trajectory: PlanTrajectory, config: FlyConfig, link: VehicleLink,
                 encoder: SetpointEncoder, progress: FlightProgress) -> None:
        self.plan = trajectory
        self.cfg = config
        self.link = link
        self.encoder = encoder
        self.progress = progress
        self.profile: AutopilotProfile = link.profile
        self.clock = VehicleClock(config.speedup)
        self.recorder = FlightRecorder()
        self.segments: List[Segment] = []
        self.sent = 0
        self.stage = "connect"
        self.plan_stream_start: Optional[float] = None
        self.engaged = False  # the offboard mode is confirmed: leaving it aborts
        self._next_send = 0.0
        self._last_error: Optional[float] = None
        self._max_error: Optional[float] = None
        link.on_message = self._on_message

    # --- the loop -------------------------------------------------------------------

    def service(self) -> None:
        """One pass: heartbeat, setpoint when due, receive, checks, progress."""
        wall, now = time.monotonic(), self.clock.now()
        self.link.beat(wall)
        seg = self.segments[-1] if self.segments else None
        if seg is not None and seg.streamed and now >= self._next_send:
            stamp_ms = int(round(now * 1000.0))
            setpoint, _, _ = seg.point(stamp_ms / 1000.0)  # the content is exactly that of its stamp
            self.link.send(self.encoder.message(stamp_ms, setpoint))
            self.sent += 1
            # keep the cadence; after a delay, start again from now rather than catch up in a burst
            self._next_send += 1.0 / self.cfg.rate
            if self._next_send <= now:
                self._next_send = now + 1.0 / self.cfg.rate
        self.link.poll()
        self.link.check_alive(time.monotonic())
        self._check_mode()
        self._report(now)

    def _sleep(self) -> None:
        # At most ~1 ms: telemetry read late makes the stream clock (the vehicle's) lag.
        wait = (self._next_send - self.clock.now()) / self.cfg.speedup
        time.sleep(min(max(wait, 0.0002), 0.001))

    def wait_until(self, done: Callable[[], bool], timeout_s: float, what: str, stream_time: bool = False) -> None:
        """Service the link until ``done()``; VehicleAbortError after ``timeout_s`` (wall
        seconds; or, if ``stream_time``, stream seconds, given twice as long on the wall clock
        since a simulator starved of CPU runs slower than its speed-up)."""
        wall_timeout = 2.0 * timeout_s / self.cfg.speedup if stream_time else timeout_s
        deadline = time.monotonic() + wall_timeout
        while not done():
            if time.monotonic() > deadline:
                raise VehicleAbortError(f"{what}: not done within {timeout_s:g} s")
            self.service()
            self._sleep()

    def _check_mode(self) -> None:
        mode = self.link.state.mode
        if self.engaged and mode != self.profile.offboard_mode:
            self.engaged = False
            raise VehicleAbortError(f"the vehicle left {self.profile.offboard_mode} (now in {mode})")

    # --- telemetry --------------------------------------------------------------------

    def _on_message(self, msg: object) -> None:
        stamp = getattr(msg, "time_boot_ms", None)
        if stamp is None:
            return
        t = stamp / 1000.0
        self.clock.observe(t)
        if msg.get_type() != "LOCAL_POSITION_NED" or not self.segments:
            return
        seg = next((s for s in reversed(self.segments) if s.t0 <= t), self.segments[0])
        _, ref, phase = seg.point(t)
        p = position_ned_to_w([msg.x, msg.y, msg.z], self.cfg.origin)
        v = vector_ned_to_w([msg.vx, msg.vy, msg.vz])
        row = self.recorder.add(t, seg.stage, phase, p, v, ref)
        if seg.stage == "plan":
            self._last_error = row.error
            self._max_error = row.error if self._max_error is None else max(self._max_error, row.error)

    def position_w(self) -> Optional[np.ndarray]:
        """The vehicle's last reported position in W."""
        lp = self.link.state.local_position
        return None if lp is None else position_ned_to_w([lp.x, lp.y, lp.z], self.cfg.origin)

    def velocity_w(self) -> np.ndarray:
        lp = self.link.state.local_position
        return np.zeros(3) if lp is None else vector_ned_to_w([lp.vx, lp.vy, lp.vz])

    def yaw_w(self, default: float) -> float:
        att = self.link.state.attitude
        return default if att is None else yaw_or(default, float(yaw_ned_to_w(att.yaw)))

    def _report(self, now: float) -> None:
        t_plan = None
        if self.plan_stream_start is not None:
            t_plan = min(self.plan.start_time + now - self.plan_stream_start, self.plan.end_time)
        phase = "-" if t_plan is None else str(self.plan.phase_at(np.array([t_plan]))[0])
        self.progress.update(self.stage, t_plan, self.plan.end_time, phase, self._last_error, self._max_error)

    # --- segments ---------------------------------------------------------------------

    def begin(self, stage: str, point: Callable[[float], Tuple[NedSetpoint, np.ndarray, str]],
              streamed: bool = True, t0: Optional[float] = None) -> Segment:
        """Start a new stretch of the stream at stream time ``t0`` (default: now)."""
        self.stage = stage
        seg = Segment(stage, self.clock.now() if t0 is None else t0, point, streamed)
        self.segments.append(seg)
        self._next_send = seg.t0
        return seg

    def hold_point(self, p_w: np.ndarray, yaw_w: float, phase: str = "-"):
        """A ``point`` function that holds ``p_w`` with heading ``yaw_w``."""
        sp = ned_setpoint(p_w, np.zeros(3), np.zeros(3), yaw_w, 0.0, self.cfg.origin)
        p = np.asarray(p_w, dtype=float)
        return lambda t: (sp, p, phase)

    def plan_point(self, t0: float):
        """A ``point`` function streaming the plan from stream time ``t0``."""
        def point(t: float):
            tp = self.plan.start_time + (t - t0)
            w = self.plan.world(np.array([tp]))
            sp = ned_setpoint(w.position[0], w.velocity[0], w.acceleration[0], float(w.yaw[0]),
                              float(w.yaw_rate[0]), self.cfg.origin)
            return sp, w.position[0], str(self.plan.phase_at(np.array([tp]))[0])
        return point

    # --- the sequence -----------------------------------------------------------------

    def connect(self) -> None:
        """Wait for the vehicle, ask for telemetry, wait for a position."""
        self.link.wait_heartbeat(self.cfg.heartbeat_wait, self._idle)
        s = self.link.state
        self.progress.milestone(f"heartbeat from system {s.system} ({self.profile.name}), mode {s.mode}, "
                                f"{'armed' if s.armed else 'disarmed'}")
        self.encoder.target_system = self.link.target_system
        self.link.request_interval(mavlink.MAVLINK_MSG_ID_LOCAL_POSITION_NED, self.cfg.telemetry_rate)
        self.link.request_interval(mavlink.MAVLINK_MSG_ID_ATTITUDE, 10.0)
        # ArduPilot sends no LOCAL_POSITION_NED until its EKF has an origin: as long as arming may take
        self.wait_until(lambda: self.link.state.local_position is not None, self.cfg.arm_timeout,
                        "waiting for LOCAL_POSITION_NED (does the vehicle have a position estimate?)")

    def _idle(self) -> None:
        self.link.beat(time.monotonic())
        self.link.poll()

    def set_mode(self, name: str) -> None:
        """Request mode ``name`` (re-sent every second) until the heartbeat reports it."""
        last = [-math.inf]

        def done() -> bool:
            if self.link.state.mode == name:
                return True
            self.link.require_accepted(mavlink.MAV_CMD_DO_SET_MODE, f"mode {name}")
            if time.monotonic() - last[0] > 1.0:
                self.link.request_mode(name)
                last[0] = time.monotonic()
            return False
        self.wait_until(done, self.cfg.command_timeout, f"switching to {name}")
        self.progress.milestone(f"mode {name}")

    def arm(self) -> None:
        """Arm, retrying every 2 s while the vehicle refuses (pre-arm checks still failing)."""
        last, refusals = [-math.inf], set()

        def done() -> bool:
            if self.link.state.armed:
                return True
            result = self.link.ack(mavlink.MAV_CMD_COMPONENT_ARM_DISARM)
            if result not in (None, mavlink.MAV_RESULT_ACCEPTED) and result not in refusals:
                refusals.add(result)
                self.progress.milestone(f"arming refused ({result_name(result)}); retrying until --arm-timeout")
            if time.monotonic() - last[0] > 2.0:
                self.link.command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1.0)
                last[0] = time.monotonic()
            return False
        self.wait_until(done, self.cfg.arm_timeout, "arming")
        self.progress.milestone("armed")

    def altitude(self) -> float:
        """The vehicle's height above its local origin (-z of LOCAL_POSITION_NED), m."""
        return -float(self.link.state.local_position.z)

    def takeoff(self, altitude: float) -> None:
        """ArduPilot: MAV_CMD_NAV_TAKEOFF to ``altitude`` m above the local origin, and wait."""
        lp = self.link.state.local_position
        target = position_ned_to_w([lp.x, lp.y, -altitude], self.cfg.origin)
        self.begin("takeoff", self.hold_point(target, self.yaw_w(0.0)), streamed=False)
        self.link.command(mavlink.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, altitude)
        self.progress.milestone(f"takeoff to {altitude:.2f} m")

        def done() -> bool:
            self.link.require_accepted(mavlink.MAV_CMD_NAV_TAKEOFF, "the takeoff")
            return self.altitude() >= altitude - 0.25
        self.wait_until(done, self.cfg.takeoff_timeout, "taking off", stream_time=True)

    def prepare(self) -> None:
        """Bring the vehicle, armed and in its offboard mode, into the air near the start."""
        start_w, start_yaw = self.plan_start()
        if self.profile.prestream:
            here = self.position_w()
            self.begin("prestream", self.hold_point(here, self.yaw_w(start_yaw)))
            t0 = self.segments[-1].t0
            self.wait_until(lambda: self.clock.now() - t0 >= PX4_PRESTREAM, PX4_PRESTREAM + 5.0, "pre-streaming",
                            stream_time=True)
        self.set_mode(self.profile.offboard_mode)
        self.engaged = True
        self.arm()
        if self.profile.takeoff_command and self.altitude() < 0.5:  # on the ground
            start_altitude = -float(position_w_to_ned(start_w, self.cfg.origin)[2])
            self.takeoff(max(start_altitude, self.cfg.min_takeoff_altitude))

    def plan_start(self) -> Tuple[np.ndarray, float]:
        """The plan's first position (W) and yaw."""
        w = self.plan.world(np.array([self.plan.start_time]))
        return w.position[0], float(w.yaw[0])

    def approach_and_settle(self) -> None:
        """Fly to the plan's start on a minimum-jerk path, then hold it until settled."""
        start_w, start_yaw = self.plan_start()
        here = self.position_w()
        path = ApproachPath(approach_waypoints(here, self.yaw_w(start_yaw), start_w, start_yaw, climb_first=True),
                            self.cfg.approach_speed)
        self.progress.milestone(f"approach to the start: {path.length:.2f} m in {path.duration:.1f} s")
        t0 = self.clock.now()
        self.begin("approach", lambda t: self._path_point(path, t - t0), t0=t0)
        self.wait_until(lambda: self.clock.now() - t0 >= path.duration, path.duration + 10.0, "approach",
                        stream_time=True)
        self.begin("settle", self.hold_point(start_w, start_yaw))
        since = [None]

        def settled() -> bool:
            close = (np.linalg.norm(self.position_w() - start_w) <= self.cfg.settle_tolerance
                     and np.linalg.norm(self.velocity_w()) <= self.cfg.settle_speed)
            since[0] = (since[0] if since[0] is not None else self.clock.now()) if close else None
            return since[0] is not None and self.clock.now() - since[0] >= self.cfg.settle_time
        self.wait_until(settled, self.cfg.settle_timeout, "settling at the start "
                        f"(within {self.cfg.settle_tolerance:g} m and {self.cfg.settle_speed:g} m/s)",
                        stream_time=True)
        self.progress.milestone("settled at the start")

    def _path_point(self, path: ApproachPath, t: float):
        q = path.at(t)
        return ned_setpoint(q.position, q.velocity, q.acceleration, q.yaw, q.yaw_rate, self.cfg.origin), q.position, "-"

    def stream_plan(self) -> None:
        """Stream the plan in real time, then hold its final setpoint."""
        duration = self.plan.end_time - self.plan.start_time
        self.progress.milestone(f"streaming the plan: {duration:.2f} s at {self.cfg.rate:g} Hz")
        t0 = self.clock.now()
        self.begin("plan", self.plan_point(t0), t0=t0)
        self.plan_stream_start = t0
        self.wait_until(lambda: self.clock.now() - t0 >= duration, duration + 10.0, "streaming",
                        stream_time=True)
        end = self.plan.world(np.array([self.plan.end_time]))
        self.begin("hold", self.hold_point(end.position[0], float(end.yaw[0]), phase="-"))
        t0 = self.segments[-1].t0
        self.wait_until(lambda: self.clock.now() - t0 >= self.cfg.hold_time, self.cfg.hold_time + 10.0,
                        "holding the final setpoint", stream_time=True)

    def finish(self) -> None:
        """Stop streaming; PX4 goes to HOLD first (it would fail-safe without a stream)."""
        self.engaged = False
        if self.profile.prestream:
            self.set_mode(self.profile.hold_mode)  # still streaming the final point meanwhile
        if self.segments:
            self.segments[-1].streamed = False

    def abort(self, reason: Exception) -> None:
        """Stop streaming and ask for the hold mode once, unless a deliberate mode was chosen."""
        self.engaged = False
        if self.segments:
            self.segments[-1].streamed = False
        mode = self.link.state.mode
        if isinstance(reason, VehicleAbortError) and mode in DELIBERATE_MODES + (self.profile.hold_mode,):
            return
        try:  # "when the link allows": one attempt, no waiting on a link that may be dead
            self.link.request_mode(self.profile.hold_mode)
        except OSError:
            pass

    def run(self) -> None:
        """The whole sequence; on any failure, :meth:`abort` then re-raise."""
        try:
            self.connect()
            self.prepare()
            self.approach_and_settle()
            self.stream_plan()
            self.finish()
        except (LinkLostError, VehicleAbortError, KeyboardInterrupt) as exc:
            self.abort(exc)
            raise

    def plan_time(self, t_stream: float) -> float:
        """Plan time of a stream-clock time (relative to the start of the plan stage)."""
        t0 = self.plan_stream_start if self.plan_stream_start is not None else (
            self.recorder.rows[-1].t if self.recorder.rows else 0.0)
        return self.plan.start_time + t_stream - t0


__all__ = ["Flight", "FlyConfig", "Segment", "ned_setpoint", "DELIBERATE_MODES"]
