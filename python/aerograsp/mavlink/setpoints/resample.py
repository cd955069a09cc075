"""Hermite interpolation between a plan's own samples.

A plan's CSV carries every quantity together with its next derivatives (position with
velocity and acceleration, velocity with acceleration and jerk, ...). Between two rows we
therefore use the Hermite polynomial that matches the quantity *and* its first two (or one)
derivatives at both rows: quintic with two derivatives, cubic with one. It reproduces the
rows exactly, is C2 (resp. C1) across rows, and its error is O(h^6) (resp. O(h^4)) for a
sample spacing h - far below float32 precision at the planner's 200 Hz. Nothing is
extrapolated: times outside the plan are clamped to its first or last row.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np


def _quintic_basis(s: np.ndarray) -> "tuple[np.ndarray, ...]":
    s2, s3 = s * s, s * s * s
    s4, s5 = s3 * s, s3 * s2
    return (1 - 10 * s3 + 15 * s4 - 6 * s5,       # y0
            s - 6 * s3 + 8 * s4 - 3 * s5,         # h y0'
            0.5 * s2 - 1.5 * s3 + 1.5 * s4 - 0.5 * s5,  # h^2 y0''
            10 * s3 - 15 * s4 + 6 * s5,           # y1
            -4 * s3 + 7 * s4 - 3 * s5,            # h y1'
            0.5 * s3 - s4 + 0.5 * s5)             # h^2 y1''


def _cubic_basis(s: np.ndarray) -> "tuple[np.ndarray, ...]":
    s2, s3 = s * s, s * s * s
    return (1 - 3 * s2 + 2 * s3, s - 2 * s2 + s3, 3 * s2 - 2 * s3, s3 - s2)


def interval_index(knots: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Index i of the interval [knots[i], knots[i+1]] holding each time (clamped to the ends)."""
    return np.clip(np.searchsorted(knots, times, side="right") - 1, 0, len(knots) - 2)


def hermite(knots: np.ndarray, derivatives: Sequence[np.ndarray], times: np.ndarray) -> np.ndarray:
    """Evaluate at ``times`` the Hermite interpolant of samples at strictly increasing ``knots``.

    ``derivatives`` is ``[y, y']`` (cubic) or ``[y, y', y'']`` (quintic); each is (N,) or
    (N, d). Times outside [knots[0], knots[-1]] are clamped.
    """
    knots = np.asarray(knots, dtype=float)
    times = np.clip(np.asarray(times, dtype=float), knots[0], knots[-1])
    i = interval_index(knots, times)
    h = knots[i + 1] - knots[i]
    s = (times - knots[i]) / h
    ys = [np.asarray(d, dtype=float) for d in derivatives]
    shape = (-1,) + (1,) * (ys[0].ndim - 1)  # broadcast the per-time weights over columns
    h = h.reshape(shape)
    if len(ys) == 3:
        b = [w.reshape(shape) for w in _quintic_basis(s)]
        y, dy, ddy = ys
        return (b[0] * y[i] + b[1] * h * dy[i] + b[2] * h * h * ddy[i]
                + b[3] * y[i + 1] + b[4] * h * dy[i + 1] + b[5] * h * h * ddy[i + 1])
    if len(ys) == 2:
        b = [w.reshape(shape) for w in _cubic_basis(s)]
        y, dy = ys
        return b[0] * y[i] + b[1] * h * dy[i] + b[2] * y[i + 1] + b[3] * h * dy[i + 1]
    raise ValueError("hermite: pass [y, dy] or [y, dy, ddy]")


def uniform_times(start: float, end: float, rate: float) -> np.ndarray:
    """``start, start + 1/rate, ...`` up to ``end``, with ``end`` itself always the last time."""
    n = int(np.floor((end - start) * rate + 1e-9))
    times = start + np.arange(n + 1) / rate
    if end - times[-1] > 1e-9:
        times = np.append(times, end)
    return times


__all__ = ["hermite", "interval_index", "uniform_times"]
