"""ArduPilot Copter's parameter table: what GUIDED needs to fly a plan without reshaping it.

GUIDED passes SET_POSITION_TARGET_LOCAL_NED setpoints through its position controller, which
shapes them with its own kinematic limits (ArduCopter 4.x, ``ModeGuided`` and
``AC_PosControl``): horizontal speed WPNAV_SPEED, climb and descent speed WPNAV_SPEED_UP /
WPNAV_SPEED_DN (cm/s), acceleration WPNAV_ACCEL and WPNAV_ACCEL_Z (cm/s^2), jerk PSC_JERK_XY and
PSC_JERK_Z (m/s^3), and the lean angle ANGLE_MAX (cdeg). A plan that exceeds any of them is
flown as a slower, smoothed copy of itself. Each limit is asked for with headroom
(:data:`HEADROOM`, and :data:`TILT_MARGIN` on the lean angle): the feedback that corrects
tracking errors needs room on top of the plan's own peaks.

With ``--control attitude`` (SET_ATTITUDE_TARGET from our own loop) the position limits do
not act on the plan; the lean angle still does, and GUID_OPTIONS bit 3 (value 8) must be set
so that the target's thrust field is read as thrust (0..1 of the maximum), not as a climb rate;
ATC_ANGLE_BOOST 0 (the thrust sent already includes the tilt) and GUID_TIMEOUT 0.3 s (GUIDED
levels the vehicle and holds its height when targets stop coming for that long).
ATC_INPUT_TC, the attitude controller's input time constant, lags every attitude the
position controller or we ask for (0.15 s by default); it is lowered for both paths
(:data:`INPUT_TC`).
"""
from __future__ import annotations

import math
from typing import List

from ..setpoints.demands import PlanDemands
from .parameters import AT_LEAST, AT_MOST, BITS_SET, ParameterNeed

#: Factor on the plan's speed, acceleration and jerk peaks (room for feedback corrections).
HEADROOM = 1.5
#: Lean-angle room above the plan's largest tilt, rad (10 deg).
TILT_MARGIN = math.radians(10.0)
#: ANGLE_MAX's upper end (cdeg) in ArduCopter.
ANGLE_MAX_LIMIT = 8000.0
#: ATC_INPUT_TC asked for, s (ArduCopter's default: 0.15 s).
INPUT_TC = 0.05
#: GUID_OPTIONS bit: SET_ATTITUDE_TARGET's thrust is thrust (not a climb rate).
GUID_THRUST_IS_THRUST = 8
#: GUID_TIMEOUT asked for with --control attitude, s (default 3 s): the last attitude target
#: is flown until then, and a stalled sender once flew the SITL into the ground that way.
GUIDED_TIMEOUT = 0.3
#: The hover throttle ArduCopter learns in flight (MOT_HOVER_LEARN): our loop's thrust scale.
HOVER_THROTTLE = "MOT_THST_HOVER"
#: Never ask for less than ArduCopter's own defaults (cm/s, cm/s^2, m/s^3).
_FLOORS = {"WPNAV_SPEED": 1000.0, "WPNAV_SPEED_UP": 250.0, "WPNAV_SPEED_DN": 150.0, "WPNAV_ACCEL": 250.0,
           "WPNAV_ACCEL_Z": 100.0, "PSC_JERK_XY": 5.0, "PSC_JERK_Z": 5.0}


def _at_least(name: str, value: float, why: str, step: float, limit: "float | None" = None) -> ParameterNeed:
    rounded = max(_FLOORS.get(name, 0.0), math.ceil(value / step) * step)
    return ParameterNeed(name, AT_LEAST, rounded, why, limit)


def ardupilot_needs(demands: PlanDemands, control: str) -> List[ParameterNeed]:
    """The parameters a GUIDED flight of a plan with ``demands`` depends on (``control``:
    ``position`` or ``attitude``)."""
    h = HEADROOM
    tilt_deg = math.degrees(demands.tilt + TILT_MARGIN)
    needs = [ParameterNeed("ANGLE_MAX", AT_LEAST, max(3000.0, math.ceil(tilt_deg) * 100.0),
                           f"plan tilt {math.degrees(demands.tilt):.1f} deg + 10 deg", ANGLE_MAX_LIMIT),
             ParameterNeed("ATC_INPUT_TC", AT_MOST, INPUT_TC, "attitude input shaping lags the plan")]
    if control == "attitude":
        needs.append(ParameterNeed("GUID_OPTIONS", BITS_SET, GUID_THRUST_IS_THRUST,
                                   "SET_ATTITUDE_TARGET thrust read as thrust"))
        needs.append(ParameterNeed("ATC_ANGLE_BOOST", AT_MOST, 0.0, "the thrust sent already includes the tilt"))
        needs.append(ParameterNeed("GUID_TIMEOUT", AT_MOST, GUIDED_TIMEOUT,
                                   "level and hold height soon if our targets stop (a starved process)"))
        return needs
    x = f"x{h:g}"
    needs += [
        _at_least("WPNAV_SPEED", 100 * h * demands.horizontal_speed,
                  f"plan horizontal speed {demands.horizontal_speed:.2f} m/s {x}", 50.0, 2000.0),
        _at_least("WPNAV_SPEED_UP", 100 * h * demands.climb_speed, f"plan climb {demands.climb_speed:.2f} m/s {x}",
                  50.0, 1000.0),
        _at_least("WPNAV_SPEED_DN", 100 * h * demands.descent_speed,
                  f"plan descent {demands.descent_speed:.2f} m/s {x}", 50.0, 500.0),
        _at_least("WPNAV_ACCEL", 100 * h * demands.horizontal_acceleration,
                  f"plan horizontal acceleration {demands.horizontal_acceleration:.2f} m/s^2 {x}", 50.0),
        _at_least("WPNAV_ACCEL_Z", 100 * h * max(demands.vertical_acceleration_up, demands.vertical_acceleration_down),
                  f"plan vertical acceleration {max(demands.vertical_acceleration_up, demands.vertical_acceleration_down):.2f}"
                  f" m/s^2 {x}", 50.0),
        _at_least("PSC_JERK_XY", h * demands.horizontal_jerk,
                  f"plan horizontal jerk {demands.horizontal_jerk:.1f} m/s^3 {x}", 1.0),
        _at_least("PSC_JERK_Z", h * demands.vertical_jerk, f"plan vertical jerk {demands.vertical_jerk:.1f} m/s^3 {x}",
                  1.0),
    ]
    return needs


__all__ = ["ardupilot_needs", "HEADROOM", "TILT_MARGIN", "INPUT_TC", "GUID_THRUST_IS_THRUST"]
