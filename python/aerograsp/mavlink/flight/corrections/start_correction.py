"""The transfer in re-planned from the vehicle's measured state, with the closure fixed in time.

A real vehicle never sits exactly on the plan's start: PX4's SIH vehicle, holding a fixed
setpoint, wanders 0.1-0.4 m around it with 0.2-0.5 m/s of velocity (it follows an estimate
that moves with the simulated GPS's correlated noise; docs/flying-px4.md). Waiting for it to
come within 0.1 m and 0.1 m/s can take forever. Instead, the plan is streamed from wherever the
vehicle is when it starts: the reference is the plan plus a correction ``c(t)`` that starts
at the measured offset and vanishes before the closure,

    r_ref(t) = r_plan(t) + c(t),   c(t0) = p_meas - r_plan(t0),   c'(t0) = v_meas - r_plan'(t0),
    c''(t0) = 0,  and c = c' = c'' = 0 from t1 on,

with ``c`` the quintic Hermite polynomial of those six conditions (per axis), ``t0`` the plan's
start and ``t1`` the start of the closure window. The closure itself - where the gripper
meets the target - is exactly the plan's, at the plan's times; only the transfer in changes,
and by an amount that shrinks with the offset (a 0.3 m, 0.3 m/s offset along one axis over a 2.2 s transfer
in adds at most 0.9 m/s^2, see :meth:`StartCorrection.peak_acceleration`).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence, Tuple

import numpy as np

from .... import _core


def _quintic_basis(u: float) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hermite basis for (value, slope) at u = 0 with zero second derivative there and zero
    value, slope and curvature at u = 1: returns (h, h', h'') for [value, slope] weights."""
    # h0: h0(0)=1, h0'(0)=0, h0''(0)=0, h0(1)=h0'(1)=h0''(1)=0 -> 1 - 10u^3 + 15u^4 - 6u^5
    # h1: h1(0)=0, h1'(0)=1, h1''(0)=0, zero at 1           -> u - 6u^3 + 8u^4 - 3u^5
    h = np.array([1 - 10 * u ** 3 + 15 * u ** 4 - 6 * u ** 5, u - 6 * u ** 3 + 8 * u ** 4 - 3 * u ** 5])
    dh = np.array([-30 * u ** 2 + 60 * u ** 3 - 30 * u ** 4, 1 - 18 * u ** 2 + 32 * u ** 3 - 15 * u ** 4])
    ddh = np.array([-60 * u + 180 * u ** 2 - 120 * u ** 3, -36 * u + 96 * u ** 2 - 60 * u ** 3])
    return h, dh, ddh


@dataclass(frozen=True)
class StartCorrection:
    """The correction ``c(t)`` (W frame) from ``t0`` to ``t1``: offset and velocity offset at t0."""

    t0: float
    t1: float
    offset: np.ndarray
    velocity_offset: np.ndarray

    @staticmethod
    def between(t0: float, t1: float, offset, velocity_offset) -> "StartCorrection":
        """Checked constructor: t1 > t0, finite 3-vectors (InvalidParameterError otherwise)."""
        p, v = np.asarray(offset, dtype=float).reshape(3), np.asarray(velocity_offset, dtype=float).reshape(3)
        if not (np.isfinite(t0) and np.isfinite(t1) and t1 > t0):
            raise _core.InvalidParameterError(f"start correction: needs t1 > t0, got [{t0!r}, {t1!r}]",
                                              "start_correction.window")
        if not (np.all(np.isfinite(p)) and np.all(np.isfinite(v))):
            raise _core.InvalidParameterError("start correction: non-finite measured state", "start_correction.state")
        return StartCorrection(float(t0), float(t1), p, v)

    @property
    def duration(self) -> float:
        return self.t1 - self.t0

    def at(self, t: float) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(c, c', c'') at plan time ``t`` (zero outside [t0, t1])."""
        if t >= self.t1 or t < self.t0:
            zero = np.zeros(3)
            return zero, zero, zero
        T = self.duration
        u = (t - self.t0) / T
        h, dh, ddh = _quintic_basis(u)
        # the slope weight is in units of u: v_offset * T
        c = h[0] * self.offset + h[1] * T * self.velocity_offset
        dc = (dh[0] * self.offset + dh[1] * T * self.velocity_offset) / T
        ddc = (ddh[0] * self.offset + ddh[1] * T * self.velocity_offset) / T ** 2
        return c, dc, ddc

    def jerk(self, t: float) -> np.ndarray:
        """The third derivative of ``c`` at plan time ``t`` (zero outside [t0, t1]): what the
        correction adds to the plan's jerk (the body-rate feed-forward of ``--control attitude``)."""
        if t >= self.t1 or t < self.t0:
            return np.zeros(3)
        T = self.duration
        u = (t - self.t0) / T
        # third derivatives of the two basis polynomials of _quintic_basis
        d3 = np.array([-60 + 360 * u - 360 * u ** 2, -36 + 192 * u - 180 * u ** 2])
        return (d3[0] * self.offset + d3[1] * T * self.velocity_offset) / T ** 3

    def peak_acceleration(self, samples: int = 201) -> float:
        """Largest |c''| over [t0, t1], m/s^2 (what the correction adds to the plan's acceleration)."""
        return peak_acceleration([self], self.t0, self.t1, samples)


def peak_acceleration(corrections: Sequence[StartCorrection], t0: float, t1: float, samples: int = 201) -> float:
    """Largest |sum of c''| of ``corrections`` (added together, as re-anchoring adds its anchors)
    over [t0, t1), sampled at ``samples`` evenly spaced times, m/s^2."""
    ts = np.linspace(t0, t1, samples, endpoint=False)
    return float(max(np.linalg.norm(sum(c.at(t)[2] for c in corrections)) for t in ts))


__all__ = ["StartCorrection", "peak_acceleration"]
