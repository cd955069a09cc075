"""The stream clock (aerograsp.mavlink.flight.clock) on a scripted wall clock: messages read
late, a stalled vehicle, a vehicle slower than its speed-up, never backwards."""
from __future__ import annotations

import pytest

from aerograsp.mavlink.flight.clock import DRIFT, HORIZON, VehicleClock


class Wall:
    def __init__(self) -> None:
        self.t = 100.0

    def __call__(self) -> float:
        return self.t


def streaming(clock: VehicleClock, wall: Wall, start: float, seconds: float, rate: float = 50.0,
              speed: float = 1.0) -> float:
    """Deliver stamps at ``rate`` Hz, read on time, for ``seconds`` of wall time; the last stamp."""
    stamp = start
    for _ in range(int(seconds * rate)):
        wall.t += 1.0 / rate
        stamp += speed / rate
        clock.observe(stamp)
    return stamp


def test_a_burst_read_late_does_not_make_the_clock_lag():
    wall = Wall()
    clock = VehicleClock(wall=wall)
    last = streaming(clock, wall, 5.0, 2.0)
    # our process stalls 30 ms: the vehicle sent one message 20 ms ago and one 10 ms ago
    wall.t += 0.030
    clock.observe(last + 0.010)
    clock.observe(last + 0.020)
    # the vehicle's time (less the drift allowance over the 30 ms), not the newest stamp's 20 ms
    assert clock.now() == pytest.approx(last + 0.030 - DRIFT * 0.030, abs=1e-9)


def test_a_stalled_vehicle_stops_the_clock_within_the_horizon():
    wall = Wall()
    clock = VehicleClock(wall=wall)
    last = streaming(clock, wall, 0.0, 2.0)
    wall.t += 5.0  # nothing arrives
    assert last < clock.now() <= last + HORIZON * 0.02 + 1e-9


def test_a_slower_vehicle_is_followed_and_the_clock_never_runs_backwards():
    wall = Wall()
    clock = VehicleClock(wall=wall)
    streaming(clock, wall, 0.0, 1.0)
    seen = clock.now()
    last = streaming(clock, wall, clock.now(), 5.0, speed=1.0 - DRIFT / 2)  # 5 % slow
    assert clock.now() >= seen
    assert abs(clock.now() - last) <= 0.05  # within a 50 Hz spacing or two of the vehicle
    wall.t += 0.001
    before = clock.now()
    clock.observe(last - 1.0)  # an old stamp read now
    assert clock.now() >= before
