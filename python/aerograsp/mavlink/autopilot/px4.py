"""PX4's parameter table: what OFFBOARD needs to fly a plan as planned, and how closely.

In OFFBOARD, PX4 (1.15 and later, ``mc_pos_control``) passes SET_POSITION_TARGET_LOCAL_NED
position + velocity + acceleration straight to its position controller, without the smoothing
of its auto modes (MPC_ACC_HOR_MAX, MPC_JERK_* do not act). What does act on the plan:

* the velocity setpoint (feed-forward plus the position loop's correction) is clipped to
  MPC_XY_VEL_MAX horizontally and to MPC_Z_VEL_MAX_UP / MPC_Z_VEL_MAX_DN vertically (m/s);
* the thrust direction is clipped to MPC_TILTMAX_AIR (deg) from the vertical;
* the collective thrust stays in [MPC_THR_MIN, MPC_THR_MAX] (the preset's rotor-speed range
  is derived from these, see ``px4_sih_quadx``).

Each limit is asked for with the headroom ArduPilot's table uses (:data:`HEADROOM`, and
:data:`TILT_MARGIN` on the tilt), and never below PX4's own defaults.

Tracking gains: with PX4's default gains (MPC_XY_P 0.95, MPC_XY_VEL_P_ACC 1.8, ...) the SIH
vehicle, chasing an estimate that moves with the simulated GPS's correlated noise, held a
fixed setpoint only within 0.3-0.4 m on average (LOCAL_POSITION_NED against the setpoint,
20 s holds); with the stiffer gains of :data:`TRACKING_GAINS` within 0.13-0.19 m
(docs/flying-px4.md). They are asked for as lower bounds: a vehicle tuned stiffer keeps its
tuning.

The attitude control path (SET_ATTITUDE_TARGET) bypasses the position controller, so only
the tilt limit, the attitude gains and the estimator's noise are asked for there (aerograsp's
own loop closes on EKF2's estimate just as PX4's position controller does).

The rate loop (:func:`px4_airframe_needs`, with ``fly --airframe-rate-gains`` only): on the SIH
airframe they were measured on, the position path can also ask for roll / pitch rate gains
(:data:`SIH_RATE_GAINS`): with PX4's defaults the SIH vehicle's rate loop was 88 ms slow and the
attitude gain of :data:`ATTITUDE_GAINS` rang on it at 1.9 Hz; with them 52 ms and half the wobble,
but the grasp's closure error did not improve (docs/flying-px4.md, section 16), so they are not
asked for by default. Any other vehicle keeps its own rate tuning.

The estimator's sensors on PX4's SIH SITL (:func:`px4_sensor_needs`): SIH's simulated receiver
(PX4's ``sensor_gps_sim``, SENS_EN_GPSSIM 1) and barometer (``sensor_baro_sim``,
SENS_EN_BAROSIM 1) stamp each sample with the simulator's own time, so EKF2 is told that they
have no lag (EKF2_GPS_DELAY, EKF2_BARO_DELAY 0: SIH's airframe already sets the GNSS one, PX4's
default of 110 ms is for real receivers). Their noise is deliberately not told: measured
against the simulator's truth (docs/flying-px4.md, "Flying on SIH's own GPS"), the receiver's is
white (8 Hz), 0.20 / 0.14 / 0.50 m (north / east / down) and 0.06 / 0.08 / 0.16 m/s, while it
reports eph 0.9 m, epv 1.78 m, sacc 0.4 m/s, and the barometer's is white, 0.06 m about a
constant offset, while EKF2_BARO_NOISE says 3.5 m. EKF2 takes the receiver's reports as the
floor of its GNSS noise (EKF2_GPS_P_NOISE, EKF2_GPS_V_NOISE can only raise it), so the
horizontal noise cannot be told; what can be told made the estimate worse in flight: the
barometer's 0.06 m (EKF2 models its offset as a random walk and let the height estimate drift
0.3-0.8 m from the truth with it; 3 of 5 flights of paper (b) 1 m off the plan), the GNSS
height's 0.5 m through EKF2_NOAID_NOISE (which caps it while the barometer is fused: the
height estimate 0.19 m from the truth in the closure, median of 10 flights, against 0.10 m in
20 with PX4's defaults; the gripper by the truth 0.33 against 0.25 m, by the estimate alike). A vehicle without SIH's simulated sensors is asked for nothing.
"""
from __future__ import annotations

import math
from typing import Callable, Dict, List, Optional

from ..setpoints.demands import PlanDemands
from .parameters import AT_LEAST, AT_MOST, BITS_SET, EQUALS, ParameterNeed

#: Collective thrust (0..1) PX4 assumes at hover: scales SET_ATTITUDE_TARGET thrust (--control attitude).
HOVER_THRUST = "MPC_THR_HOVER"
#: Settled at the start (defaults of --settle-tolerance / --settle-speed on PX4): the SIH
#: vehicle, configured with TRACKING_GAINS, holds a fixed setpoint within 0.20-0.45 m and
#: 0.3-0.8 m/s (95th percentiles of 10 s holds, tools/sitl/px4_sih_identify.py); what is left of
#: the offset when the plan starts is taken up by the start correction before the closure.
SETTLE_TOLERANCE = 0.5
SETTLE_SPEED = 0.8
#: Factor on the plan's speed peaks (room for the position loop's corrections).
HEADROOM = 1.5
#: Default of ``--accel-lead`` on PX4, s: the acceleration fed forward is taken this far ahead
#: (what is left of the attitude lag with the MC_* gains of TRACKING_GAINS).
ACCEL_LEAD = 0.1
#: Default of ``--loop-lead`` on PX4, s (``--control attitude``): PX4 tracks SET_ATTITUDE_TARGET's
#: attitude through its attitude P loop alone (MC_ROLL_P 10, ATTITUDE_GAINS; the body rates
#: sent are not fed forward), and its log showed the SIH vehicle's thrust axis 0.13 s behind the
#: attitude sent (best shift of vehicle_attitude against vehicle_attitude_setpoint, 0.85 deg
#: RMS there against 4.2 deg unshifted). ArduPilot's 0.04 s left paper (a)'s gripper 0.08-0.19 m
#: off, 0.12 s 0.08 m (docs/flying-px4.md).
LOOP_LEAD = 0.12
#: The loop's horizontal gains on PX4 (kp 1/s^2, kd 1/s, ki 1/s^3; ``--control attitude``; the
#: vertical ones stay the loop's 30, 11, 10): kd / kp 0.75 s rather than 1 s, so that what is
#: left of EKF2's velocity error (LOOP_VELOCITY_WINDOW) holds the position less far off, and
#: ki 3 to take out a slow remainder before the closure. Stiffer (10, 7, 1; 15, 9, 2) swung
#: the gripper: 0.07-0.27 m in the closure (docs/flying-px4.md).
LOOP_HORIZONTAL_GAINS = (8.0, 6.0, 3.0)
#: Default of ``--loop-velocity-window`` on PX4, s: EKF2's velocity (vehicle_local_position)
#: differed from its own position's rate by 0.09 m/s RMS, up to 0.17 m/s, over 1 s windows
#: (PX4's log, the motion-capture stand-in); the loop takes that mean difference over 0.5 s
#: back into the velocity it damps on (velocity_consistency.py).
LOOP_VELOCITY_WINDOW = 0.5
#: Tilt room above the plan's largest tilt, rad (10 deg).
TILT_MARGIN = math.radians(10.0)
#: PX4's defaults: never asked for less (deg, m/s).
DEFAULTS = {"MPC_TILTMAX_AIR": 45.0, "MPC_XY_VEL_MAX": 12.0, "MPC_Z_VEL_MAX_UP": 3.0, "MPC_Z_VEL_MAX_DN": 1.5}
#: The largest value PX4 accepts for each (its parameter metadata).
LIMITS = {"MPC_TILTMAX_AIR": 89.0, "MPC_XY_VEL_MAX": 20.0, "MPC_Z_VEL_MAX_UP": 8.0, "MPC_Z_VEL_MAX_DN": 4.0}
#: Position and velocity loop gains measured to hold the SIH vehicle about twice as closely
#: as PX4's defaults (in brackets); each within PX4's accepted range.
TRACKING_GAINS: Dict[str, float] = {
    "MPC_XY_P": 2.0,          # (0.95) 1/s
    "MPC_Z_P": 1.5,           # (1.0)
    "MPC_XY_VEL_P_ACC": 5.0,  # (1.8) m/s^2 per m/s
    "MPC_XY_VEL_I_ACC": 2.0,  # (0.4)
    "MPC_XY_VEL_D_ACC": 0.3,  # (0.2)
    "MPC_Z_VEL_P_ACC": 8.0,   # (4.0)
    "MPC_Z_VEL_I_ACC": 3.0,   # (2.0)
}
#: The attitude loop's gains, asked for on both control paths (SET_ATTITUDE_TARGET goes
#: through the same attitude controller).
ATTITUDE_GAINS: Dict[str, float] = {
    # PX4's attitude P gain 4 gives the thrust direction a 0.25 s time constant: the SIH
    # vehicle's acceleration lagged its setpoint by 0.2-0.3 s in the transfers (PX4's log);
    # with 10 (and body-rate limits that let it act) the tracking maxima halved.
    "MC_ROLL_P": 10.0,        # (4.0) 1/s
    "MC_PITCH_P": 10.0,       # (4.0)
    "MC_ROLLRATE_MAX": 400.0,  # (220) deg/s
    "MC_PITCHRATE_MAX": 400.0,  # (220)
}


#: The SIH airframe the rate gains of :data:`SIH_RATE_GAINS` were measured on: PX4's airframe
#: 10040 ``sihsim_quadx`` (SYS_AUTOSTART) with SIH's default inertia, arms, rotor thrust and
#: rotor lag (kg m^2, m, N, s).
SIH_AUTOSTART = 10040
SIH_AIRFRAME: Dict[str, float] = {
    "SIH_IXX": 0.025, "SIH_IYY": 0.025, "SIH_L_ROLL": 0.2, "SIH_L_PITCH": 0.2, "SIH_T_MAX": 5.0, "SIH_T_TAU": 0.05,
}
#: Roll and pitch rate-loop gains for that airframe (PX4's defaults in brackets), asked for on the
#: position path with ``fly --airframe-rate-gains`` only. Measured in PX4's log (docs/flying-px4.md, section 16): the SIH vehicle's
#: angular acceleration is ~100 rad/s^2 per unit of normalised torque behind a 40 ms rotor lag,
#: so PX4's default rate P 0.15 leaves the gyro 86-90 ms behind the rate setpoint; the attitude
#: loop of :data:`ATTITUDE_GAINS` (MC_ROLL_P 10) on so slow a rate loop has little phase margin
#: and rings at 1.8-2 Hz (the true roll rate 0.25-0.48 rad/s RMS about its 0.5 s mean, which at
#: the gripper's 0.35 m is most of its velocity error in the closure). The D term's zero
#: (P / D = 25 1/s) sits on the rotor lag's pole.
SIH_RATE_GAINS: Dict[str, float] = {
    "MC_ROLLRATE_P": 0.4,     # (0.15)
    "MC_PITCHRATE_P": 0.4,    # (0.15)
    "MC_ROLLRATE_I": 0.3,     # (0.2)
    "MC_PITCHRATE_I": 0.3,    # (0.2)
    "MC_ROLLRATE_D": 0.016,   # (0.003)
    "MC_PITCHRATE_D": 0.016,  # (0.003)
}
#: Relative tolerance on each SIH_AIRFRAME value.
SIH_AIRFRAME_TOLERANCE = 0.01


def px4_airframe_needs(read: Callable[[str], Optional[float]], control: str) -> List[ParameterNeed]:
    """The rate gains of :data:`SIH_RATE_GAINS` on the position path, when the vehicle is the
    SIH airframe they were measured on (SYS_AUTOSTART 10040 and SIH_AIRFRAME's values); nothing
    otherwise: a real vehicle's, or another airframe's, rate loop is tuned to its own inertia and
    motors. ``read`` returns a parameter's value, or None when the vehicle has no such parameter."""
    if control != "position" or read("SYS_AUTOSTART") != SIH_AUTOSTART:
        return []
    for name, value in SIH_AIRFRAME.items():
        got = read(name)
        if got is None or not math.isclose(got, value, rel_tol=SIH_AIRFRAME_TOLERANCE):
            return []
    return [ParameterNeed(name, EQUALS, value, "rate-loop gain of the SIH airframe (docs/flying-px4.md)")
            for name, value in SIH_RATE_GAINS.items()]


#: EKF2's IMU noise: PX4's defaults (0.35 m/s^2, 0.015 rad/s) trust SIH's simulated IMU more
#: than it deserves, so EKF2 corrects slowly from its position source: in a 30 s hold on SIH's
#: GPS the estimate was 0.25 m RMS from the truth with the defaults, 0.14 m with these; with
#: an external position source the closure error by the truth dropped from 12 to 9 cm
#: (docs/flying-px4.md).
ESTIMATOR_NOISE: Dict[str, float] = {
    "EKF2_ACC_NOISE": 1.0,    # (0.35) m/s^2, PX4's largest accepted value
    "EKF2_GYR_NOISE": 0.05,   # (0.015) rad/s
}


#: The parameters that say the GNSS receiver and the barometer are SIH's simulated ones (1).
SITL_GPS = "SENS_EN_GPSSIM"
SITL_BARO = "SENS_EN_BAROSIM"


def px4_sensor_needs(read: Callable[[str], Optional[float]]) -> List[ParameterNeed]:
    """On PX4's SIH SITL (SENS_EN_GPSSIM / SENS_EN_BAROSIM 1), EKF2 told that the simulated
    receiver and barometer have no lag (their samples carry the truth's own time); nothing on a
    vehicle with real sensors. Their noise is not told (module docstring: told, the estimate got
    worse). ``read`` returns a parameter's value, or None when the vehicle has no such parameter."""
    needs = []
    for switch, delay, sensor in ((SITL_GPS, "EKF2_GPS_DELAY", "receiver"), (SITL_BARO, "EKF2_BARO_DELAY", "barometer")):
        if read(switch) == 1:
            needs.append(ParameterNeed(delay, EQUALS, 0.0, f"the EKF's {sensor} lag: SIH's simulated {sensor} has "
                                       f"none ({switch} 1)", advisory=True))
    return needs


def _at_least(name: str, value: float, why: str, step: float) -> ParameterNeed:
    rounded = max(DEFAULTS[name], math.ceil(value / step) * step)
    return ParameterNeed(name, AT_LEAST, rounded, why, LIMITS[name])


def px4_needs(demands: PlanDemands, control: str) -> List[ParameterNeed]:
    """The parameters an OFFBOARD flight of a plan with ``demands`` depends on (``control``:
    ``position`` or ``attitude``)."""
    tilt_deg = math.degrees(demands.tilt + TILT_MARGIN)
    needs = [_at_least("MPC_TILTMAX_AIR", tilt_deg, f"plan tilt {math.degrees(demands.tilt):.1f} deg + 10 deg", 1.0)]
    needs += [ParameterNeed(name, AT_LEAST, value, "attitude gain (docs/flying-px4.md)")
              for name, value in ATTITUDE_GAINS.items()]
    needs += [ParameterNeed(name, AT_LEAST, value, "estimator: the simulated IMU's noise (docs/flying-px4.md)")
              for name, value in ESTIMATOR_NOISE.items()]
    if control == "attitude":
        return needs
    h = HEADROOM
    x = f"x{h:g}"
    needs += [
        _at_least("MPC_XY_VEL_MAX", h * demands.horizontal_speed,
                  f"plan horizontal speed {demands.horizontal_speed:.2f} m/s {x}", 0.5),
        _at_least("MPC_Z_VEL_MAX_UP", h * demands.climb_speed, f"plan climb {demands.climb_speed:.2f} m/s {x}", 0.5),
        _at_least("MPC_Z_VEL_MAX_DN", h * demands.descent_speed,
                  f"plan descent {demands.descent_speed:.2f} m/s {x}", 0.5),
    ]
    needs += [ParameterNeed(name, AT_LEAST, value, "tracking gain (docs/flying-px4.md)")
              for name, value in TRACKING_GAINS.items()]
    return needs


#: EKF2_EV_CTRL bits: horizontal (0) and vertical (1) position from external vision.
EV_POSITION_BITS = 0b11
#: EKF2_EV_CTRL bit 2: velocity from external vision.
EV_VELOCITY_BIT = 0b100
#: EKF2_HGT_REF 3: external vision is the height reference.
HEIGHT_REF_VISION = 3
#: EKF2 with vision as its height reference resets its altitude (above mean sea level) to
#: -z of the vision fix (``ev_height_control.cpp``: ``resetAltitudeTo(-measurement)``), while
#: LOCAL_POSITION_NED's z stays relative to the origin's altitude: a fix sent with the local
#: z put the SIH vehicle's LOCAL_POSITION_NED z at +488.7 m (the origin's altitude, 489.05 m,
#: plus the fix's -0.35 m). So the fix's z is sent as local z minus the origin's altitude.
EV_HEIGHT_FROM_MSL = True
#: EKF2_EVP_NOISE's smallest accepted value, m; EKF2_EVV_NOISE's, m/s.
EVP_NOISE_MIN = 0.01
EVV_NOISE_MIN = 0.01


def external_position_needs(noise: float, delay: float, velocity_noise: Optional[float] = None) -> List[ParameterNeed]:
    """EKF2 set to fuse an external position source (motion capture, ``--external-position``)
    instead of GNSS: position from external vision (horizontal and vertical), vision as the
    height reference, GNSS not fused (with GNSS on, EKF2 fuses vision only as relative
    position), the source's declared noise ``noise`` (m, 1 sigma; EKF2_EVP_NOISE is the floor
    of the covariance each fix carries). The latency ``delay`` (s) is EKF2_EV_DELAY, read at
    boot only: :func:`external_position_boot_needs`. With ``velocity_noise`` (m/s) the source's
    velocity is fused too (EKF2_EV_CTRL bit 2, EKF2_EVV_NOISE its floor)."""
    why = "external position (--external-position)"
    # Written in this order (and restored in the reverse one): GNSS off and vision the height
    # reference before vision fusion starts. Written the other way round, EKF2 sometimes
    # started fusing vision while GNSS was still on, i.e. as a relative position, and kept a
    # 0.2 m height offset from the fixes once GNSS was off (2 of ~45 flights; fly then aborts
    # before arming, "the estimator following the external position": docs/flying-px4.md).
    needs = [
        ParameterNeed("EKF2_GPS_CTRL", AT_MOST, 0, why + ": GNSS not fused"),
        ParameterNeed("EKF2_HGT_REF", EQUALS, HEIGHT_REF_VISION, why + ": it is the height reference"),
        ParameterNeed("EKF2_EVP_NOISE", EQUALS, max(noise, EVP_NOISE_MIN), why + ": its noise floor, m"),
    ]
    if velocity_noise is None:
        return needs + [ParameterNeed("EKF2_EV_CTRL", BITS_SET, EV_POSITION_BITS,
                                      why + ": fuse its horizontal and vertical position")]
    return needs + [
        ParameterNeed("EKF2_EVV_NOISE", EQUALS, max(velocity_noise, EVV_NOISE_MIN), why + ": its velocity noise floor, m/s"),
        ParameterNeed("EKF2_EV_CTRL", BITS_SET, EV_POSITION_BITS | EV_VELOCITY_BIT,
                      why + ": fuse its horizontal and vertical position and its velocity"),
    ]


#: EKF2's delayed-time horizon for an external position source, ms: EKF2 fuses every sensor
#: EKF2_DELAY_MAX (default 200 ms) in the past and predicts the rest from the IMU; with the
#: default, the SIH vehicle's estimate was 8-12 cm RMS from the fixes it fused during the
#: transfers, with 100 ms 5-6 cm (docs/flying-px4.md). PX4 keeps it at least the largest
#: EKF2_*_DELAY, and EKF2_ASP_DELAY (airspeed) defaults to 100 ms.
EV_DELAY_MAX = 100.0
#: How far EKF2_EV_DELAY may differ from the source's declared latency before fly warns, ms.
EV_DELAY_TOLERANCE = 5.0


def external_position_boot_needs(delay: float) -> List[ParameterNeed]:
    """What EKF2 reads at boot only (PX4: rebootRequired), for an external position source of
    latency ``delay`` (s): fly cannot set these for one flight, it reads them and warns."""
    ms = delay * 1000.0
    why = "read at boot only: set it and reboot the autopilot"
    return [ParameterNeed("EKF2_DELAY_MAX", AT_MOST, EV_DELAY_MAX, f"EKF2's delay horizon, ms ({why})"),
            ParameterNeed("EKF2_EV_DELAY", AT_LEAST, max(ms - EV_DELAY_TOLERANCE, 0.0),
                          f"the source's latency {ms:g} ms ({why})"),
            ParameterNeed("EKF2_EV_DELAY", AT_MOST, ms + EV_DELAY_TOLERANCE, f"the source's latency {ms:g} ms ({why})")]


__all__ = ["ESTIMATOR_NOISE", "SIH_AUTOSTART", "SIH_AIRFRAME", "SIH_RATE_GAINS", "px4_airframe_needs", "px4_sensor_needs", "ACCEL_LEAD", "LOOP_LEAD", "LOOP_HORIZONTAL_GAINS", "LOOP_VELOCITY_WINDOW", "px4_needs", "external_position_needs", "external_position_boot_needs", "EV_DELAY_MAX", "EV_HEIGHT_FROM_MSL", "HOVER_THRUST", "SETTLE_TOLERANCE", "SETTLE_SPEED", "HEADROOM", "TILT_MARGIN", "TRACKING_GAINS", "DEFAULTS", "LIMITS"]
