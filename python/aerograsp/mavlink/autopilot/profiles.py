"""What differs between ArduPilot Copter and PX4 at the MAVLink level: mode numbers and names.

* ArduPilot Copter puts its mode number in HEARTBEAT ``custom_mode`` (GUIDED = 4,
  LOITER = 5, BRAKE = 17, ...; pymavlink's ``mavutil.mode_mapping_acm``) and changes mode on
  ``MAV_CMD_DO_SET_MODE(MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, number)``.
* PX4 packs a main mode and a sub mode into ``custom_mode`` (OFFBOARD = main mode 6; its
  HOLD mode is AUTO (4) / LOITER (3), which pymavlink names ``LOITER``) and changes mode on
  ``MAV_CMD_DO_SET_MODE(base_mode, main_mode, sub_mode)`` (pymavlink's ``mavutil.px4_map``).
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable, Dict, List, Optional, Tuple

from ... import _core
from ..transport.dialect import mavlink, mavutil
from .ardupilot import HOVER_THROTTLE, ardupilot_needs, ardupilot_sensor_needs
from .parameters import AirframeTable, ParameterNeed, ParameterTable, SensorTable
from .px4 import ACCEL_LEAD as PX4_ACCEL_LEAD
from .px4 import HOVER_THRUST as PX4_HOVER_THRUST
from .px4 import LOOP_HORIZONTAL_GAINS as PX4_LOOP_HORIZONTAL_GAINS
from .px4 import LOOP_LEAD as PX4_LOOP_LEAD
from .px4 import LOOP_VELOCITY_WINDOW as PX4_LOOP_VELOCITY_WINDOW
from .px4 import SETTLE_SPEED as PX4_SETTLE_SPEED
from .px4 import SETTLE_TOLERANCE as PX4_SETTLE_TOLERANCE
from .px4 import EV_HEIGHT_FROM_MSL, external_position_boot_needs, external_position_needs, px4_airframe_needs, px4_needs, px4_sensor_needs


@dataclass(frozen=True)
class AutopilotProfile:
    """One flight stack's conventions. ``offboard_mode``: the mode that follows our setpoints;
    ``hold_mode``: the mode we ask for when we stop; ``takeoff_command``: take off with
    MAV_CMD_NAV_TAKEOFF (ArduPilot) rather than by streaming setpoints (PX4);
    ``prestream``: setpoints must already be streaming when the offboard mode is requested;
    ``parameter_table``: the parameters a flight depends on (:mod:`.parameters`), None when
    the profile has none yet (then nothing is read, checked or configured);
    ``sensor_table``: needs that describe the vehicle's sensors to its estimator (advisory:
    reported, not refused, without ``--configure-autopilot``; not asked for with
    ``--external-position``, whose own table configures the estimator), None for none;
    ``settle_tolerance`` / ``settle_speed``: the defaults of ``--settle-tolerance`` /
    ``--settle-speed`` (m, m/s), from the hold noise measured on the stack's SITL;
    ``start_correction``: the default of ``--start-correction`` (the transfer in re-planned
    from the measured state, :mod:`aerograsp.mavlink.flight.start_correction`);
    ``drag_tilt``: the default of ``--drag-tilt`` (:mod:`aerograsp.mavlink.flight.corrections.drag_tilt`);
    ``closure_loop``: the default of ``--closure-loop`` (:mod:`aerograsp.mavlink.flight.corrections.closure_loop`);
    ``airframe_table``: (parameter reader, control path) -> needs of one simulated airframe
    (its rate-loop gains), empty on any other vehicle; asked for with ``--airframe-rate-gains``
    (with or without ``--external-position``); None for none;
    ``external_position_table``: (declared noise m, latency s, velocity noise m/s or None) -> the parameters that make the
    estimator fuse an external position source (``--external-position``); None where
    aerograsp does not configure one yet; ``external_height_from_msl``: the estimator takes
    the external fix's z as down from mean sea level rather than from its origin
    (:data:`~aerograsp.mavlink.autopilot.px4.EV_HEIGHT_FROM_MSL`), so the fix is sent so;
    ``external_boot_table``: (latency s) -> what the estimator reads at boot only for such a
    source (checked and warned about, never set); ``accel_lead``: the default of
    ``--accel-lead`` (s); ``loop_lead``: the default of ``--loop-lead`` (s; None: the
    loop's own default, :class:`~aerograsp.mavlink.flight.attitude_loop.LoopGains`);
    ``loop_velocity_window``: the default of ``--loop-velocity-window`` (s, 0: off;
    :mod:`aerograsp.mavlink.flight.velocity_consistency`); ``loop_horizontal_gains``: the
    loop's horizontal (kp, kd, ki) when ``--loop-gains`` is not given (None: the loop's own);
    ``attitude_tilt_with_drag``: on the attitude path too, the tilt limits (the autopilot's and
    the loop's) are those of the thrust that also carries the drag fed forward (the position
    path always does so)."""

    name: str
    autopilot_id: int
    offboard_mode: str
    hold_mode: str
    takeoff_command: bool
    prestream: bool
    parameter_table: Optional[ParameterTable] = None
    sensor_table: Optional[SensorTable] = None
    airframe_table: Optional[AirframeTable] = None
    hover_throttle_parameter: Optional[str] = None  # thrust fraction at hover (``--control attitude``)
    settle_tolerance: float = 0.1
    settle_speed: float = 0.1
    start_correction: bool = False
    drag_tilt: bool = False
    closure_loop: bool = False  # the default of --closure-loop (flight/corrections/closure_loop.py)
    external_position_table: Optional[Callable[[float, float, Optional[float]], List[ParameterNeed]]] = None
    external_height_from_msl: bool = False
    external_boot_table: Optional[Callable[[float], List[ParameterNeed]]] = None
    accel_lead: float = 0.0
    loop_lead: Optional[float] = None
    loop_velocity_window: float = 0.0
    loop_horizontal_gains: Optional[Tuple[float, float, float]] = None
    attitude_tilt_with_drag: bool = False

    def mode_name(self, base_mode: int, custom_mode: int) -> str:
        """The mode a HEARTBEAT reports, by name (``"MODE(n)"`` when unknown)."""
        if self.autopilot_id == mavlink.MAV_AUTOPILOT_PX4:
            return mavutil.interpret_px4_mode(base_mode, custom_mode)
        return mavutil.mode_mapping_acm.get(custom_mode, f"MODE({custom_mode})")

    def set_mode_params(self, name: str) -> Tuple[float, float, float]:
        """MAV_CMD_DO_SET_MODE params 1-3 for mode ``name``; InvalidParameterError if unknown."""
        return _mode_table(self)[name]

    def known_modes(self) -> Tuple[str, ...]:
        """Every mode name :meth:`set_mode_params` accepts."""
        return tuple(_mode_table(self))


def _mode_table(profile: AutopilotProfile) -> Dict[str, Tuple[float, float, float]]:
    if profile.autopilot_id == mavlink.MAV_AUTOPILOT_PX4:
        return {name: (float(b), float(main), float(sub)) for name, (b, main, sub) in mavutil.px4_map.items()}
    flag = float(mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED)
    return {name: (flag, float(number), 0.0) for number, name in mavutil.mode_mapping_acm.items()}


ARDUPILOT = AutopilotProfile("ardupilot", mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA, offboard_mode="GUIDED",
                             hold_mode="LOITER", takeoff_command=True, prestream=False,
                             parameter_table=ardupilot_needs, sensor_table=ardupilot_sensor_needs,
                             hover_throttle_parameter=HOVER_THROTTLE)
PX4 = AutopilotProfile("px4", mavlink.MAV_AUTOPILOT_PX4, offboard_mode="OFFBOARD", hold_mode="LOITER",
                       takeoff_command=False, prestream=True, parameter_table=px4_needs,
                       sensor_table=px4_sensor_needs, airframe_table=px4_airframe_needs,
                       hover_throttle_parameter=PX4_HOVER_THRUST, settle_tolerance=PX4_SETTLE_TOLERANCE,
                       settle_speed=PX4_SETTLE_SPEED, start_correction=True, drag_tilt=True, closure_loop=True,
                       external_position_table=external_position_needs,
                       external_height_from_msl=EV_HEIGHT_FROM_MSL,
                       external_boot_table=external_position_boot_needs, accel_lead=PX4_ACCEL_LEAD,
                       loop_lead=PX4_LOOP_LEAD, loop_velocity_window=PX4_LOOP_VELOCITY_WINDOW,
                       loop_horizontal_gains=PX4_LOOP_HORIZONTAL_GAINS, attitude_tilt_with_drag=True)
PROFILES = {"ardupilot": ARDUPILOT, "px4": PX4}


def profile_for(name: str, hold_mode: "str | None" = None) -> AutopilotProfile:
    """The profile of ``--autopilot NAME``, with ``--hold-mode`` checked against its modes."""
    if name not in PROFILES:
        raise _core.InvalidParameterError(f"--autopilot: must be one of {', '.join(PROFILES)}, got {name!r}",
                                          "--autopilot")
    profile = PROFILES[name]
    if hold_mode is None:
        return profile
    if hold_mode not in profile.known_modes():
        raise _core.InvalidParameterError(
            f"--hold-mode: {hold_mode!r} is not a {name} mode (known: {', '.join(profile.known_modes())})",
            "--hold-mode")
    return replace(profile, hold_mode=hold_mode)


__all__ = ["AutopilotProfile", "ARDUPILOT", "PX4", "PROFILES", "profile_for"]
