"""The stream clock of ``aerograsp fly``: the vehicle's own clock, as seen through its telemetry.

Setpoints are paced, stamped (``time_boot_ms``) and compared with the vehicle's position on
one clock. Using the vehicle's (the ``time_boot_ms`` of its LOCAL_POSITION_NED, ATTITUDE,
...) rather than ours makes the plan run at the vehicle's pace: a simulator running
``speedup`` times faster than real time, or one that falls behind under load, is streamed
to at the rate its own time advances, and a measured position is compared with the plan at
the very time it was measured.

The estimate is ``speedup`` x the wall clock plus an offset: a message stamped ``s`` that
arrives at wall time ``w`` shows that the offset is at least ``s - speedup w`` (it was sent
before it was read), so the offset is the largest such bound seen, let down by ``DRIFT`` x
the wall time since (a simulator that runs slower than its speed-up lowers the bounds that
follow). A message read late - our process starved of CPU, a burst of telemetry waiting in
the socket - therefore no longer makes the clock lag by its wait. The estimate never
passes the latest stamp by more than ``HORIZON`` x the typical spacing of the stamps (and
at least ``MIN_HORIZON`` s): when the vehicle stalls (a simulator starved of CPU), so does
the clock, instead of streaming setpoints from a future the vehicle has not reached. It
never runs backwards. Until the first stamped message it counts ``speedup`` x wall time
from zero; the first stamp sets it, even backwards.
"""
from __future__ import annotations

import time
from typing import Callable, Optional, Tuple


HORIZON = 2.5
MIN_HORIZON = 0.05  # s of vehicle time
DRIFT = 0.1  # s of offset given up per s of wall time: the vehicle may run 10 % slower than speedup


class VehicleClock:
    """Estimate of the vehicle's clock (s); see the module doc."""

    def __init__(self, speedup: float = 1.0, wall: Callable[[], float] = time.monotonic) -> None:
        self.speedup = speedup
        self._wall = wall
        self._t0 = wall()
        self._anchor: Optional[Tuple[float, float]] = None  # (vehicle time, wall time of its arrival)
        self._offset: Optional[Tuple[float, float]] = None  # (offset bound, wall time it was set)
        self._last: Optional[float] = None
        self._spacing = MIN_HORIZON / HORIZON  # running mean of the stamps' spacing, s

    def observe(self, vehicle_time: float) -> None:
        """A message stamped ``vehicle_time`` (s of the vehicle's clock) has just arrived."""
        arrival = self._wall()
        if self._anchor is None:
            self._last = None  # the first stamp sets the clock, even backwards
        else:
            step = vehicle_time - self._anchor[0]
            if 0.0 < step < 10.0:
                self._spacing += 0.05 * (step - self._spacing)
            elif abs(step) >= 10.0:  # a reboot or a jump: start over
                self._offset = None
        bound = vehicle_time - self.speedup * arrival
        if self._offset is None or bound >= self._decayed_offset(arrival):
            self._offset = (bound, arrival)
        if self._anchor is None or self._offset is None or vehicle_time >= self._anchor[0]:
            self._anchor = (vehicle_time, arrival)  # the newest stamp (streams interleave out of order)

    def _decayed_offset(self, wall: float) -> float:
        offset, since = self._offset
        return offset - DRIFT * max(0.0, wall - since)

    def now(self) -> float:
        """The vehicle's time now, as well as we can tell (s)."""
        w = self._wall()
        if self._anchor is None:
            estimate = self.speedup * (w - self._t0)
        else:
            stamp, _ = self._anchor
            ahead = self.speedup * w + self._decayed_offset(w)
            estimate = min(max(ahead, stamp), stamp + max(HORIZON * self._spacing, MIN_HORIZON))
        self._last = estimate if self._last is None else max(self._last, estimate)
        return self._last


__all__ = ["VehicleClock", "HORIZON", "MIN_HORIZON", "DRIFT"]
