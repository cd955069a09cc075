"""What a plan asks of the vehicle: its largest speeds, accelerations, jerks and tilt (W frame).

An autopilot follows a setpoint stream only as fast as its own limits allow (ArduPilot's
GUIDED shapes setpoints with WPNAV_*, PSC_JERK_* and ANGLE_MAX); ``aerograsp fly`` compares
these demands with the autopilot's parameters before arming (:mod:`..autopilot.parameters`).
They are taken from trajectory.csv's own samples (200 Hz by default, the rows the gate checked).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Dict

import numpy as np

from ...io.plan_files import PlanFiles


@dataclass(frozen=True)
class PlanDemands:
    """Peaks over the whole plan (SI units, rad). Vertical values are split by sign, as
    autopilots limit climbing and descending separately."""

    horizontal_speed: float        # m/s, max |(vx, vy)|
    climb_speed: float             # m/s, max vz (>= 0)
    descent_speed: float           # m/s, max -vz (>= 0)
    horizontal_acceleration: float  # m/s^2, max |(ax, ay)|
    vertical_acceleration_up: float    # m/s^2, max az (>= 0)
    vertical_acceleration_down: float  # m/s^2, max -az (>= 0)
    horizontal_jerk: float         # m/s^3, max |(jx, jy)|
    vertical_jerk: float           # m/s^3, max |jz|
    tilt: float                    # rad, max angle between the thrust (a + g e3) and the vertical

    def as_dict(self) -> Dict[str, float]:
        """The demands as a plain dict (for flight.json)."""
        return asdict(self)


def _horizontal_peak(xy: np.ndarray) -> float:
    return float(np.max(np.hypot(xy[:, 0], xy[:, 1])))


def plan_demands(plan: PlanFiles) -> PlanDemands:
    """The demands of a plan that passed the feasibility gate (finite columns)."""
    v, a, j = plan.vector("vx vy vz"), plan.vector("ax ay az"), plan.vector("jx jy jz")
    g = float(plan.vehicle["gravity"])
    thrust = a + np.array([0.0, 0.0, g])
    tilt = np.arctan2(np.hypot(thrust[:, 0], thrust[:, 1]), thrust[:, 2])
    return PlanDemands(
        horizontal_speed=_horizontal_peak(v), climb_speed=max(0.0, float(v[:, 2].max())),
        descent_speed=max(0.0, float(-v[:, 2].min())), horizontal_acceleration=_horizontal_peak(a),
        vertical_acceleration_up=max(0.0, float(a[:, 2].max())),
        vertical_acceleration_down=max(0.0, float(-a[:, 2].min())),
        horizontal_jerk=_horizontal_peak(j), vertical_jerk=float(np.abs(j[:, 2]).max()),
        tilt=float(min(math.pi, tilt.max())))


__all__ = ["PlanDemands", "plan_demands"]
