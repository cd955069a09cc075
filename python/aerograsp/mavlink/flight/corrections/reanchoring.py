"""Mid-flight re-anchoring: the setpoint continues from the vehicle's measured state before the closure.

PX4's position loop lags a fast transfer by 0.3-0.5 m, then overshoots the reversal before the
closure and unwinds that overshoot on its own, differently in every flight (docs/flying-px4.md,
sections 11 and 16). Re-anchoring replaces that unwinding with a planned return: at an anchor
instant ``t_k`` fly measures the vehicle's offset from the setpoint it is streaming
(LOCAL_POSITION_NED against the setpoint of that time) and adds to the stream a correction that
starts at that offset and fades out by ``t_end``, the start (or the middle) of the closure window:

    d_k(t_k) = p_meas - s(t_k),   d_k'(t_k) = v_meas - s'(t_k),   d_k''(t_k) = 0,
    d_k = d_k' = d_k'' = 0 from t_end on,

``s`` being the setpoint streamed until then (the plan with every other correction and the
earlier anchors' ``d_j``). Each ``d_k`` is the quintic of :class:`.start_correction.StartCorrection`
(the start correction's construction, at ``t_k`` instead of the plan's start); the anchors add
up, so at ``t_k`` the setpoint's position (and velocity) is the measured one, its acceleration
is continuous (``d_k''(t_k) = 0``), it is C2 between anchors, and from ``t_end`` on it is the
plan's again. With ``velocity=False`` only the position is re-anchored (``d_k'(t_k) = 0``).

The acceleration the anchors add, ``|sum_k d_k''|`` over ``[t_k, t_end]``, is checked against
``max_acceleration`` before an anchor is taken: an anchor that would exceed it is not taken
(reported, the stream stays as it was), and so is one whose measured state is not finite.
Every anchor, taken or not, is reported (flight.json's ``reanchoring``, a milestone line).

Measured on PX4 SITL (docs/flying-px4.md, section 18; flown interleaved with the default): one
anchor 0.6 s before the closure, faded out by its middle, kept the gripper within 10 cm in 18 of
29 flights against the default's 23 of 30; anchors every 0.25 s did 11 of 20. So ``--reanchor``
is opt-in: most misses come from a height error that builds after the anchor.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, List, Optional, Tuple

import numpy as np

from .... import _core
from .start_correction import StartCorrection, peak_acceleration

#: Where the anchors' correction has faded out: the closure window's start or its middle.
BLEND_ENDS = ("closure-start", "closure-middle")
#: The shortest blend an anchor may have, s: a shorter one would ask for a jump.
MIN_BLEND = 0.2
#: Samples per anchor for the added acceleration's peak (over at most ~1 s: every 5 ms or closer).
PEAK_SAMPLES = 201


@dataclass(frozen=True)
class ReanchorSchedule:
    """When and how to re-anchor (the options of ``--reanchor``; s, m/s^2).

    ``before``: the first anchor this long before the closure window's start; ``every``: then
    again every ``every`` s (0: one anchor) while at least ``MIN_BLEND`` s remain to ``t_end``
    and the closure has not started; ``blend_end``: one of :data:`BLEND_ENDS`; ``velocity``:
    re-anchor the velocity too; ``max_acceleration``: the bound on the added acceleration."""

    before: float
    every: float = 0.0
    blend_end: str = "closure-start"
    velocity: bool = True
    max_acceleration: float = 3.0

    @staticmethod
    def checked(before: float, every: float = 0.0, blend_end: str = "closure-start", velocity: bool = True,
                max_acceleration: float = 3.0) -> "ReanchorSchedule":
        """Checked constructor: InvalidParameterError naming the option otherwise."""
        if not (math.isfinite(before) and 0.0 < before <= 10.0):
            raise _core.InvalidParameterError(f"--reanchor: must be in (0, 10] s before the closure, got {before!r}",
                                              "--reanchor")
        if not (math.isfinite(every) and (every == 0.0 or 0.05 <= every <= 10.0)):
            raise _core.InvalidParameterError(f"--reanchor-every: must be 0 (one anchor) or in [0.05, 10] s, "
                                              f"got {every!r}", "--reanchor-every")
        if blend_end not in BLEND_ENDS:
            raise _core.InvalidParameterError(f"--reanchor-until: must be one of {', '.join(BLEND_ENDS)}, "
                                              f"got {blend_end!r}", "--reanchor-until")
        if not (math.isfinite(max_acceleration) and 0.0 < max_acceleration <= 20.0):
            raise _core.InvalidParameterError(f"--reanchor-max-acceleration: must be in (0, 20] m/s^2, "
                                              f"got {max_acceleration!r}", "--reanchor-max-acceleration")
        return ReanchorSchedule(float(before), float(every), blend_end, bool(velocity), float(max_acceleration))

    def times(self, window: Tuple[float, float], plan_start: float) -> Tuple[List[float], float]:
        """The anchor instants (plan time) and ``t_end`` for a closure ``window``;
        InvalidParameterError (``--reanchor``) when the first anchor is not inside the plan's
        transfer in with at least MIN_BLEND s of blend."""
        t_end = window[0] if self.blend_end == "closure-start" else 0.5 * (window[0] + window[1])
        first = window[0] - self.before
        if first <= plan_start or t_end - first < MIN_BLEND:
            raise _core.InvalidParameterError(
                f"--reanchor: {self.before:g} s before the closure (t = {window[0]:.3f} s) is t = {first:.3f} s, "
                f"not inside the transfer in (t > {plan_start:.3f} s, >= {MIN_BLEND:g} s before t = {t_end:.3f} s)",
                "--reanchor")
        anchors = [first]
        while self.every > 0.0:
            nxt = anchors[-1] + self.every
            if nxt >= window[0] or t_end - nxt < MIN_BLEND:
                break
            anchors.append(nxt)
        return anchors, t_end

    def describe(self) -> dict:
        return {"before_s": self.before, "every_s": self.every, "until": self.blend_end,
                "velocity": self.velocity, "max_acceleration_m_s2": self.max_acceleration}


class Reanchoring:
    """The anchors of one flight and the correction they add (W frame, plan time)."""

    def __init__(self, schedule: ReanchorSchedule, window: Tuple[float, float], plan_start: float) -> None:
        self.schedule = schedule
        self.due, self.t_end = schedule.times(window, plan_start)
        self.parts: List[StartCorrection] = []
        self.reports: List[dict] = []

    def at(self, t: float) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(d, d', d'') at plan time ``t``: the sum of the anchors taken (zero before the first
        and from ``t_end`` on)."""
        d, dd, ddd = np.zeros(3), np.zeros(3), np.zeros(3)
        for part in self.parts:
            c, dc, ddc = part.at(t)
            d, dd, ddd = d + c, dd + dc, ddd + ddc
        return d, dd, ddd

    def observe(self, t: float, offset, velocity_offset, say: Callable[[str], None]) -> Optional[dict]:
        """At plan time ``t`` with the vehicle ``offset`` (m) and ``velocity_offset`` (m/s) off the
        setpoint streamed for ``t``: take the next anchor if it is due; its report, or None."""
        if not self.due or t < self.due[0]:
            return None
        scheduled = self.due.pop(0)
        while self.due and self.due[0] <= t:  # a late measurement takes one anchor, not a burst
            scheduled, skipped = self.due.pop(0), scheduled
            self.reports.append({"scheduled": skipped, "t": float(t), "until": self.t_end, "taken": False,
                                 "reason": "no position report between it and the next anchor"})
            say(f"t = {t:.3f} s: not re-anchored at t = {skipped:.3f} s (no position report between it and the next)")
        p = np.asarray(offset, dtype=float).reshape(3)
        v = np.asarray(velocity_offset, dtype=float).reshape(3) if self.schedule.velocity else np.zeros(3)
        report = {"scheduled": scheduled, "t": float(t), "until": self.t_end, "offset_m": p.tolist(),
                  "velocity_offset_m_s": v.tolist()}
        if self.t_end - t < MIN_BLEND:
            report.update(taken=False, reason=f"measured at t = {t:.3f} s, < {MIN_BLEND:g} s before t = {self.t_end:.3f} s")
        elif not (np.all(np.isfinite(p)) and np.all(np.isfinite(v))):
            report.update(taken=False, reason="non-finite measured state")
        else:
            part = StartCorrection.between(t, self.t_end, p, v)
            peak = peak_acceleration(self.parts + [part], t, self.t_end, PEAK_SAMPLES)
            report["peak_acceleration_m_s2"] = peak
            if peak > self.schedule.max_acceleration:
                report.update(taken=False, reason=f"would add {peak:.2f} m/s^2 > --reanchor-max-acceleration "
                                                  f"{self.schedule.max_acceleration:g}")
            else:
                self.parts.append(part)
                report["taken"] = True
        self.reports.append(report)
        what = "re-anchored" if report["taken"] else "not re-anchored (" + report["reason"] + ")"
        say(f"t = {t:.3f} s: {what}: {np.linalg.norm(p):.3f} m and {np.linalg.norm(v):.3f} m/s off the setpoint, "
            f"faded out by t = {self.t_end:.3f} s"
            + (f" (adds <= {report['peak_acceleration_m_s2']:.2f} m/s^2)" if "peak_acceleration_m_s2" in report else ""))
        return report

    def describe(self) -> dict:
        """flight.json's ``reanchoring``: the schedule and every anchor."""
        return {**self.schedule.describe(), "until_t": self.t_end, "anchors": self.reports}


__all__ = ["BLEND_ENDS", "MIN_BLEND", "ReanchorSchedule", "Reanchoring"]
