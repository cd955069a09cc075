"""An outer loop on the gripper's own error through the approach and the closure (``fly --closure-loop``).

The autopilot's position loop is told where the *centre* should be, and closes on the centre:
it never sees the gripper's error, and it has no integral action on position (PX4's
integrators act on velocity). Over the closure window the grasp is judged on the gripper
``O_G = p + R r_G`` against the target (from LOCAL_POSITION_NED and ATTITUDE). This loop
closes on exactly that, from ``lead_time`` s before the closure window to its end:

    e(t)  = (p_est + R_est r_G) - (p_plan(t) + R_plan(t) r_G)
    c'(t) = -s(t) K_i e(t)                  (per W axis; K_i = diag(ki_xy, ki_xy, ki_z))
    setpoint = plan + c,  velocity feed-forward + c'

with ``s(t)`` the gain's smooth fade-in (a smoothstep over ``fade_in`` s from the loop's start),
so that ``c`` starts at zero with zero slope. The reference is the *plan's* gripper point,
not the target's: over the closure window the two coincide (the plan is built so), and before
it - in the approach, where the loop already acts - the target is not where the gripper should
be, the plan's gripper is. ``R_plan`` is the flat output's attitude (thrust along
``a + g e3``), the same as the planner's.

Bounds (anti-windup): ``|c| <= max_offset`` (the integrator stops growing outward at the
bound) and ``|c'| <= max_rate``. ``c`` is piecewise linear between measurements (the last
rate, held at most ``HOLD`` s without a fresh one), so the position setpoint and its velocity
feed-forward stay consistent. At the end of the closure window ``c`` is frozen and faded out
(a smoothstep over ``fade_out`` s, longer if its rate would pass ``max_rate``; its derivatives
fed forward), so the bounds hold throughout. A non-finite measurement is
skipped (counted), and a non-finite correction is never returned.

The gains' bounds come from a linear model of PX4's position cascade as fly configures it
(``tools/sitl/closure_loop_margins.py``: horizontally at most 1.5 1/s, vertically 2.5 1/s keeps 71
deg of phase margin). Measured on PX4 SIH (docs/flying-px4.md section 17): the horizontal loop
makes the closure worse - it integrates the reversal's overshoot, which PX4's own loop is
removing, and carries it into the closure - while the vertical loop alone takes out the estimate's
slow height offset: so the default is ``ki_xy`` 0, ``ki_z`` 2.5, on for PX4's position path.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional, Tuple

import numpy as np

from .... import _core
from ...setpoints.trajectory import PlanTrajectory
from .drag import attitude_of_acceleration

#: s: the last measured rate is extrapolated at most this long (then c holds still).
HOLD = 0.1


@dataclass(frozen=True)
class ClosureLoopSettings:
    """The loop's gains (1/s), timing (s) and bounds (m, m/s); :meth:`checked` validates them."""

    ki_xy: float = 0.0  # 1.5 is the largest that does not ring; flown, it made the closure worse (module doc)
    ki_z: float = 2.5
    lead_time: float = 1.5
    fade_in: float = 0.3
    fade_out: float = 0.5
    max_offset: float = 0.15
    max_rate: float = 0.3

    def checked(self, field_name: str = "--closure-loop") -> "ClosureLoopSettings":
        """``self``, or InvalidParameterError naming ``field_name`` when a value is out of range."""
        ranges = {"ki_xy": (0.0, 10.0), "ki_z": (0.0, 10.0), "lead_time": (0.0, 5.0), "fade_in": (0.0, 2.0),
                  "fade_out": (0.0, 5.0), "max_offset": (0.0, 0.5), "max_rate": (0.0, 2.0)}
        for name, (low, high) in ranges.items():
            value = getattr(self, name)
            closed_low = name in ("ki_xy", "ki_z")  # a gain may be 0 on one axis; the others must be > 0
            if not (math.isfinite(value) and (low <= value if closed_low else low < value) and value <= high):
                raise _core.InvalidParameterError(f"{field_name}: {name} must be in "
                                                  f"{'[' if closed_low else '('}{low:g}, {high:g}], got {value!r}",
                                                  field_name)
        if self.fade_in > self.lead_time:
            raise _core.InvalidParameterError(f"{field_name}: fade_in ({self.fade_in:g} s) longer than lead_time "
                                              f"({self.lead_time:g} s)", field_name)
        return self

    def as_dict(self) -> dict:
        return {"ki_xy_1_s": self.ki_xy, "ki_z_1_s": self.ki_z, "lead_time_s": self.lead_time,
                "fade_in_s": self.fade_in, "fade_out_s": self.fade_out, "max_offset_m": self.max_offset,
                "max_rate_m_s": self.max_rate}


def smoothstep(u: float) -> Tuple[float, float, float]:
    """(s, ds/du, d2s/du2) of the cubic smoothstep 3u^2 - 2u^3, clamped to [0, 1]."""
    if u <= 0.0:
        return 0.0, 0.0, 0.0
    if u >= 1.0:
        return 1.0, 0.0, 0.0
    return 3 * u * u - 2 * u ** 3, 6 * u - 6 * u * u, 6 - 12 * u


def plan_gripper(plan: PlanTrajectory, t: float, offset_body: np.ndarray, gravity: float) -> np.ndarray:
    """The plan's gripper point ``p_plan + R_plan r_G`` at plan time ``t`` (W, m)."""
    w = plan.world(np.array([min(max(t, plan.start_time), plan.end_time)]))
    r = attitude_of_acceleration(w.acceleration[0], float(w.yaw[0]), gravity)
    return w.position[0] + r @ offset_body


def _within(vector: np.ndarray, bound: float) -> np.ndarray:
    norm = float(np.linalg.norm(vector))
    return vector if norm <= bound else vector * (bound / norm)


@dataclass
class ClosureLoop:
    """The loop over plan times ``[start, end]`` = [window start - lead_time, window end]."""

    settings: ClosureLoopSettings
    window: Tuple[float, float]
    offset_body: np.ndarray
    reference: object = None  # callable t -> the plan's gripper point (W); set by :meth:`for_plan`
    c: np.ndarray = field(default_factory=lambda: np.zeros(3))     # at time t_k
    rate: np.ndarray = field(default_factory=lambda: np.zeros(3))  # c' from t_k on
    t_k: Optional[float] = None
    frozen: bool = False
    updates: int = 0
    skipped: int = 0
    peak_offset: float = 0.0
    peak_rate: float = 0.0
    peak_error: float = 0.0
    trace: list = field(default_factory=list)  # [t, e (3), c (3)] per measurement, for flight.json

    @staticmethod
    def for_plan(settings: ClosureLoopSettings, plan: PlanTrajectory, offset_body, gravity: float
                 ) -> Optional["ClosureLoop"]:
        """The loop of a plan with a closure window (None without one)."""
        window = plan.grasp_window()
        if window is None:
            return None
        r_g = np.asarray(offset_body, dtype=float).reshape(3)
        loop = ClosureLoop(settings.checked(), (float(window[0]), float(window[1])), r_g)
        loop.reference = lambda t: plan_gripper(plan, t, r_g, gravity)
        return loop

    @property
    def start(self) -> float:
        return self.window[0] - self.settings.lead_time

    def gain_weight(self, t: float) -> float:
        """s(t): 0 before the start, the smoothstep over fade_in, 1 to the window's end, 0 after."""
        if t > self.window[1]:
            return 0.0
        return smoothstep((t - self.start) / self.settings.fade_in)[0]

    def _value(self, t: float) -> np.ndarray:
        """c at ``t`` (<= the window's end) from the last update: linear, at most HOLD s on."""
        if self.t_k is None:
            return np.zeros(3)
        return _within(self.c + self.rate * min(max(t - self.t_k, 0.0), HOLD), self.settings.max_offset)

    def observe(self, t: float, p_w, r_w) -> None:
        """A measured centre ``p_w`` and attitude ``r_w`` (W) at plan time ``t``."""
        if t < self.start or self.frozen:
            return
        if t > self.window[1]:  # the closure is over: c keeps its value at the window's end
            self.c, self.rate, self.t_k, self.frozen = self._value(self.window[1]), np.zeros(3), self.window[1], True
            return
        p, r = np.asarray(p_w, dtype=float), np.asarray(r_w, dtype=float)
        if not (np.all(np.isfinite(p)) and np.all(np.isfinite(r))):
            self.skipped += 1
            return
        error = p + r @ self.offset_body - self.reference(t)
        if not np.all(np.isfinite(error)):
            self.skipped += 1
            return
        self.c = self._value(t)
        gains = np.array([self.settings.ki_xy, self.settings.ki_xy, self.settings.ki_z])
        rate = _within(-self.gain_weight(t) * gains * error, self.settings.max_rate)
        norm = float(np.linalg.norm(self.c))
        if norm >= self.settings.max_offset * (1.0 - 1e-9):  # anti-windup: no growth outward at the bound
            outward = float(rate @ self.c) / norm
            if outward > 0.0:
                rate = rate - outward * self.c / norm
        self.rate, self.t_k = rate, t
        self.trace.append([round(float(x), 5) for x in (t, *error, *self.c)])
        self.updates += 1
        self.peak_error = max(self.peak_error, float(np.linalg.norm(error)))
        self.peak_offset = max(self.peak_offset, float(np.linalg.norm(self.c)))
        self.peak_rate = max(self.peak_rate, float(np.linalg.norm(rate)))

    def fade_out_time(self, frozen: np.ndarray) -> float:
        """fade_out, or longer when the smoothstep's peak rate (1.5 |c| / T) would pass max_rate."""
        return max(self.settings.fade_out, 1.5 * float(np.linalg.norm(frozen)) / self.settings.max_rate)

    def at(self, t: float) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(c, c', c'') at plan time ``t`` (W): what is added to the position, velocity and
        acceleration setpoints. Zero before the loop's start and after its fade-out."""
        zero = np.zeros(3)
        if t < self.start or self.t_k is None:
            return zero, zero, zero
        if t <= self.window[1] and not (self.frozen and t >= self.t_k):
            held = self.t_k <= t < self.t_k + HOLD and np.linalg.norm(self._value(t)) < self.settings.max_offset
            out = (self._value(t), self.rate.copy() if held else zero, zero)
        else:  # frozen at the window's end, faded out over fade_out
            frozen = self._value(self.window[1]) if not self.frozen else self.c
            fo = self.fade_out_time(frozen)
            s, ds, dds = smoothstep((t - self.window[1]) / fo)
            out = ((1.0 - s) * frozen, -ds / fo * frozen, -dds / fo ** 2 * frozen)
        if not all(np.all(np.isfinite(x)) for x in out):  # never reached by construction; never sent either
            return zero, zero, zero
        return out

    def describe(self) -> dict:
        """What flight.json reports: the settings, the span, and the largest values applied."""
        return {"settings": self.settings.as_dict(), "from": self.start, "window": list(self.window),
                "updates": self.updates, "skipped_non_finite": self.skipped,
                "peak_offset_m": self.peak_offset, "peak_rate_m_s": self.peak_rate,
                "peak_gripper_error_m": self.peak_error, "final_offset_m": self.c.tolist(),
                "trace_t_error_offset": self.trace}


__all__ = ["ClosureLoop", "ClosureLoopSettings", "plan_gripper", "smoothstep", "HOLD"]
