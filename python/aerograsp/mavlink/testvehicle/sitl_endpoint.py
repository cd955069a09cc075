"""The MAVLink face of the test vehicle: an ArduCopter-like endpoint around :class:`SimulatedCopter`.

It speaks as ArduCopter does on the points ``aerograsp fly`` relies on (or, with the
:data:`PX4` profile, as PX4 does on its mode numbers and OFFBOARD rules):

* HEARTBEAT: MAV_TYPE_QUADROTOR, MAV_AUTOPILOT_ARDUPILOTMEGA, ``custom_mode`` = the
  ArduCopter mode number, ``base_mode`` = CUSTOM_MODE_ENABLED | STABILIZE_ENABLED
  (| GUIDED_ENABLED in GUIDED) (| SAFETY_ARMED when armed); PX4: MAV_AUTOPILOT_PX4 and
  ``custom_mode`` = main mode << 16 | sub mode << 24 (POSCTL at start, OFFBOARD, LOITER
  = AUTO.LOITER i.e. HOLD, LAND = AUTO.LAND);
* COMMAND_LONG: MAV_CMD_DO_SET_MODE, MAV_CMD_COMPONENT_ARM_DISARM, MAV_CMD_NAV_TAKEOFF and
  MAV_CMD_SET_MESSAGE_INTERVAL, each answered with a COMMAND_ACK (ACCEPTED, DENIED or
  UNSUPPORTED); the SET_MODE message too (acknowledged with command = 11, its message id);
* SET_POSITION_TARGET_LOCAL_NED in MAV_FRAME_LOCAL_NED: converted NED -> W, the type_mask
  honoured per group (position, velocity, acceleration: each used on all three axes or
  ignored on all three; yaw; yaw rate); messages with the force bit, a partly ignored
  group, another frame, another target system or a non-finite used field are ignored;
* telemetry on simulation time: HEARTBEAT 1 Hz, ATTITUDE 10 Hz, LOCAL_POSITION_NED and
  GLOBAL_POSITION_INT 4 Hz by default (any of them changeable with
  MAV_CMD_SET_MESSAGE_INTERVAL), STATUSTEXT for takeoff and touchdown. ``time_boot_ms`` is
  simulation time.

Simulation time runs ``speedup`` times faster than the wall clock. When the computer cannot
keep up, the endpoint lets simulation time slip (it never steps faster than it can) and
says so once on stderr.
"""
from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field
from typing import Callable, Dict

import numpy as np

from ..transport.dialect import mavlink, mavutil
# Its own conversion (ned.py), not the flight code's: a wrong frame must not cancel out.
from .ned import W_TO_NED, position_ned_to_w, position_w_to_ned, vector_ned_to_w, vector_w_to_ned, yaw_ned_to_w
from .copter_model import FORCE_DISARM, MODE_NAMES, MODES, SimulatedCopter, Target
from .parameters import ParameterStore

M = mavlink
EARTH_RADIUS = 6378137.0  # m (WGS-84 equatorial), for the flat-earth GLOBAL_POSITION_INT
#: Default telemetry rates (Hz, simulation time).
DEFAULT_RATES = {M.MAVLINK_MSG_ID_HEARTBEAT: 1.0, M.MAVLINK_MSG_ID_ATTITUDE: 10.0,
                 M.MAVLINK_MSG_ID_LOCAL_POSITION_NED: 4.0, M.MAVLINK_MSG_ID_GLOBAL_POSITION_INT: 4.0}
MAX_LAG = 0.05  # s of simulation time behind the clock before we let time slip (no catch-up bursts)
CHUNK = 0.004  # s of simulation time between two looks at the link
MAX_CHUNKS = 100  # a bound on one loop iteration (MAX_LAG / CHUNK is less)
_FRD = np.diag([1.0, -1.0, -1.0])  # FLU body axes (ours) -> FRD (MAVLink's)


@dataclass
class Home:
    """Where W's origin is on Earth: latitude, longitude (deg), altitude AMSL (m)."""

    lat: float = -35.363261
    lon: float = 149.165230
    alt: float = 584.0


def attitude_ned(R_w: np.ndarray) -> "tuple[float, float, float]":
    """(roll, pitch, yaw) of the body (FRD) in NED from ``R = W_R_B`` (W ENU-like, B FLU)."""
    R = W_TO_NED @ R_w @ _FRD
    return (math.atan2(R[2, 1], R[2, 2]), -math.asin(max(-1.0, min(1.0, R[2, 0]))), math.atan2(R[1, 0], R[0, 0]))


@dataclass(frozen=True)
class EndpointProfile:
    """How one flight stack numbers its modes on the wire."""

    name: str
    autopilot_id: int
    initial_mode: str

    def custom_mode(self, mode: str) -> int:
        """HEARTBEAT custom_mode of ``mode``."""
        if self.autopilot_id == M.MAV_AUTOPILOT_PX4:
            _, main, sub = mavutil.px4_map[mode]
            return (main << 16) | (sub << 24)
        return MODES[mode]

    def mode_of_command(self, p1: float, p2: float, p3: float) -> "str | None":
        """The mode a MAV_CMD_DO_SET_MODE(p1, p2, p3) asks for (None: unknown)."""
        if not all(math.isfinite(p) for p in (p1, p2, p3)) or not int(p1) & M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED:
            return None
        if self.autopilot_id == M.MAV_AUTOPILOT_PX4:
            return next((n for n in PX4_MODES if mavutil.px4_map[n][1:] == (int(p2), int(p3))), None)
        return MODE_NAMES.get(int(p2))

    def mode_of_custom(self, custom_mode: int) -> "str | None":
        """The mode a SET_MODE custom_mode asks for."""
        if self.autopilot_id == M.MAV_AUTOPILOT_PX4:
            return self.mode_of_command(M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, (custom_mode >> 16) & 0xFF,
                                        (custom_mode >> 24) & 0xFF)
        return MODE_NAMES.get(custom_mode)


PX4_MODES = ("POSCTL", "OFFBOARD", "LOITER", "LAND")
ARDUCOPTER = EndpointProfile("ardupilot", M.MAV_AUTOPILOT_ARDUPILOTMEGA, "STABILIZE")
PX4 = EndpointProfile("px4", M.MAV_AUTOPILOT_PX4, "POSCTL")
PROFILES = {"ardupilot": ARDUCOPTER, "px4": PX4}


@dataclass
class _Stream:
    interval: float  # s (simulation time); math.inf = off
    next_due: float = 0.0


@dataclass
class SitlEndpoint:
    """Runs ``copter`` behind the pymavlink connection ``url`` (see the module doc)."""

    url: str
    copter: SimulatedCopter
    speedup: float = 1.0
    home: Home = field(default_factory=Home)
    system_id: int = 1
    component_id: int = 1
    profile: EndpointProfile = ARDUCOPTER
    parameters: ParameterStore = field(default_factory=ParameterStore)
    log: Callable[[str], None] = lambda text: print(f"[sitl] {text}", file=sys.stderr, flush=True)

    def __post_init__(self) -> None:
        self.conn = mavutil.mavlink_connection(self.url, source_system=self.system_id,
                                               source_component=self.component_id)
        self.streams: Dict[int, _Stream] = {mid: _Stream(1.0 / hz) for mid, hz in DEFAULT_RATES.items()}
        self.slipped = 0.0
        self.stopped = False
        self.copter.mode = self.profile.initial_mode
        self._handlers = {M.MAV_CMD_DO_SET_MODE: self._cmd_set_mode, M.MAV_CMD_COMPONENT_ARM_DISARM: self._cmd_arm,
                          M.MAV_CMD_NAV_TAKEOFF: self._cmd_takeoff,
                          M.MAV_CMD_SET_MESSAGE_INTERVAL: self._cmd_message_interval}

    # --- the loop -------------------------------------------------------------------------

    def run(self, duration: float = math.inf) -> None:
        """Serve until :attr:`stopped` or ``duration`` s of simulation time."""
        wall0, warned = time.monotonic(), False
        while not self.stopped and self.copter.time < duration:
            target = (time.monotonic() - wall0) * self.speedup - self.slipped
            if target - self.copter.time > MAX_LAG:
                self.slipped += target - self.copter.time - MAX_LAG
                if not warned:
                    self.log(f"cannot keep up with --speedup {self.speedup:g}: simulation time slips")
                    warned = True
            # Physics in slices of CHUNK s of simulation time, each followed by the mail and the
            # telemetry: a late loop must not run the vehicle ahead on a stale setpoint.
            for _ in range(MAX_CHUNKS):
                self.copter.advance(min(target, duration, self.copter.time + CHUNK), max_steps=1000)
                self._receive()
                self._send_telemetry()
                if self.copter.time + self.copter.dt > min(target, duration):
                    break
            time.sleep(min(0.002, self.copter.dt / self.speedup))

    def close(self) -> None:
        self.conn.close()

    # --- receiving ------------------------------------------------------------------------

    def _receive(self, max_messages: int = 500) -> None:
        for _ in range(max_messages):
            try:
                msg = self.conn.recv_msg()
            except OSError:
                return
            if msg is None:
                return
            kind = msg.get_type()
            if kind == "COMMAND_LONG" and msg.target_system in (0, self.system_id):
                self._command(msg)
            elif kind == "SET_MODE" and msg.target_system in (0, self.system_id):
                ok = (bool(msg.base_mode & M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED)
                      and self._set_mode(self.profile.mode_of_custom(msg.custom_mode)))
                self._ack(msg, M.MAVLINK_MSG_ID_SET_MODE, M.MAV_RESULT_ACCEPTED if ok else M.MAV_RESULT_DENIED)
            elif kind == "SET_POSITION_TARGET_LOCAL_NED" and msg.target_system in (0, self.system_id):
                self._position_target(msg)
            elif kind in ("PARAM_REQUEST_READ", "PARAM_SET") and msg.target_system in (0, self.system_id):
                self._parameter(msg, kind)

    def _parameter(self, msg: object, kind: str) -> None:
        """PARAM_REQUEST_READ (by name) and PARAM_SET, answered with a PARAM_VALUE (none for an
        unknown name, as ArduPilot does)."""
        name = msg.param_id.decode("ascii", "replace") if isinstance(msg.param_id, bytes) else msg.param_id
        name = name.rstrip("\x00")
        if kind == "PARAM_SET":
            if not math.isfinite(msg.param_value):
                return
            value = self.parameters.set(name, msg.param_value)
        else:
            value = self.parameters.values.get(name)
        if value is None:
            return
        names = sorted(self.parameters.values)
        self.conn.mav.param_value_send(name.encode("ascii"), float(value), M.MAV_PARAM_TYPE_REAL32, len(names),
                                       names.index(name))

    def _ack(self, msg: object, command: int, result: int) -> None:
        self.conn.mav.command_ack_send(command, result, 0, 0, msg.get_srcSystem(), msg.get_srcComponent())

    def _command(self, msg: object) -> None:
        handler = self._handlers.get(msg.command)
        result = M.MAV_RESULT_UNSUPPORTED if handler is None else handler(msg)
        self._ack(msg, msg.command, result)

    def _set_mode(self, name: "str | None") -> bool:
        if name is None or not self.copter.set_mode(name):
            return False
        self.log(f"mode {name}")
        return True

    def _cmd_set_mode(self, msg: object) -> int:
        name = self.profile.mode_of_command(msg.param1, msg.param2, msg.param3)
        if name is None:
            return M.MAV_RESULT_UNSUPPORTED
        return M.MAV_RESULT_ACCEPTED if self._set_mode(name) else M.MAV_RESULT_DENIED

    def _cmd_arm(self, msg: object) -> int:
        arm = msg.param1 == 1.0
        ok = self.copter.arm(arm, force=int(msg.param2) == FORCE_DISARM)
        if ok:
            self.log("armed" if arm else "disarmed")
        return M.MAV_RESULT_ACCEPTED if ok else M.MAV_RESULT_DENIED

    def _cmd_takeoff(self, msg: object) -> int:
        if self.profile is PX4:
            return M.MAV_RESULT_UNSUPPORTED  # not this test vehicle's PX4 flavour: take off in OFFBOARD
        return M.MAV_RESULT_ACCEPTED if self.copter.takeoff(float(msg.param7)) else M.MAV_RESULT_DENIED

    def _cmd_message_interval(self, msg: object) -> int:
        mid, interval_us = int(msg.param1), msg.param2
        if mid not in DEFAULT_RATES or not math.isfinite(interval_us):
            return M.MAV_RESULT_DENIED
        if interval_us < 0:
            interval = math.inf  # -1: stop sending it
        elif interval_us == 0:
            interval = 1.0 / DEFAULT_RATES[mid]  # 0: back to the default
        else:
            interval = max(interval_us * 1e-6, self.copter.dt)
        self.streams[mid] = _Stream(interval, self.copter.time)
        return M.MAV_RESULT_ACCEPTED

    def _position_target(self, msg: object) -> None:
        if msg.coordinate_frame != M.MAV_FRAME_LOCAL_NED or msg.type_mask & M.POSITION_TARGET_TYPEMASK_FORCE_SET:
            return
        target = target_from_message(msg)
        if target is not None:
            self.copter.set_target(target, stamp=msg.time_boot_ms / 1000.0)

    # --- telemetry ------------------------------------------------------------------------

    def _send_telemetry(self) -> None:
        t = self.copter.time
        for event in self.copter.events:
            self.conn.mav.statustext_send(M.MAV_SEVERITY_INFO, event.encode()[:50])
            self.log(event)
        self.copter.events.clear()
        for mid, stream in self.streams.items():
            if t >= stream.next_due:
                self._send(mid)
                # the next one a period later, without a burst if we fell behind
                stream.next_due = max(stream.next_due + stream.interval, t)

    def _send(self, mid: int) -> None:
        c, ms = self.copter, int(self.copter.time * 1000.0) & 0xFFFFFFFF
        s = c.state()
        p_ned, v_ned = position_w_to_ned(np.asarray(s.position)), vector_w_to_ned(np.asarray(s.velocity))
        if mid == M.MAVLINK_MSG_ID_HEARTBEAT:
            self.conn.mav.heartbeat_send(M.MAV_TYPE_QUADROTOR, self.profile.autopilot_id, self._base_mode(),
                                         self.profile.custom_mode(c.mode),
                                         M.MAV_STATE_ACTIVE if c.armed else M.MAV_STATE_STANDBY)
        elif mid == M.MAVLINK_MSG_ID_LOCAL_POSITION_NED:
            self.conn.mav.local_position_ned_send(ms, *p_ned, *v_ned)
        elif mid == M.MAVLINK_MSG_ID_ATTITUDE:
            roll, pitch, yaw = attitude_ned(np.asarray(s.attitude))
            p, q, r = np.asarray(s.omega)
            self.conn.mav.attitude_send(ms, roll, pitch, yaw, p, -q, -r)  # FLU -> FRD rates
        elif mid == M.MAVLINK_MSG_ID_GLOBAL_POSITION_INT:
            self._send_global(ms, p_ned, v_ned, attitude_ned(np.asarray(s.attitude))[2])

    def _send_global(self, ms: int, p_ned: np.ndarray, v_ned: np.ndarray, yaw: float) -> None:
        h = self.home
        lat = h.lat + math.degrees(p_ned[0] / EARTH_RADIUS)
        lon = h.lon + math.degrees(p_ned[1] / (EARTH_RADIUS * math.cos(math.radians(h.lat))))
        heading = int(round(math.degrees(yaw) * 100.0)) % 36000
        self.conn.mav.global_position_int_send(
            ms, int(round(lat * 1e7)), int(round(lon * 1e7)), int(round((h.alt - p_ned[2]) * 1000.0)),
            int(round(-p_ned[2] * 1000.0)), *(int(round(v * 100.0)) for v in v_ned), heading)

    def _base_mode(self) -> int:
        c = self.copter
        mode = M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | M.MAV_MODE_FLAG_STABILIZE_ENABLED
        if c.mode in ("GUIDED", "OFFBOARD"):
            mode |= M.MAV_MODE_FLAG_GUIDED_ENABLED
        if c.armed:
            mode |= M.MAV_MODE_FLAG_SAFETY_ARMED
        return mode


def target_from_message(msg: object) -> "Target | None":
    """The W-frame :class:`Target` of a SET_POSITION_TARGET_LOCAL_NED, or None when a used
    field is not finite (such a message is ignored, never half-applied)."""
    mask = msg.type_mask
    partial = []

    def group(bits: "tuple[int, ...]", values: "tuple[float, ...]"):
        ignored = [bool(mask & b) for b in bits]
        if any(ignored) and not all(ignored):
            partial.append(bits)  # ArduPilot needs all three axes of a group, or none
        return None if all(ignored) else np.array(values, dtype=float)

    p = group((M.POSITION_TARGET_TYPEMASK_X_IGNORE, M.POSITION_TARGET_TYPEMASK_Y_IGNORE,
               M.POSITION_TARGET_TYPEMASK_Z_IGNORE), (msg.x, msg.y, msg.z))
    v = group((M.POSITION_TARGET_TYPEMASK_VX_IGNORE, M.POSITION_TARGET_TYPEMASK_VY_IGNORE,
               M.POSITION_TARGET_TYPEMASK_VZ_IGNORE), (msg.vx, msg.vy, msg.vz))
    a = group((M.POSITION_TARGET_TYPEMASK_AX_IGNORE, M.POSITION_TARGET_TYPEMASK_AY_IGNORE,
               M.POSITION_TARGET_TYPEMASK_AZ_IGNORE), (msg.afx, msg.afy, msg.afz))
    yaw = None if mask & M.POSITION_TARGET_TYPEMASK_YAW_IGNORE else float(msg.yaw)
    rate = None if mask & M.POSITION_TARGET_TYPEMASK_YAW_RATE_IGNORE else float(msg.yaw_rate)
    used = [x for x in (p, v, a) if x is not None] + [np.array([x]) for x in (yaw, rate) if x is not None]
    if partial or not used or not all(np.all(np.isfinite(x)) for x in used):
        return None
    return Target(position=None if p is None else position_ned_to_w(p), velocity=None if v is None else vector_ned_to_w(v),
                  acceleration=None if a is None else vector_ned_to_w(a),
                  yaw=None if yaw is None else float(yaw_ned_to_w(yaw)), yaw_rate=None if rate is None else -rate)


__all__ = ["SitlEndpoint", "EndpointProfile", "ARDUCOPTER", "PX4", "PROFILES", "Home", "attitude_ned",
           "target_from_message", "DEFAULT_RATES"]
