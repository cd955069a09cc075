"""The estimate's velocity made consistent with its own position (``fly --control attitude`` on PX4).

aerograsp's loop damps on the velocity the autopilot reports and is judged on the position it
reports. On PX4's SIH, with the motion-capture stand-in, EKF2's velocity (LOCAL_POSITION_NED
vx, vy, vz) was not the derivative of its own position: over 1 s windows the two differed by
0.09 m/s RMS and up to 0.17 m/s along one axis (PX4's log, vehicle_local_position; EKF2's output
predictor runs its IMU-propagated state ahead of the fused one). A PD loop settles where
``kp e_p + kd e_v = 0``: with kd / kp = 1 s, a 0.15 m/s velocity bias holds the position 0.15 m
off the plan - what the closure showed (docs/flying-px4.md).

So the velocity the loop uses is the reported one plus the low-frequency part of what it
misses: over the last ``window`` seconds of samples,

    b = (p(t) - p(t - window) - integral of v dt) / window,     v_loop = v + b,

i.e. the mean of ``dp/dt - v`` (the trapezoid rule over the reported samples). The reported
velocity keeps its high-frequency content (the damping), the position's own rate sets its mean.
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field
from typing import Deque, Tuple

import numpy as np

from ... import _core


@dataclass
class VelocityConsistency:
    """Running bias ``b`` (W, m/s) between the rate of the reported position and the reported velocity."""

    window: float = 0.5  # s of samples the bias is the mean over
    _samples: Deque[Tuple[float, np.ndarray, np.ndarray]] = field(default_factory=deque)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.window) and self.window > 0.0):
            raise _core.InvalidParameterError(f"velocity consistency window must be > 0 s, got {self.window!r}",
                                              "velocity_window")

    def observe(self, t: float, p: np.ndarray, v: np.ndarray) -> None:
        """A reported sample at vehicle time ``t`` (s): position ``p``, velocity ``v`` (W). Samples
        out of order or non-finite are ignored."""
        p, v = np.asarray(p, dtype=float), np.asarray(v, dtype=float)
        if not (math.isfinite(t) and np.all(np.isfinite(p)) and np.all(np.isfinite(v))):
            return
        if self._samples and t <= self._samples[-1][0]:
            return
        self._samples.append((t, p, v))
        while len(self._samples) > 2 and self._samples[1][0] <= t - self.window:
            self._samples.popleft()

    def bias(self) -> np.ndarray:
        """``b``: zero until the samples span at least half the window."""
        if len(self._samples) < 2:
            return np.zeros(3)
        t0, p0, _ = self._samples[0]
        t1, p1, _ = self._samples[-1]
        span = t1 - t0
        if span < 0.5 * self.window:
            return np.zeros(3)
        integral = np.zeros(3)
        for (ta, _, va), (tb, _, vb) in zip(list(self._samples)[:-1], list(self._samples)[1:]):
            integral += 0.5 * (va + vb) * (tb - ta)
        return (p1 - p0 - integral) / span


__all__ = ["VelocityConsistency"]
