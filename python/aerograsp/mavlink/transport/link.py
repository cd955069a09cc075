"""The MAVLink link to one vehicle: heartbeats both ways, vehicle state, commands, link loss.

The link is polled, never threaded: the flight loop calls :meth:`VehicleLink.poll` between
setpoints, so that every decision (and every timeout) happens in one place. Timeouts are
measured on the wall clock (``time.monotonic``), whatever the stream clock's speed-up.

Link loss: the vehicle is considered lost when nothing at all has been heard from it for
``link_timeout`` seconds (default 1 s) once its LOCAL_POSITION_NED stream has started (we
ask for it at tens of Hz, so silence then means a dead link, not a slow one), or when no
HEARTBEAT has arrived for ``heartbeat_timeout`` seconds (default 3 s: two missed beats of a
1 Hz heartbeat; before the stream starts, this is the only rule).
"""
from __future__ import annotations

import struct
import time
from dataclasses import dataclass, field
from typing import Callable, Dict, List, Optional

from ... import _core
from ..autopilot.profiles import AutopilotProfile
from ..errors import LinkLostError, VehicleAbortError
from .dialect import mavlink, mavutil

#: Our own identity: a companion computer (MAV_COMP_ID_ONBOARD_COMPUTER) of a ground system.
SOURCE_SYSTEM = 255
SOURCE_COMPONENT = mavlink.MAV_COMP_ID_ONBOARD_COMPUTER


@dataclass
class VehicleState:
    """What the link knows about the vehicle (None until first heard)."""

    system: Optional[int] = None
    autopilot: Optional[int] = None
    mav_type: Optional[int] = None
    mode: Optional[str] = None
    armed: bool = False
    last_heartbeat: Optional[float] = None    # wall clock, s
    last_message: Optional[float] = None      # wall clock, s
    local_position: Optional[object] = None   # last LOCAL_POSITION_NED
    attitude: Optional[object] = None         # last ATTITUDE
    acks: Dict[int, List[int]] = field(default_factory=dict)  # command -> results received
    params: Dict[str, float] = field(default_factory=dict)    # name -> value of its last PARAM_VALUE
    param_types: Dict[str, int] = field(default_factory=dict)  # name -> MAV_PARAM_TYPE of its last PARAM_VALUE
    sim_state: Optional[object] = None        # last SIM_STATE (a simulator's ground truth)


#: MAV_PARAM_TYPEs of integer parameters (PX4 sends and takes them bytewise in the float field).
INT_PARAM_TYPES = (mavlink.MAV_PARAM_TYPE_INT8, mavlink.MAV_PARAM_TYPE_UINT8, mavlink.MAV_PARAM_TYPE_INT16,
                   mavlink.MAV_PARAM_TYPE_UINT16, mavlink.MAV_PARAM_TYPE_INT32, mavlink.MAV_PARAM_TYPE_UINT32)


def int32_as_float(value: int) -> float:
    """The float whose 4 bytes are those of the int32 ``value`` (MAVLink's bytewise encoding)."""
    return struct.unpack("<f", struct.pack("<i", value))[0]


def float_as_int32(value: float) -> int:
    """The int32 whose 4 bytes are those of the float ``value`` (the inverse of :func:`int32_as_float`)."""
    return struct.unpack("<i", struct.pack("<f", value))[0]


def _is_vehicle_heartbeat(msg: object) -> bool:
    # Ground stations, companion computers and gimbals beat too; only an autopilot counts.
    return (msg.autopilot != mavlink.MAV_AUTOPILOT_INVALID and msg.type not in
            (mavlink.MAV_TYPE_GCS, mavlink.MAV_TYPE_ONBOARD_CONTROLLER, mavlink.MAV_TYPE_GIMBAL))


class VehicleLink:
    """A pymavlink connection to the vehicle at ``url`` (``udpin:``, ``udpout:``, ``tcp:``, serial)."""

    def __init__(self, url: str, profile: AutopilotProfile, *, target_system: Optional[int] = None,
                 target_component: int = 1, link_timeout: float = 1.0, heartbeat_timeout: float = 3.0,
                 on_message: Optional[Callable[[object], None]] = None, log: Callable[[str], None] = print) -> None:
        self.url = url
        self.profile = profile
        self.target_component = target_component
        self.link_timeout = link_timeout
        self.heartbeat_timeout = heartbeat_timeout
        self.state = VehicleState(system=target_system)
        self.on_message = on_message
        self.log = log
        self._wanted_system = target_system
        self._conn = None
        self._next_own_heartbeat = 0.0

    # --- connection ---------------------------------------------------------------------

    def connect(self) -> None:
        """Open the connection; InvalidParameterError('--connect') if pymavlink cannot."""
        try:
            self._conn = mavutil.mavlink_connection(self.url, source_system=SOURCE_SYSTEM,
                                                    source_component=SOURCE_COMPONENT, autoreconnect=False)
        except Exception as exc:  # pymavlink raises anything from ValueError to OSError here
            raise _core.InvalidParameterError(f"--connect: cannot open {self.url!r}: {exc}", "--connect") from None

    def close(self) -> None:
        """Close the connection (idempotent)."""
        if self._conn is not None:
            try:
                self._conn.close()
            finally:
                self._conn = None

    @property
    def target_system(self) -> int:
        """The vehicle's system id (known after :meth:`wait_heartbeat`)."""
        return self.state.system if self.state.system is not None else 1

    # --- sending ------------------------------------------------------------------------

    def send(self, msg: "mavlink.MAVLink_message") -> None:
        """Send one message (pymavlink packs it with our ids and the next sequence number)."""
        self._conn.mav.send(msg)

    def beat(self, now: float) -> None:
        """Send our own 1 Hz HEARTBEAT when due: it tells a udpin vehicle where we are and
        keeps the autopilot's ground-station link alive."""
        if now >= self._next_own_heartbeat:
            self._conn.mav.heartbeat_send(mavlink.MAV_TYPE_ONBOARD_CONTROLLER, mavlink.MAV_AUTOPILOT_INVALID, 0, 0,
                                          mavlink.MAV_STATE_ACTIVE)
            self._next_own_heartbeat = now + 1.0

    def command(self, command: int, *params: float) -> None:
        """Send COMMAND_LONG ``command`` with up to 7 params (the rest 0); see :meth:`wait_ack`."""
        p = list(params) + [0.0] * (7 - len(params))
        self.state.acks.pop(command, None)
        self._conn.mav.command_long_send(self.target_system, self.target_component, command, 0, *p)

    def request_interval(self, message_id: int, rate_hz: float) -> None:
        """Ask for ``message_id`` at ``rate_hz`` (MAV_CMD_SET_MESSAGE_INTERVAL, interval in µs)."""
        self.command(mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, float(message_id), 1e6 / rate_hz)

    def request_param(self, name: str) -> None:
        """Ask for parameter ``name`` (PARAM_REQUEST_READ by name); the answer is a PARAM_VALUE."""
        self._conn.mav.param_request_read_send(self.target_system, self.target_component, name.encode("ascii"), -1)

    def set_param(self, name: str, value: float) -> None:
        """PARAM_SET ``name`` = ``value``. ArduPilot: REAL32 (it converts to the parameter's own
        type and answers with a PARAM_VALUE of the value it now holds). PX4 takes the 4 bytes
        of param_value as they are (MAVLink's bytewise encoding): an integer parameter (its type
        known from a PARAM_VALUE read before) is sent as INT32 bytes, never as a float's bytes."""
        kind = self.state.param_types.get(name, mavlink.MAV_PARAM_TYPE_REAL32)
        if self._bytewise() and kind in INT_PARAM_TYPES:
            self._conn.mav.param_set_send(self.target_system, self.target_component, name.encode("ascii"),
                                          int32_as_float(int(round(value))), mavlink.MAV_PARAM_TYPE_INT32)
            return
        self._conn.mav.param_set_send(self.target_system, self.target_component, name.encode("ascii"), float(value),
                                      mavlink.MAV_PARAM_TYPE_REAL32)

    def _bytewise(self) -> bool:
        return self.profile.autopilot_id == mavlink.MAV_AUTOPILOT_PX4

    def request_mode(self, name: str) -> None:
        """Ask for mode ``name`` (MAV_CMD_DO_SET_MODE with the profile's parameters)."""
        self.command(mavlink.MAV_CMD_DO_SET_MODE, *self.profile.set_mode_params(name))

    # --- receiving ----------------------------------------------------------------------

    def poll(self, max_messages: int = 1000) -> int:
        """Handle every message waiting (at most ``max_messages``); returns how many."""
        for count in range(max_messages):
            try:
                msg = self._conn.recv_msg()
            except OSError:  # a TCP peer that went away: silence, which check_alive judges
                msg = None
            if msg is None:
                return count
            self._handle(msg, time.monotonic())
        return max_messages

    def _handle(self, msg: object, now: float) -> None:
        kind = msg.get_type()
        if kind == "BAD_DATA":
            return
        if kind == "HEARTBEAT" and _is_vehicle_heartbeat(msg) and self.state.system is None:
            self.state.system = msg.get_srcSystem()  # the first autopilot heard is ours
        if msg.get_srcSystem() != self.state.system:
            return
        self.state.last_message = now
        if kind == "HEARTBEAT" and _is_vehicle_heartbeat(msg):
            self._on_heartbeat(msg, now)
        elif kind == "COMMAND_ACK":
            self.state.acks.setdefault(msg.command, []).append(msg.result)
        elif kind == "LOCAL_POSITION_NED":
            self.state.local_position = msg
        elif kind == "ATTITUDE":
            self.state.attitude = msg
        elif kind == "PARAM_VALUE":
            name = msg.param_id.decode("ascii", "replace") if isinstance(msg.param_id, bytes) else msg.param_id
            name = name.rstrip("\x00")
            value = float(msg.param_value)
            if self._bytewise() and msg.param_type in INT_PARAM_TYPES:
                value = float(float_as_int32(value))
            self.state.params[name] = value
            self.state.param_types[name] = int(msg.param_type)
        elif kind == "SIM_STATE":
            self.state.sim_state = msg
        elif kind == "STATUSTEXT":
            self.log(f"vehicle: {msg.text}")
        if self.on_message is not None:
            self.on_message(msg)

    def _on_heartbeat(self, msg: object, now: float) -> None:
        s = self.state
        s.last_heartbeat = now
        s.autopilot, s.mav_type = msg.autopilot, msg.type
        s.armed = bool(msg.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED)
        s.mode = self.profile.mode_name(msg.base_mode, msg.custom_mode)

    def check_alive(self, now: float) -> None:
        """Raise :class:`LinkLostError` when the vehicle has gone silent (see the module doc)."""
        s = self.state
        streaming = s.local_position is not None
        if streaming and s.last_message is not None and now - s.last_message > self.link_timeout:
            raise LinkLostError(f"nothing heard from the vehicle for {now - s.last_message:.1f} s "
                                f"(> {self.link_timeout:g} s)")
        if s.last_heartbeat is not None and now - s.last_heartbeat > self.heartbeat_timeout:
            raise LinkLostError(f"no HEARTBEAT from the vehicle for {now - s.last_heartbeat:.1f} s "
                                f"(> {self.heartbeat_timeout:g} s)")

    def wait_heartbeat(self, timeout: float, service: Callable[[], None]) -> None:
        """Block (calling ``service`` meanwhile) until the vehicle's first heartbeat."""
        deadline = time.monotonic() + timeout
        while self.state.last_heartbeat is None:
            if time.monotonic() > deadline:
                raise LinkLostError(f"no autopilot HEARTBEAT on {self.url} within {timeout:g} s")
            service()
            time.sleep(0.01)
        if self.state.autopilot != self.profile.autopilot_id:
            raise _core.InvalidParameterError(
                f"--autopilot: the vehicle's heartbeat says autopilot {self.state.autopilot} "
                f"({_autopilot_name(self.state.autopilot)}), not {self.profile.name}", "--autopilot")

    def ack(self, command: int) -> Optional[int]:
        """The last COMMAND_ACK result received for ``command`` since it was sent, if any."""
        results = self.state.acks.get(command)
        return results[-1] if results else None

    def require_accepted(self, command: int, what: str) -> None:
        """Raise :class:`VehicleAbortError` if ``command`` was acknowledged with a refusal."""
        result = self.ack(command)
        if result is not None and result not in (mavlink.MAV_RESULT_ACCEPTED, mavlink.MAV_RESULT_IN_PROGRESS):
            raise VehicleAbortError(f"the vehicle refused {what} ({result_name(result)})")


def result_name(result: int) -> str:
    """MAV_RESULT_* name of a COMMAND_ACK result."""
    entry = mavlink.enums["MAV_RESULT"].get(result)
    return entry.name if entry is not None else str(result)


def _autopilot_name(autopilot: Optional[int]) -> str:
    entry = mavlink.enums["MAV_AUTOPILOT"].get(autopilot) if autopilot is not None else None
    return entry.name if entry is not None else "unknown"


__all__ = ["VehicleLink", "VehicleState", "SOURCE_SYSTEM", "SOURCE_COMPONENT", "result_name"]
