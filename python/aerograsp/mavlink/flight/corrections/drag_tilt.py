"""The gripper kept on the plan's path when the vehicle tilts against drag (``fly --drag-tilt``).

The plan's attitude is the flat output's (eq. 2: thrust along ``a + g e3``, no drag). A
vehicle that also carries the drag fed forward (:mod:`.drag`) tilts further, along
``a + g e3 - D(v) / m``: at the closure's 0.9 m/s on PX4's SIH (1 N/(m/s) on 1 kg) that is
5.3 deg, and the gripper, ``rho`` = 0.35 m from the centre, swings 3 cm off the plan's even
when the centre is exactly on it (measured 5-6 deg of tilt error, 3 cm, in the closure window;
docs/flying-px4.md). So the centre's setpoint is shifted by

    dp(t) = (R_plan(t) - R_drag(t)) r_G

which puts ``O_G = p + R_drag r_G`` where the plan puts it (``p_plan + R_plan r_G``). Its
velocity and acceleration are the central differences of ``dp`` (the plan is smooth; a step
``STEP`` far below its time scales). ``dp`` is zero at rest (no drag) and bounded by the
tilt difference times ``rho``.
"""
from __future__ import annotations

from typing import Tuple

import numpy as np

from ...setpoints.trajectory import PlanTrajectory
from .drag import DragModel, attitude_of_acceleration, drag_acceleration

#: Step of the central differences, s.
STEP = 0.01


def gripper_swing(plan: PlanTrajectory, times: np.ndarray, drag: DragModel, offset_body: np.ndarray, mass: float,
                  gravity: float) -> np.ndarray:
    """``(R_drag - R_plan) r_G`` at each of ``times`` (clamped to the plan), rows (W, m): how far
    the extra tilt that carries the drag fed forward moves the gripper off the plan's. The
    position path shifts its setpoint by minus this (:func:`drag_tilt_offset`); the attitude
    loop moves its reference by it (:mod:`.attitude_loop`)."""
    w = plan.world(np.clip(times, plan.start_time, plan.end_time))
    out = np.zeros((len(times), 3))
    for i in range(len(times)):
        v, a, yaw = w.velocity[i], w.acceleration[i], float(w.yaw[i])
        r_plan = attitude_of_acceleration(a, yaw, gravity)
        r_drag = attitude_of_acceleration(a + drag_acceleration(drag, v, a, yaw, mass, gravity), yaw, gravity)
        out[i] = (r_drag - r_plan) @ offset_body
    return out


def drag_tilt_offset(plan: PlanTrajectory, t: float, drag: DragModel, offset_body: np.ndarray, mass: float,
                     gravity: float) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(dp, dv, da)`` at plan time ``t``: the shift of the centre's setpoint that keeps
    the gripper (``offset_body`` = r_G in B) on the plan's path under ``drag``."""
    d = -gripper_swing(plan, np.array([t - STEP, t, t + STEP]), drag, offset_body, mass, gravity)
    dv = (d[2] - d[0]) / (2.0 * STEP)
    da = (d[2] - 2.0 * d[1] + d[0]) / (STEP * STEP)
    return d[1], dv, da


def peak_drag_tilt(plan: PlanTrajectory, drag: DragModel, mass: float, gravity: float, step: float = 0.02) -> float:
    """The largest tilt (rad) of the thrust that carries the plan's acceleration *and* the
    drag fed forward, ``a + g e3 - D(v) / m``, sampled every ``step`` s: what the autopilot's
    tilt limit must let through (the plan's own tilt has no drag in it)."""
    times = np.arange(plan.start_time, plan.end_time + step, step)
    w = plan.world(np.clip(times, plan.start_time, plan.end_time))
    peak = 0.0
    for i in range(len(times)):
        a = w.acceleration[i] + drag_acceleration(drag, w.velocity[i], w.acceleration[i], float(w.yaw[i]), mass,
                                                  gravity)
        peak = max(peak, float(np.arctan2(np.hypot(a[0], a[1]), a[2] + gravity)))
    return peak


__all__ = ["drag_tilt_offset", "gripper_swing", "peak_drag_tilt", "STEP"]
