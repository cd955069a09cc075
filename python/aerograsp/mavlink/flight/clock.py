"""The stream clock of ``aerograsp fly``: the vehicle's own clock, as seen through its telemetry.

Setpoints are paced, stamped (``time_boot_ms``) and compared with the vehicle's position on
one clock. Using the vehicle's (the ``time_boot_ms`` of its LOCAL_POSITION_NED, ATTITUDE,
...) rather than ours makes the plan run at the vehicle's pace: a simulator running
``speedup`` times faster than real time, or one that falls behind under load, is streamed
to at the rate its own time advances, and a measured position is compared with the plan at
the very time it was measured.

The estimate is the latest stamp received, advanced at ``speedup`` x the wall clock since
it arrived - but by no more than ``HORIZON`` x the typical spacing of the stamps (and at
least ``MIN_HORIZON`` s): when the vehicle stalls (a simulator starved of CPU), so does
the clock, instead of streaming setpoints from a future the vehicle has not reached. It
lags the vehicle by the time the latest message waited to be read (the flight loop polls
every millisecond or so) and never runs backwards: a message read late holds the clock
until the estimate passes it again. Until the first stamped message it counts
``speedup`` x wall time from zero; the first stamp sets it, even backwards.
"""
from __future__ import annotations

import time
from typing import Callable, Optional, Tuple


HORIZON = 2.5
MIN_HORIZON = 0.05  # s of vehicle time


class VehicleClock:
    """Estimate of the vehicle's clock (s); see the module doc."""

    def __init__(self, speedup: float = 1.0, wall: Callable[[], float] = time.monotonic) -> None:
        self.speedup = speedup
        self._wall = wall
        self._t0 = wall()
        self._anchor: Optional[Tuple[float, float]] = None  # (vehicle time, wall time of its arrival)
        self._last: Optional[float] = None
        self._spacing = MIN_HORIZON / HORIZON  # running mean of the stamps' spacing, s

    def observe(self, vehicle_time: float) -> None:
        """A message stamped ``vehicle_time`` (s of the vehicle's clock) has just arrived."""
        if self._anchor is None:
            self._last = None  # the first stamp sets the clock, even backwards
        else:
            step = vehicle_time - self._anchor[0]
            if 0.0 < step < 10.0:
                self._spacing += 0.05 * (step - self._spacing)
        self._anchor = (vehicle_time, self._wall())

    def now(self) -> float:
        """The vehicle's time now, as well as we can tell (s)."""
        w = self._wall()
        if self._anchor is None:
            estimate = self.speedup * (w - self._t0)
        else:
            stamp, arrival = self._anchor
            estimate = stamp + min(self.speedup * (w - arrival), max(HORIZON * self._spacing, MIN_HORIZON))
        self._last = estimate if self._last is None else max(self._last, estimate)
        return self._last


__all__ = ["VehicleClock", "HORIZON", "MIN_HORIZON"]
