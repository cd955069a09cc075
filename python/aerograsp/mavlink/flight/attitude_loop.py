"""``fly --control attitude``: aerograsp's own SE(3) position loop, closed on the vehicle's telemetry.

Instead of handing the plan to the autopilot's position controller (which shapes and lags
it), the plan stage sends SET_ATTITUDE_TARGET: attitude, thrust and body-rate feed-forward
computed here, 50 times a second, from the latest LOCAL_POSITION_NED (extrapolated to now
by its own velocity) - the geometric controller of Lee et al. (2010) with the flat outputs
as feed-forward (Mellinger & Kumar 2011):

    a_cmd = a_ref(t + lead) + Kp (p_ref - p) + Kd (v_ref - v) + Ki int(p_ref - p) - D(v) / m
    f = m (a_cmd + g e3),  z_B = f / |f| (tilt clamped),  R = R(z_B, yaw_ref),  thrust = |f|

The autopilot's attitude controller lags the attitude it is given; ``lead`` evaluates the
feed-forward (acceleration, jerk, yaw) that much ahead, the feedback stays at the present.

Body rates come from the jerk: ``h = (m / |f|) (j - (z_B . j) z_B)``, ``p = -h . y_B``,
``q = h . x_B``, ``r = yaw_rate z_B . e3``. Thrust is sent as a fraction of the full
thrust, ``m g / hover_throttle`` (ArduPilot's MOT_THST_HOVER, learned in flight); the
integrator absorbs what that misses. ArduPilot reads that fraction as thrust only with
GUID_OPTIONS bit 3 and applies no angle boost with ATC_ANGLE_BOOST 0 (the parameter table
asks for both).

The gripper hangs ``r_G`` off the centre (0.35 m on the paper's examples), and the plan puts it
on the target with the plan's own attitude, which has no drag in it. Fed forward, drag tilts the
thrust (1.4-1.5 deg in the closure of the ArduCopter SITL's paper (a)/(b) plans, at 1 m/s),
and the tilt swings the gripper by ``(R_drag - R_plan) r_G`` (about 0.8 cm, half of what was
measured in the window). With ``gripper_offset`` given, the centre's reference is moved by
minus that, so that the gripper flies the plan's gripper path at the attitude the drag
feed-forward asks for: a model-only correction from the plan and the drag model (no
measurement enters it), ``p_ref' = p_ref - (R_drag - R_plan) r_G`` and its time derivative
on ``v_ref``.

With ``correction`` given (``--start-correction``, on by default on PX4), the reference is the
plan plus the same start correction the position path streams
(:class:`~aerograsp.mavlink.flight.start_correction.StartCorrection`): it starts at the
vehicle's measured offset from the plan's start and is gone, with its derivatives, by the
closure, so the loop is not kicked by an offset the autopilot's settle left (on PX4 up to the
0.5 m settle tolerance).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional, Tuple

import numpy as np

from ... import _core
from ..setpoints.trajectory import PlanTrajectory
from ..transport.attitude import r_to_quaternion_ned
from .corrections.drag import DragModel
from .corrections.drag_tilt import gripper_swing
from .corrections.start_correction import StartCorrection

E3 = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True)
class LoopGains:
    """Per W axis (x, y, z): 1/s^2, 1/s, 1/s^3; ``lead`` s; ``integral_limit`` m/s^2.

    The vertical gains are stiffer than the horizontal ones: a vertical correction needs no
    tilt, so it does not swing the gripper, and on the ArduCopter SITL the centre otherwise
    stays 3.5 cm above the plan's dip to the target (vertical 8, 5, 2 before; with 14, 7, 4
    paper (a)'s gripper error fell from 0.059-0.063 to 0.045 m, docs/flying-ardupilot.md).
    Stiffer horizontal gains swing the gripper and are not reliably better. ``lead`` was 0.06 s
    (measured best on the preset's older, 25 m/s^3 plans); on its 10 m/s^3 plans 0.04 s keeps
    the gripper closer (paper (b) 0.061 -> 0.052 m), 0.09 s is worse. Once the EKF was told
    the SITL's barometer lag (EK3_HGT_DELAY 0), the vertical gains 20, 9, 6 (from 14, 7, 4)
    took the estimated gripper error from 0.035 to 0.032 m (paper a) and 0.054 to 0.051 m
    (paper b), the truth's from 0.064 to 0.058 m on paper (b). With the GPS lag told
    SIM_GPS1_LAG_MS + 15 ms the estimate's velocity is closer to the truth's, and a stiffer
    horizontal damping (kd 6 instead of 4) took paper (b) (its 7.564 s plan) to 0.033-0.034 m / 0.035-0.040 m
    (estimate / truth) and 0.06-0.08 m/s; paper (a) stays at 0.033-0.034 m by the estimate but
    0.067-0.075 m by the truth. With the EKF also told the SITL's sensor noise and the drag
    tilt's gripper swing taken out, the centre still sat 1.5 cm above the plan in paper (a)'s
    window (by the estimate); vertical 30, 11, 10 (from 20, 9, 6) took paper (a)'s truth from
    0.036-0.038 m to 0.030-0.035 m (three flights, one at load 13) and left paper (b) within its
    spread (0.030-0.032 m against 0.029-0.037 m)."""

    kp: Tuple[float, float, float] = (6.0, 6.0, 30.0)
    kd: Tuple[float, float, float] = (6.0, 6.0, 11.0)
    ki: Tuple[float, float, float] = (1.0, 1.0, 10.0)
    lead: float = 0.04
    integral_limit: float = 2.0


@dataclass
class AttitudeCommand:
    """One SET_ATTITUDE_TARGET's content, in W / B (the encoder converts to NED / FRD)."""

    attitude: np.ndarray       # R = W_R_B
    body_rates: np.ndarray     # omega in B (FLU), rad/s
    thrust_ratio: float        # of the full thrust, [0, 1]


@dataclass
class AttitudeLoop:
    plan: PlanTrajectory
    mass: float
    gravity: float
    full_thrust: float             # N at thrust_ratio 1
    max_tilt: float                # rad
    drag: DragModel = field(default_factory=DragModel)
    gains: LoopGains = field(default_factory=LoopGains)
    gripper_offset: Optional[np.ndarray] = None  # r_G in B: move the centre so the gripper keeps its path
    correction: Optional[StartCorrection] = None  # added to the plan (the start correction)
    _integral: np.ndarray = field(default_factory=lambda: np.zeros(3))
    _last_t: float = math.nan

    def command(self, t_plan: float, p: np.ndarray, v: np.ndarray, r_now: np.ndarray) -> AttitudeCommand:
        """The command at plan time ``t_plan`` for a vehicle at ``p``, ``v`` (W, now) with attitude ``r_now``."""
        g = self.gains
        t_ff = min(t_plan + g.lead, self.plan.end_time)
        now = self.plan.world(np.array([t_plan]))
        ff = self.plan.world(np.array([t_ff]))
        jerk = self.plan.jerk(np.array([t_ff]))[0]
        a_ff = ff.acceleration[0]
        shift, shift_rate = self.gripper_shift(t_plan)
        if self.correction is not None:
            c, dc, _ = self.correction.at(t_plan)
            shift, shift_rate = shift - c, shift_rate - dc
            a_ff = a_ff + self.correction.at(t_ff)[2]
            jerk = jerk + self.correction.jerk(t_ff)
        e_p, e_v = now.position[0] - shift - p, now.velocity[0] - shift_rate - v
        dt = 0.0 if math.isnan(self._last_t) else min(max(t_plan - self._last_t, 0.0), 0.1)
        self._last_t = t_plan
        self._integral = np.clip(self._integral + np.asarray(g.ki) * e_p * dt, -g.integral_limit, g.integral_limit)
        ratio = float(np.linalg.norm(a_ff + self.gravity * E3) / self.gravity)
        a_cmd = (a_ff + np.asarray(g.kp) * e_p + np.asarray(g.kd) * e_v + self._integral
                 - self.drag.force(v, r_now, ratio) / self.mass)
        f = self.mass * (a_cmd + self.gravity * E3)
        f = self._clamp_tilt(f)
        thrust = float(np.linalg.norm(f))
        z_b = f / thrust
        r_des = np.asarray(_core.attitude_from_thrust_direction_and_yaw(z_b, float(ff.yaw[0])))
        h = (self.mass / thrust) * (jerk - float(z_b @ jerk) * z_b)
        rates = np.array([-float(h @ r_des[:, 1]), float(h @ r_des[:, 0]), float(ff.yaw_rate[0]) * float(z_b[2])])
        return AttitudeCommand(r_des, rates, float(np.clip(thrust / self.full_thrust, 0.0, 1.0)))

    def gripper_shift(self, t_plan: float, dt: float = 0.01) -> "tuple[np.ndarray, np.ndarray]":
        """``(R_drag - R_plan) r_G`` at plan time ``t_plan`` (W, m) and its rate (central
        difference over ``dt``): how far the drag feed-forward's tilt moves the gripper off
        the plan's. Zero without a gripper offset or an active drag model."""
        if self.gripper_offset is None or not self.drag.active:
            return np.zeros(3), np.zeros(3)
        lo, hi = max(t_plan - dt, self.plan.start_time), min(t_plan + dt, self.plan.end_time)
        at = gripper_swing(self.plan, np.array([lo, t_plan, hi]), self.drag, self.gripper_offset, self.mass,
                           self.gravity)
        rate = (at[2] - at[0]) / (hi - lo) if hi > lo else np.zeros(3)
        return at[1], rate

    def _clamp_tilt(self, f: np.ndarray) -> np.ndarray:
        """Keep the thrust within ``max_tilt`` of the vertical (its vertical part kept)."""
        horizontal = math.hypot(f[0], f[1])
        vertical = max(f[2], 0.1 * self.mass * self.gravity)
        limit = vertical * math.tan(self.max_tilt)
        if horizontal <= limit:
            return np.array([f[0], f[1], vertical])
        s = limit / horizontal
        return np.array([f[0] * s, f[1] * s, vertical])


def attitude_target_message(encoder, time_boot_ms: int, cmd: AttitudeCommand):
    """SET_ATTITUDE_TARGET (attitude + body rates + thrust, nothing ignored) for ``cmd``;
    InvalidParameterError on a non-finite value (no NaN reaches the vehicle)."""
    from ..transport.dialect import mavlink

    q = r_to_quaternion_ned(cmd.attitude)
    rates = cmd.body_rates * np.array([1.0, -1.0, -1.0])  # FLU -> FRD
    values = [*q, *rates, cmd.thrust_ratio]
    if not all(math.isfinite(x) for x in values):
        raise _core.InvalidParameterError(f"SET_ATTITUDE_TARGET: non-finite value in {values}", "attitude_target")
    return mavlink.MAVLink_set_attitude_target_message(
        time_boot_ms, encoder.target_system, encoder.target_component, 0, list(map(float, q)),
        float(rates[0]), float(rates[1]), float(rates[2]), float(cmd.thrust_ratio))


__all__ = ["AttitudeLoop", "AttitudeCommand", "LoopGains", "attitude_target_message"]
