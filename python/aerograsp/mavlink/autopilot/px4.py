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
the tilt limit is asked for there.
"""
from __future__ import annotations

import math
from typing import Dict, List

from ..setpoints.demands import PlanDemands
from .parameters import AT_LEAST, ParameterNeed

#: Collective thrust (0..1) PX4 assumes at hover: scales SET_ATTITUDE_TARGET thrust (--control attitude).
HOVER_THRUST = "MPC_THR_HOVER"
#: Settled at the start (defaults of --settle-tolerance / --settle-speed on PX4): the SIH
#: vehicle, configured with TRACKING_GAINS, holds a fixed setpoint within 0.20-0.45 m and
#: 0.3-0.8 m/s (95th percentiles of 10 s holds, tools/px4_sih_identify.py); what is left of
#: the offset when the plan starts is taken up by the start correction before the closure.
SETTLE_TOLERANCE = 0.5
SETTLE_SPEED = 0.8
#: Factor on the plan's speed peaks (room for the position loop's corrections).
HEADROOM = 1.5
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


def _at_least(name: str, value: float, why: str, step: float) -> ParameterNeed:
    rounded = max(DEFAULTS[name], math.ceil(value / step) * step)
    return ParameterNeed(name, AT_LEAST, rounded, why, LIMITS[name])


def px4_needs(demands: PlanDemands, control: str) -> List[ParameterNeed]:
    """The parameters an OFFBOARD flight of a plan with ``demands`` depends on (``control``:
    ``position`` or ``attitude``)."""
    tilt_deg = math.degrees(demands.tilt + TILT_MARGIN)
    needs = [_at_least("MPC_TILTMAX_AIR", tilt_deg, f"plan tilt {math.degrees(demands.tilt):.1f} deg + 10 deg", 1.0)]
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
    needs += [ParameterNeed(name, AT_LEAST, value, "tracking gain (hold noise, docs/flying-px4.md)")
              for name, value in TRACKING_GAINS.items()]
    return needs


__all__ = ["px4_needs", "HOVER_THRUST", "SETTLE_TOLERANCE", "SETTLE_SPEED", "HEADROOM", "TILT_MARGIN", "TRACKING_GAINS", "DEFAULTS", "LIMITS"]
