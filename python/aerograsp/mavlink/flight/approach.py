"""The path from wherever the vehicle is to the plan's start: straight minimum-jerk segments.

Each segment moves along a straight line with the quintic ``s(u) = 10u^3 - 15u^4 + 6u^5``
(zero velocity and acceleration at both ends), and turns the yaw the short way round with
the same profile. Its duration makes the peak speed ``1.875 d / T`` equal the requested
speed (at least 1 s, so that a tiny correction is not a jerk). Everything is in W.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import List, Sequence, Tuple

import numpy as np

from ..transport.frames import wrap_pi

#: Peak speed of the minimum-jerk profile, in units of distance / duration.
PEAK_SPEED_FACTOR = 1.875
MIN_SEGMENT_DURATION = 1.0  # s


@dataclass(frozen=True)
class PathPoint:
    """A W-frame point of the approach with its derivatives (m, m/s, m/s^2, rad, rad/s)."""

    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    yaw: float
    yaw_rate: float


@dataclass(frozen=True)
class _Segment:
    start: np.ndarray
    delta: np.ndarray
    yaw: float
    yaw_delta: float
    duration: float

    def at(self, t: float) -> PathPoint:
        u = min(max(t / self.duration, 0.0), 1.0)
        s = u ** 3 * (10 - 15 * u + 6 * u * u)
        ds = 30 * u * u * (1 - u) ** 2 / self.duration
        dds = 60 * u * (1 - u) * (1 - 2 * u) / self.duration ** 2
        return PathPoint(self.start + s * self.delta, ds * self.delta, dds * self.delta,
                         float(wrap_pi(self.yaw + s * self.yaw_delta)), ds * self.yaw_delta)


class ApproachPath:
    """Minimum-jerk segments through ``waypoints`` [(position W (3,), yaw)] at ``speed`` m/s peak."""

    def __init__(self, waypoints: Sequence[Tuple[Sequence[float], float]], speed: float) -> None:
        self._segments: List[_Segment] = []
        for (p0, y0), (p1, y1) in zip(waypoints[:-1], waypoints[1:]):
            p0, p1 = np.asarray(p0, dtype=float), np.asarray(p1, dtype=float)
            delta, yaw_delta = p1 - p0, float(wrap_pi(y1 - y0))
            if np.linalg.norm(delta) < 0.01 and abs(yaw_delta) < 0.01:
                continue  # nothing to do on this leg
            turn_time = PEAK_SPEED_FACTOR * abs(yaw_delta) / 1.0  # at most ~1 rad/s of yaw rate
            duration = max(PEAK_SPEED_FACTOR * float(np.linalg.norm(delta)) / speed, turn_time, MIN_SEGMENT_DURATION)
            self._segments.append(_Segment(p0, delta, float(y0), yaw_delta, duration))
        self._end = PathPoint(np.asarray(waypoints[-1][0], dtype=float), np.zeros(3), np.zeros(3),
                              float(wrap_pi(waypoints[-1][1])), 0.0)

    @property
    def duration(self) -> float:
        """Total time of the path, s."""
        return sum(s.duration for s in self._segments)

    @property
    def length(self) -> float:
        """Total distance of the path, m."""
        return float(sum(np.linalg.norm(s.delta) for s in self._segments))

    def at(self, t: float) -> PathPoint:
        """The point at ``t`` s from the path's start (its end after ``duration``)."""
        for seg in self._segments:
            if t <= seg.duration:
                return seg.at(t)
            t -= seg.duration
        return self._end


def approach_waypoints(current: np.ndarray, current_yaw: float, start: np.ndarray, start_yaw: float,
                       climb_first: bool) -> List[Tuple[np.ndarray, float]]:
    """current -> (climb to the start's height first, if asked) -> start; W frame.

    Climbing first keeps a vehicle that leaves the ground from dragging across it.
    """
    points = [(current, current_yaw)]
    if climb_first:
        points.append((np.array([current[0], current[1], start[2]]), current_yaw))
    points.append((start, start_yaw))
    return points


def yaw_or(default: float, value: "float | None") -> float:
    """``value`` when it is a finite number, else ``default``."""
    return default if value is None or not math.isfinite(value) else float(value)


__all__ = ["ApproachPath", "PathPoint", "approach_waypoints", "yaw_or"]
