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
from dataclasses import dataclass, field, replace
from typing import Callable, List, Optional, Tuple

import numpy as np

from ..autopilot.parameters import ParameterNeed, ParameterSession, check_configurable, refusal_message, unmet
from ..autopilot.profiles import AutopilotProfile
from ..errors import LinkLostError, PlanRefusedError, VehicleAbortError
from ..setpoints.demands import PlanDemands
from ..setpoints.trajectory import PlanTrajectory
from ..transport.dialect import mavlink
from ..transport.frames import (LocalOrigin, NedSetpoint, SetpointEncoder, position_ned_to_w, position_w_to_ned,
                                 vector_ned_to_w, vector_w_to_ned, yaw_ned_to_w, yaw_rate_w_to_ned, yaw_w_to_ned)
from ..transport.attitude import euler_ned_to_r, quaternion_ned_to_r, rates_frd_to_flu
from ..transport.link import VehicleLink, result_name
from .approach import ApproachPath, approach_waypoints, yaw_or
from .clock import VehicleClock
from .attitude_loop import AttitudeLoop, LoopGains, attitude_target_message
from .corrections.drag import DragModel, drag_acceleration
from .corrections.drag_tilt import drag_tilt_offset, peak_drag_tilt
from .corrections.learned_correction import LearnedCorrection
from .corrections.reanchoring import ReanchorSchedule, Reanchoring
from .corrections.closure_loop import ClosureLoop, ClosureLoopSettings
from .grasp import GraspReference
from .progress import FlightProgress
from .track import TRUTH, FlightRecorder, TrackRow
from .corrections.start_correction import StartCorrection
from .external_position import ExternalPositionSource, make_source, odometry_message
from .truth import LocalTruth, SimStateOfHil
from .velocity_consistency import VelocityConsistency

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
    configure_autopilot: bool = False  # set the parameters the plan needs (restored afterwards)
    airframe_rate_gains: bool = False  # also ask for the simulated airframe's rate gains (--airframe-rate-gains)
    start_correction: bool = False     # plan streamed from the measured state (start_correction.py)
    lead: float = 0.0                  # s the position setpoints run ahead of the plan (--lead)
    accel_lead: float = 0.0            # s the acceleration fed forward runs further ahead (--accel-lead)
    drag: DragModel = field(default_factory=DragModel)  # fed forward during the plan
    drag_tilt: bool = False            # shift the setpoints so the gripper stays on the plan's path (drag_tilt.py)
    learned: Optional[LearnedCorrection] = None  # --learn-from: earlier flights' error taken out (learned_correction.py)
    reanchor: Optional[ReanchorSchedule] = None  # --reanchor: the setpoint re-anchored before the closure (reanchoring.py)
    closure_loop: Optional[ClosureLoopSettings] = None  # --closure-loop: the gripper's error closed on (closure_loop.py)
    gains: LoopGains = field(default_factory=LoopGains)  # of --control attitude
    velocity_window: float = 0.0       # s; > 0: the loop's velocity made consistent with the position (velocity_consistency.py)
    control: str = "position"          # position: setpoints through GUIDED/OFFBOARD; attitude: our SE(3) loop
    external_position: Optional[str] = None  # --external-position SOURCE (external_position.py)
    external_noise: float = 0.005      # m, 1 sigma: added to (sitl-truth) and declared with each fix
    external_delay: float = 0.015      # s, the source's latency (EKF2_EV_DELAY is checked against it)
    external_velocity_noise: Optional[float] = None  # m/s, 1 sigma; None: the source's velocity not fused
    external_agreement: float = 0.1    # m: the estimate follows the source when this close for settle_time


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
                 encoder: SetpointEncoder, progress: FlightProgress, demands: Optional[PlanDemands] = None,
                 grasp: Optional[GraspReference] = None) -> None:
        self.plan = trajectory
        self.demands = demands
        vehicle = trajectory.summary.get("vehicle", {})
        self.mass, self.gravity = float(vehicle.get("mass", 1.0)), float(vehicle.get("gravity", 9.81))
        self.grasp = grasp
        self.params = ParameterSession(link, self.wait_until, progress.milestone)
        self.parameters: dict = {}  # what flight.json reports about the autopilot's parameters
        self.truth = LocalTruth()
        self.external: Optional[ExternalPositionSource] = make_source(
            config.external_position, self.truth, config.external_noise, config.external_delay,
            velocity_noise=config.external_velocity_noise)
        self.external_fix = None  # the last fix forwarded (NED)
        self.loop: Optional[AttitudeLoop] = None
        self.velocity_consistency: Optional[VelocityConsistency] = (
            VelocityConsistency(config.velocity_window)
            if config.control == "attitude" and config.velocity_window > 0.0 else None)
        self.correction: Optional[StartCorrection] = None
        self.reanchoring: Optional[Reanchoring] = None  # --reanchor's anchors, made while streaming
        self.closure_loop: Optional[ClosureLoop] = (None if config.closure_loop is None or grasp is None else
                                                    ClosureLoop.for_plan(config.closure_loop, trajectory,
                                                                         grasp.offset_body, self.gravity))
        self._thrust_tilt: Optional[float] = None  # thrust_tilt()'s answer: it samples the whole plan
        self.start_offset: Optional[dict] = None  # what flight.json reports about the start correction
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
            if seg.stage == "plan" and self.loop is not None:
                self.link.send(self._attitude_target(stamp_ms))
            else:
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
        kind = msg.get_type()
        if kind == "GPS_GLOBAL_ORIGIN":
            self.truth.set_origin(msg.latitude, msg.longitude, msg.altitude)
        if self.external is not None:
            self._forward_external(msg)
        if kind == "SIM_STATE":
            self._on_truth(msg)
            return
        if kind == "HIL_STATE_QUATERNION":  # PX4 SIH's ground truth
            self._on_truth(SimStateOfHil(msg))
            return
        if stamp is None:
            return
        t = stamp / 1000.0
        self.clock.observe(t)
        if kind != "LOCAL_POSITION_NED" or not self.segments:
            return
        seg = self._segment_at(t)
        sp, ref, phase = seg.point(t)
        p = position_ned_to_w([msg.x, msg.y, msg.z], self.cfg.origin)
        v = vector_ned_to_w([msg.vx, msg.vy, msg.vz])
        if seg.stage == "plan" and self.reanchoring is not None:  # offsets from the setpoint streamed for t
            self.reanchoring.observe(self.plan_time(t), p - position_ned_to_w(sp.position, self.cfg.origin),
                                     v - vector_ned_to_w(sp.velocity), self.progress.milestone)
        if self.velocity_consistency is not None:
            self.velocity_consistency.observe(t, p, v)
        row = self.recorder.add(t, seg.stage, phase, p, v, ref)
        att = self.link.state.attitude
        if att is not None:  # one rotation per report, for the grasp's errors and the closure loop
            r_w = euler_ned_to_r(att.roll, att.pitch, att.yaw)
            self._grasp_errors(row, r_w, rates_frd_to_flu([att.rollspeed, att.pitchspeed, att.yawspeed]))
            if seg.stage == "plan" and self.closure_loop is not None:
                self.closure_loop.observe(self.plan_time(t), p, r_w)
        if seg.stage == "plan":
            self._last_error = row.error
            self._max_error = row.error if self._max_error is None else max(self._max_error, row.error)

    def _forward_external(self, msg: object) -> None:
        """Send the external position source's fix, if ``msg`` gives one, as ODOMETRY."""
        fix = self.external.on_message(msg)
        if fix is None:
            return
        down_offset = 0.0  # what is added to the fix's z on the wire
        if self.profile.external_height_from_msl and self.truth.origin is not None:
            down_offset = -self.truth.origin[2]  # z below mean sea level, not below the origin
        self.link.send(odometry_message(fix, int(self.clock.now() * 1e6), self.external.noise, down_offset,
                                        self.external.velocity_noise))
        self.external.sent += 1
        self.external_fix = fix

    def _attitude_target(self, stamp_ms: int):
        """SET_ATTITUDE_TARGET from our loop on the latest telemetry, extrapolated to ``stamp_ms``."""
        lp, att = self.link.state.local_position, self.link.state.attitude
        t = stamp_ms / 1000.0
        latency = min(max(t - lp.time_boot_ms / 1000.0, 0.0), 0.1)
        p = position_ned_to_w([lp.x, lp.y, lp.z], self.cfg.origin)
        v = vector_ned_to_w([lp.vx, lp.vy, lp.vz])
        if self.velocity_consistency is not None:  # the velocity of the position the loop is judged on
            v = v + self.velocity_consistency.bias()
        cmd = self.loop.command(self.plan_time(t), p + v * latency, v, euler_ned_to_r(att.roll, att.pitch, att.yaw))
        return attitude_target_message(self.encoder, stamp_ms, cmd)

    def _make_loop(self) -> Optional[AttitudeLoop]:
        """The attitude loop of ``--control attitude`` (thrust scale from the hover throttle)."""
        if self.cfg.control != "attitude":
            return None
        if self.link.state.attitude is None:
            raise VehicleAbortError("--control attitude: the vehicle sends no ATTITUDE to close the loop on")
        name = self.profile.hover_throttle_parameter
        hover = self.params.read([name])[name]
        if not 0.05 <= hover <= 0.95:
            raise VehicleAbortError(f"{name} is {hover:g}: not a hover throttle (0.05..0.95) to scale thrust by")
        # the loop's own tilt limit: the thrust's largest tilt (with the drag fed forward) + 8 deg.
        # From the plan's tilt alone it clipped PX4's transfers (18.7 deg planned, 29.6 with
        # SIH's drag, docs/flying-px4.md)
        tilt = (self.thrust_tilt() if self.demands is not None else 0.5) + math.radians(8.0)
        self.progress.milestone(f"attitude loop: full thrust {self.mass * self.gravity / hover:.1f} N "
                                f"({name} {hover:.3f}), lead {self.cfg.gains.lead:g} s, "
                                f"tilt limit {math.degrees(tilt):.1f} deg")
        return AttitudeLoop(self.plan, self.mass, self.gravity, self.mass * self.gravity / hover, tilt,
                            self.cfg.drag, self.cfg.gains,
                            gripper_offset=None if self.grasp is None else self.grasp.offset_body,
                            correction=self.correction)

    def _segment_at(self, t: float) -> Segment:
        return next((s for s in reversed(self.segments) if s.t0 <= t), self.segments[0])

    def _on_truth(self, msg: object) -> None:
        """A SIM_STATE sample (stamped on arrival) as a truth row."""
        p_ned = self.truth.position_ned(msg)
        if p_ned is None or not self.segments:
            return
        t = self.clock.now()
        seg = self._segment_at(t)
        _, ref, phase = seg.point(t)
        row = self.recorder.add(t, seg.stage, phase, position_ned_to_w(p_ned, self.cfg.origin),
                                vector_ned_to_w(self.truth.velocity_ned(msg)), ref, source=TRUTH)
        self._grasp_errors(row, quaternion_ned_to_r(self.truth.quaternion(msg)),
                           rates_frd_to_flu([msg.xgyro, msg.ygyro, msg.zgyro]))

    def _grasp_errors(self, row: TrackRow, r_w: np.ndarray, omega_body: np.ndarray) -> None:
        """Gripper-to-target position and velocity errors of a sample in the closure window."""
        if self.grasp is None or row.stage != "plan":
            return
        tp = self.plan_time(row.t)
        if not self.grasp.in_window(tp):
            return
        row.gripper_error = float(np.linalg.norm(self.grasp.gripper(row.position, r_w) - self.grasp.target(tp)))
        row.gripper_velocity_error = float(np.linalg.norm(
            self.grasp.gripper_velocity(row.velocity, r_w, omega_body) - self.grasp.target_velocity))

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
            # the setpoint is the plan --lead s ahead (the autopilot's response lag), the
            # recorded reference the plan now: where the vehicle should be
            t_cmd = min(tp + self.cfg.lead, self.plan.end_time)
            w = self.plan.world(np.array([t_cmd]))
            dp, dv, da = self._shift(t_cmd)
            p, v, a = w.position[0] + dp, w.velocity[0] + dv, w.acceleration[0] + da
            if self.cfg.accel_lead > 0.0:  # the acceleration from further ahead (--accel-lead)
                t_acc = min(t_cmd + self.cfg.accel_lead, self.plan.end_time)
                a = self.plan.world(np.array([t_acc])).acceleration[0] + self._shift(t_acc)[2]
            a_ff = a + drag_acceleration(self.cfg.drag, v, a, float(w.yaw[0]), self.mass, self.gravity)
            ref = p
            if self.cfg.lead > 0.0:
                ref = self.plan.world(np.array([tp])).position[0] + self._shift(tp)[0]
            if self.cfg.learned is not None:  # sent, not recorded: the error stays against the plan
                lp, lv, la = self.cfg.learned.at(t_cmd)
                p, v, a_ff = p + lp, v + lv, a_ff + la
            if self.reanchoring is not None:  # sent, not recorded; its acceleration --accel-lead ahead too
                rp, rv, _ = self.reanchoring.at(t_cmd)
                ra = self.reanchoring.at(min(t_cmd + self.cfg.accel_lead, self.plan.end_time))[2]
                p, v, a_ff = p + rp, v + rv, a_ff + ra
            if self.closure_loop is not None:  # sent, not recorded, like the learned correction
                cp, cv, ca = self.closure_loop.at(tp)
                p, v, a_ff = p + cp, v + cv, a_ff + ca
            sp = ned_setpoint(p, v, a_ff, float(w.yaw[0]), float(w.yaw_rate[0]), self.cfg.origin)
            return sp, ref, str(self.plan.phase_at(np.array([tp]))[0])
        return point

    @property
    def drag_tilt_active(self) -> bool:
        """Whether the plan's points carry the drag-tilt shift: ``--drag-tilt`` on, drag fed
        forward, and a gripper to keep on its path."""
        return self.cfg.drag_tilt and self.cfg.drag.active and self.grasp is not None

    def _shift(self, t: float):
        """What is added to the plan at plan time ``t``: the start correction and the
        drag-tilt shift (``--drag-tilt``), each (dp, dv, da) in W."""
        dp, dv, da = self.correction.at(t) if self.correction is not None else (0.0, 0.0, 0.0)
        if self.drag_tilt_active:
            tp, tv, ta = drag_tilt_offset(self.plan, t, self.cfg.drag, self.grasp.offset_body, self.mass, self.gravity)
            dp, dv, da = dp + tp, dv + tv, da + ta
        return dp, dv, da

    # --- the sequence -----------------------------------------------------------------

    def connect(self) -> None:
        """Wait for the vehicle, ask for telemetry."""
        self.link.wait_heartbeat(self.cfg.heartbeat_wait, self._idle)
        s = self.link.state
        self.progress.milestone(f"heartbeat from system {s.system} ({self.profile.name}), mode {s.mode}, "
                                f"{'armed' if s.armed else 'disarmed'}")
        self.encoder.target_system = self.link.target_system
        self.link.request_interval(mavlink.MAVLINK_MSG_ID_LOCAL_POSITION_NED, self.cfg.telemetry_rate)
        self.link.request_interval(mavlink.MAVLINK_MSG_ID_ATTITUDE, self.cfg.telemetry_rate)
        # the SITL's ground truth (a real vehicle sends none), and the EKF origin to place it
        truth = {"ardupilot": mavlink.MAVLINK_MSG_ID_SIM_STATE, "px4": mavlink.MAVLINK_MSG_ID_HIL_STATE_QUATERNION}
        self.link.request_interval(truth[self.profile.name], self.cfg.telemetry_rate)
        self.link.command(mavlink.MAV_CMD_REQUEST_MESSAGE, float(mavlink.MAVLINK_MSG_ID_GPS_GLOBAL_ORIGIN))
        if self.external is not None:
            self._wait_external_stream()

    def _wait_external_stream(self) -> None:
        """Wait until the external source's fixes flow (sitl-truth: it needs the EKF origin,
        asked for again every second, and the simulator's truth)."""
        last = [time.monotonic()]

        def flowing() -> bool:
            if self.truth.origin is None and time.monotonic() - last[0] > 1.0:
                self.link.command(mavlink.MAV_CMD_REQUEST_MESSAGE, float(mavlink.MAVLINK_MSG_ID_GPS_GLOBAL_ORIGIN))
                last[0] = time.monotonic()
            return self.external.sent >= 10
        self.wait_until(flowing, self.cfg.arm_timeout, f"external position ({self.external.name}): waiting for "
                        "fixes to forward (sitl-truth needs GPS_GLOBAL_ORIGIN and the simulator's truth)")
        self.progress.milestone(f"external position ({self.external.name}): forwarding fixes as ODOMETRY, "
                                f"noise {self.external.noise:g} m, latency {self.external.delay * 1000:g} ms declared")

    def wait_for_external_estimate(self) -> None:
        """Wait until the estimate follows the external source (within external_agreement for
        settle_time): the estimator has switched to it."""
        since = [None]

        def following() -> bool:
            lp, fix = self.link.state.local_position, self.external_fix
            close = (lp is not None and fix is not None and float(np.linalg.norm(
                np.array([lp.x, lp.y, lp.z]) - fix.position_ned)) <= self.cfg.external_agreement)
            since[0] = (since[0] if since[0] is not None else self.clock.now()) if close else None
            return since[0] is not None and self.clock.now() - since[0] >= self.cfg.settle_time
        self.wait_until(following, self.cfg.arm_timeout, f"the estimator following the external position "
                        f"(LOCAL_POSITION_NED within {self.cfg.external_agreement:g} m of it)", stream_time=True)
        self.progress.milestone("the estimator follows the external position")

    def wait_for_position(self) -> None:
        """Wait for the first LOCAL_POSITION_NED."""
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
        if self.profile.name == "ardupilot":  # the EKF origin is set by now (arming needs it)
            self.link.command(mavlink.MAV_CMD_REQUEST_MESSAGE, float(mavlink.MAVLINK_MSG_ID_GPS_GLOBAL_ORIGIN))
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
        if self.cfg.start_correction:  # both control paths fly the plan plus the same correction
            self.correction = self._start_correction()
        if self.cfg.reanchor is not None and self.plan.grasp_window() is not None:
            self.reanchoring = Reanchoring(self.cfg.reanchor, self.plan.grasp_window(), self.plan.start_time)
        self.loop = self._make_loop()
        self.progress.milestone(f"streaming the plan: {duration:.2f} s at {self.cfg.rate:g} Hz"
                                + (" as attitude targets" if self.loop is not None else ""))
        t0 = self.clock.now()
        self.begin("plan", self.plan_point(t0), t0=t0)
        self.plan_stream_start = t0
        self.wait_until(lambda: self.clock.now() - t0 >= duration, duration + 10.0, "streaming",
                        stream_time=True)
        end = self.plan.world(np.array([self.plan.end_time]))
        self.loop = None  # the hold is a position setpoint again
        self.begin("hold", self.hold_point(end.position[0], float(end.yaw[0]), phase="-"))
        t0 = self.segments[-1].t0
        self.wait_until(lambda: self.clock.now() - t0 >= self.cfg.hold_time, self.cfg.hold_time + 10.0,
                        "holding the final setpoint", stream_time=True)

    def _start_correction(self) -> Optional[StartCorrection]:
        """The correction from the measured state to the plan, gone by the closure (None
        without a closure window)."""
        window = self.plan.grasp_window()
        if window is None:
            return None
        start = self.plan.world(np.array([self.plan.start_time]))
        offset = self.position_w() - start.position[0]
        velocity_offset = self.velocity_w() - start.velocity[0]
        correction = StartCorrection.between(self.plan.start_time, window[0], offset, velocity_offset)
        self.start_offset = {"position_offset_m": offset.tolist(), "velocity_offset_m_s": velocity_offset.tolist(),
                             "until": window[0], "peak_acceleration_m_s2": correction.peak_acceleration()}
        self.progress.milestone(f"start correction: {np.linalg.norm(offset):.3f} m and "
                                f"{np.linalg.norm(velocity_offset):.3f} m/s off the plan's start, faded out by "
                                f"t = {window[0]:.2f} s (adds <= {self.start_offset['peak_acceleration_m_s2']:.2f} m/s^2)")
        return correction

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

    def check_parameters(self) -> None:
        """Read the parameters the plan depends on; refuse (PlanRefusedError, before arming)
        when they would reshape it, or, with ``configure_autopilot``, set them."""
        table = self.profile.parameter_table
        if table is None or self.demands is None:
            return
        needs = table(replace(self.demands, tilt=self.thrust_tilt()), self.cfg.control)
        if self.profile.sensor_table is not None and self.external is None:
            # (with an external position source the estimator is set up for that source by its own table)
            needs += self.profile.sensor_table(self.params.read_optional)
        airframe = self._airframe_needs()
        needs += airframe
        if self.external is not None:
            needs += self.profile.external_position_table(self.external.noise, self.external.delay,
                                                          self.external.velocity_noise)
        self.parameters = {"needs": [n.describe() for n in needs], "configure": self.cfg.configure_autopilot}
        if self.cfg.airframe_rate_gains and not airframe:
            self.parameters["airframe_rate_gains"] = "not asked: the vehicle is not the airframe they were measured on"
        if self.external is not None:
            self._check_boot_parameters()
        check_configurable(needs)
        current = self.params.read([n.name for n in needs])
        self.parameters["before"] = current
        missing = unmet(needs, current)
        if not missing:
            self.progress.milestone("autopilot parameters: the plan's needs are met")
            return
        if not self.cfg.configure_autopilot:
            refused = [(need, value) for need, value in missing if not need.advisory]
            for need, value in missing:
                if need.advisory:
                    self.progress.milestone(f"note: {need.name} is {value:g}, {need.describe()} would "
                                            f"describe the sensor ({need.why}); --configure-autopilot sets it")
            if refused:
                raise PlanRefusedError(refusal_message(refused))
            return
        for line in self.params.apply(needs, current):
            self.progress.milestone(f"set {line}")
        self.parameters["set"] = {name: self.link.state.params.get(name) for name in self.params.changed}

    def _airframe_needs(self) -> List[ParameterNeed]:
        """``--airframe-rate-gains``: the simulated airframe's rate gains (the profile's
        airframe table), or none, said as a note, when the vehicle is not the airframe they
        were measured on: the user asked for them, so their absence is not left silent."""
        if not self.cfg.airframe_rate_gains or self.profile.airframe_table is None:
            return []
        needs = self.profile.airframe_table(self.params.read_optional, self.cfg.control)
        if not needs:
            self.progress.milestone("note: --airframe-rate-gains: the vehicle is not PX4's SIH airframe they were "
                                    "measured on (SYS_AUTOSTART, SIH_*); its rate gains are left as they are")
        return needs

    def thrust_tilt(self) -> float:
        """The largest tilt of the thrust the plan needs, rad: the plan's own, or, with drag
        fed forward, that of the thrust which also carries the drag (the autopilot's tilt limit
        and the attitude loop's must let it through). On the attitude path only where the
        profile says so (``attitude_tilt_with_drag``: PX4, whose SIH drag adds 11-12 deg; the
        ArduCopter SITL's 3 deg stay within the loop's 8 deg margin, as it was measured).
        Computed once: the parameter table and the attitude loop both ask for it before arming."""
        if self._thrust_tilt is None:
            with_drag = self.cfg.drag.active and (self.cfg.control != "attitude" or self.profile.attitude_tilt_with_drag)
            self._thrust_tilt = (max(self.demands.tilt, peak_drag_tilt(self.plan, self.cfg.drag, self.mass, self.gravity))
                                 if with_drag else self.demands.tilt)
        return self._thrust_tilt

    def _check_boot_parameters(self) -> None:
        """Warn (never set) about what the estimator reads at boot only for the external source."""
        table = self.profile.external_boot_table
        if table is None:
            return
        boot = table(self.external.delay)
        current = self.params.read(sorted({n.name for n in boot}))
        warnings = [f"{n.name} is {value:g}, the external position wants {n.describe()} ({n.why})"
                    for n, value in unmet(boot, current)]
        self.parameters["boot"] = {"values": current, "warnings": warnings}
        for line in warnings:
            self.progress.milestone(f"warning: {line}")

    def restore_parameters(self) -> List[str]:
        """Write back what :meth:`check_parameters` changed; the failures (also in flight.json)."""
        if not self.params.changed:
            return []
        failures = self.params.restore()
        self.parameters["restored"] = not failures
        self.parameters["restore_failures"] = failures
        if not failures:
            self.progress.milestone("autopilot parameters restored")
        return failures

    def run(self) -> None:
        """The whole sequence; on any failure, :meth:`abort` then re-raise. The parameters
        set for the flight are restored in every case; a failed restore after a completed
        flight is a VehicleAbortError."""
        try:
            self.connect()
            self.check_parameters()  # before the EKF is ready: a refusal needs no position
            self.wait_for_position()
            if self.external is not None:
                self.wait_for_external_estimate()
            self.prepare()
            self.approach_and_settle()
            self.stream_plan()
            self.finish()
        except (LinkLostError, VehicleAbortError, KeyboardInterrupt) as exc:
            self.abort(exc)
            self._restore_after_abort()
            raise
        except PlanRefusedError:
            self._restore_after_abort()
            raise
        failures = self.restore_parameters()
        if failures:
            raise VehicleAbortError("; ".join(failures))

    def _restore_after_abort(self) -> None:
        try:
            for line in self.restore_parameters():
                self.progress.milestone(f"warning: {line}")
        except KeyboardInterrupt:  # a second Ctrl-C: say what is left changed
            self.progress.milestone("warning: parameters not restored: " + ", ".join(self.params.changed))

    def plan_time(self, t_stream: float) -> float:
        """Plan time of a stream-clock time (relative to the start of the plan stage)."""
        t0 = self.plan_stream_start if self.plan_stream_start is not None else (
            self.recorder.rows[-1].t if self.recorder.rows else 0.0)
        return self.plan.start_time + t_stream - t0


__all__ = ["Flight", "FlyConfig", "Segment", "ned_setpoint", "DELIBERATE_MODES"]
