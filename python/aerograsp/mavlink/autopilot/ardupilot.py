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

The EKF's sensor timing (:func:`ardupilot_sensor_needs`): EKF3 fuses each GPS fix and each
barometer reading at the time it was *measured*, the arrival time minus the lag it is told
(GPS1_DELAY_MS, 0 = the GPS driver's guess; EK3_HGT_DELAY, 60 ms by default). A lag told wrong
by dt makes every reading look like one taken dt earlier or later: while the vehicle moves the
estimate drifts along the motion (docs/flying-ardupilot.md: with the default 60 ms barometer
lag against the SITL's 0 ms, the estimate sits 2-5 cm below the truth after the plan's dip to
the target; told the simulated GPS lag alone, the horizontal estimate falls up to 12 cm behind
in the plan's fast sweeps, half that with :data:`SITL_GPS_TRANSPORT_MS` added). ArduPilot's SITL simulates its receiver's lag with
SIM_GPS1_LAG_MS (older builds SIM_GPS_LAG_MS) and its barometer's with SIM_BARO_DELAY; a
vehicle that has these parameters is a SITL, and its EKF is told the lags they describe. On a
real vehicle these are the receiver's and the barometer's data-sheet lags, for the user to set.

The EKF's sensor noise (same function): EKF3 weighs each GPS fix and barometer reading by the
noise it is told (EK3_VELNE_M_NSE 0.3 m/s, EK3_POSNE_M_NSE 0.5 m, EK3_ALT_M_NSE 2 m by
default, sized for real receivers and barometers). The SITL's are noise-free (SIM_GPS1_VERR
0, SIM_BARO_RND 0; its receiver reports 0.3 m accuracy, SIM_GPS1_ACC, which EKF3 also takes
as the floor of the position noise). Told the defaults, EKF3 leans on its own prediction, and
after the plan's 3.5 m/s sweeps its velocity stays 3.5-4 cm/s off the truth for seconds, its
position 5 cm along the motion in paper (a)'s grasp window (docs/flying-ardupilot.md). So a
SITL's EKF is told the noise the SITL simulates, floored at EKF3's own lower limits
(:data:`EKF3_NOISE_FLOORS`).
"""
from __future__ import annotations

import math
from typing import Callable, List, Optional

from ..setpoints.demands import PlanDemands
from .parameters import AT_LEAST, AT_MOST, BITS_SET, EQUALS, ParameterNeed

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


#: What the SITL's GPS fix takes on top of SIM_GPS1_LAG_MS before EKF3 fuses it, ms: told
#: SIM_GPS1_LAG_MS + 10..25 ms, EKF3's error against the simulator's truth over paper (a)'s plan
#: halves (RMS 7.2 -> 3.1-3.8 cm, docs/flying-ardupilot.md); 15 ms is inside that range. With
#: the SITL's noise told too (below) the range is narrower: + 8 and + 15 ms fly alike, + 0 and
#: + 25 ms put the estimate 6 and 4 cm off in paper (a)'s grasp window. (The fix's content is the
#: truth 82.5 ms before the driver's stamp, the mean of two samples 200 ms apart; EKF3 is best
#: told a lag that places it 38.5 ms earlier, measured, not explained.)
SITL_GPS_TRANSPORT_MS = 15.0
#: The prefix of the SITL's GPS parameters (its lag is <prefix>LAG_MS) and the autopilot's
#: parameter that tells the EKF the lag, newest builds first.
SITL_GPS_LAGS = (("SIM_GPS1_", "GPS1_DELAY_MS"), ("SIM_GPS_", "GPS_DELAY_MS"))
#: The SITL's barometer lag and the EKF's (ms).
SITL_BARO_LAG = ("SIM_BARO_DELAY", "EK3_HGT_DELAY")
#: The lowest noise EKF3 uses for each (it constrains the parameter to this or more): GPS
#: horizontal velocity (m/s), horizontal position (m), barometric height (m).
EKF3_NOISE_FLOORS = {"EK3_VELNE_M_NSE": 0.05, "EK3_POSNE_M_NSE": 0.1, "EK3_ALT_M_NSE": 0.1}


def ardupilot_sensor_needs(read: Callable[[str], Optional[float]]) -> List[ParameterNeed]:
    """On an ArduPilot SITL (it has SIM_GPS1_LAG_MS or SIM_GPS_LAG_MS), the EKF's GPS and
    barometer lags and noise set to the simulated ones; nothing on a real vehicle. ``read`` returns a
    parameter's value, or None when the vehicle has no such parameter."""
    for gps, told in SITL_GPS_LAGS:
        simulated = gps + "LAG_MS"
        lag = read(simulated)
        if lag is not None:
            break
    else:
        return []  # not a SITL: the receiver's lag is the user's to set
    needs = [ParameterNeed(told, EQUALS, float(round(lag + SITL_GPS_TRANSPORT_MS)),
                           f"the EKF's GPS lag: the SITL's {simulated} {lag:g} ms + {SITL_GPS_TRANSPORT_MS:g} ms to the EKF",
                           advisory=True)]
    baro_lag = read(SITL_BARO_LAG[0])
    if baro_lag is not None:
        needs.append(ParameterNeed(SITL_BARO_LAG[1], EQUALS, float(round(baro_lag)),
                                   f"the EKF's barometer lag: the SITL's {SITL_BARO_LAG[0]} {baro_lag:g} ms",
                                   advisory=True))
    return needs + _sitl_noise_needs(read, gps)


def _sitl_noise_needs(read: Callable[[str], Optional[float]], gps: str) -> List[ParameterNeed]:
    """The EKF told the SITL's GPS and barometer noise (``gps``: ``SIM_GPS1_`` or ``SIM_GPS_``),
    each floored at EKF3's lower limit; a simulated noise the SITL does not report is left alone."""
    needs = []
    vx, vy = read(gps + "VERR_X"), read(gps + "VERR_Y")
    if vx is not None and vy is not None:
        needs.append(_noise_need("EK3_VELNE_M_NSE", math.hypot(vx, vy), f"the SITL's GPS velocity error {gps}VERR"))
    accuracy = read(gps + "ACC")
    if accuracy is not None:
        needs.append(_noise_need("EK3_POSNE_M_NSE", accuracy, f"the accuracy the SITL's GPS reports, {gps}ACC"))
    baro = read("SIM_BARO_RND")
    if baro is not None:
        needs.append(_noise_need("EK3_ALT_M_NSE", baro, "the SITL's barometer noise SIM_BARO_RND"))
    return needs


def _noise_need(name: str, simulated: float, what: str) -> ParameterNeed:
    floor = EKF3_NOISE_FLOORS[name]
    value = max(floor, float(simulated))
    why = f"the EKF's sensor noise: {what} {simulated:g}" + (f", EKF3's floor {floor:g}" if value == floor else "")
    return ParameterNeed(name, AT_MOST, value, why, advisory=True)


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


__all__ = ["ardupilot_needs", "ardupilot_sensor_needs", "SITL_GPS_TRANSPORT_MS", "EKF3_NOISE_FLOORS", "HEADROOM", "TILT_MARGIN", "INPUT_TC", "GUID_THRUST_IS_THRUST"]
