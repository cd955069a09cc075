"""The simulated copter behind ``aerograsp sitl``: modes, arming, takeoff and setpoint
following in the ArduCopter manner, on top of the core's QuadrotorSimulator and
GeometricController. No MAVLink here (see :mod:`.sitl`); everything is in W.

This is a *test vehicle*, not a flight stack. What it does:

* starts landed and disarmed in STABILIZE at W's origin, heading north (W yaw pi/2);
  while landed nothing moves;
* modes (ArduCopter numbers): STABILIZE 0, ALT_HOLD 2, GUIDED 4, LOITER 5, LAND 9,
  BRAKE 17, and for the PX4 flavour POSCTL and OFFBOARD. In GUIDED and OFFBOARD it
  follows the last position target; in the others but LAND it holds the position where
  the mode was entered (there is no pilot); LAND descends at 0.5 m/s and disarms on
  touchdown;
* PX4 flavour: OFFBOARD is only granted while targets are arriving (the last one less
  than ``OFFBOARD_LOSS`` s ago, the stream older than ``OFFBOARD_PROOF`` s); armed on the
  ground in OFFBOARD it lifts off towards a target more than 0.1 m up; in OFFBOARD, no
  target for ``OFFBOARD_LOSS`` s switches it to LOITER (PX4's HOLD);
* arms only on the ground, disarms only on the ground unless forced (param2 21196; a
  forced disarm in flight puts it on the ground at once - the fall is not simulated);
* takes off (GUIDED, armed, landed) on a vertical minimum-jerk climb at <= 1.5 m/s, and
  ignores position targets while landed (take off first, as ArduCopter);
* a position target holds from the sender's time stamp (``time_boot_ms``) when that is
  within ``STAMP_TRUST`` s of simulation time (a sender that stamps with the vehicle's
  clock, as ``aerograsp fly`` does: transport jitter then does not shift the target; one
  stamped a little ahead waits for its time), else from its arrival; from there it is extrapolated with its velocity and acceleration (for up to
  ``EXTRAPOLATION_LIMIT`` s). Targets older than the last one are dropped (a stamp that
  jumps back by more than ``STREAM_RESTART`` s starts a new stream). After
  ``TARGET_TIMEOUT`` s without a new one the vehicle holds the last position (velocity
  and acceleration feed-forward dropped). The jerk is estimated from two consecutive
  targets ``JERK_MIN_SPACING`` to ``JERK_WINDOW`` s apart (the end slope of the cubic
  Hermite through their velocities and accelerations): it extrapolates the target and
  feeds the controller's body-rate feed-forward, without which a minimum-time plan is not
  tracked. Likewise the yaw rate of targets that carry a yaw but no yaw rate (a difference
  quotient of their yaws);
* the ground is z = 0: touching it while flying ends the flight (landed, motors stopped);
* steps in what it is told are softened before the controller sees them: the position
  error it acts on is capped at ``LEASH`` m (the reference is pulled towards the vehicle),
  and the yaw reference turns at most ``YAW_SLEW`` rad/s faster than the commanded yaw rate.
  A smooth stream (``aerograsp fly``'s) is not changed by either.

Physics: QuadrotorSimulator stepped at ``physics_rate`` Hz (default 500), the controller
evaluated at every step with the reference as a flat state (jerk as estimated above, snap zero).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from ... import _core
from ..flight.approach import ApproachPath

#: ArduCopter's mode numbers (HEARTBEAT custom_mode) of the modes this vehicle has.
MODES = {"STABILIZE": 0, "ALT_HOLD": 2, "GUIDED": 4, "LOITER": 5, "LAND": 9, "BRAKE": 17}
MODE_NAMES = {number: name for name, number in MODES.items()}
KNOWN_MODES = tuple(MODES) + ("POSCTL", "OFFBOARD")
FOLLOW_MODES = ("GUIDED", "OFFBOARD")
OFFBOARD_PROOF = 1.0  # s
OFFBOARD_LOSS = 1.0  # s
FORCE_DISARM = 21196  # MAV_CMD_COMPONENT_ARM_DISARM param2 that forces a disarm in flight
TARGET_TIMEOUT = 1.0  # s
EXTRAPOLATION_LIMIT = 0.25  # s
STREAM_RESTART = 1.0  # s
JERK_WINDOW = 0.1  # s
JERK_MIN_SPACING = 0.005  # s
STAMP_TRUST = 0.2  # s
TAKEOFF_SPEED = 1.5  # m/s
LAND_SPEED = 0.5  # m/s
START_YAW = math.pi / 2  # heading north
LEASH = 1.0  # m
YAW_SLEW = 1.5  # rad/s


@dataclass
class Target:
    """A position target in W; ``None`` fields were flagged ignored."""

    position: Optional[np.ndarray]
    velocity: Optional[np.ndarray]
    acceleration: Optional[np.ndarray]
    yaw: Optional[float]
    yaw_rate: Optional[float]


@dataclass
class Reference:
    """What the controller tracks (W, SI)."""

    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    yaw: float
    yaw_rate: float = 0.0
    jerk: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def flat_state(self) -> "_core.FlatState":
        return _core.FlatState(position=self.position, velocity=self.velocity, acceleration=self.acceleration,
                               jerk=self.jerk, yaw=self.yaw, yaw_rate=self.yaw_rate)


def yaw_of(attitude: np.ndarray) -> float:
    """Z-Y-X yaw of ``R`` (CONVENTIONS.md)."""
    return math.atan2(attitude[1, 0], attitude[0, 0])


def rotation_z(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class SimulatedCopter:
    """See the module doc. Times are simulation seconds since boot."""

    def __init__(self, vehicle: "_core.VehicleParams", physics_rate: float = 500.0,
                 options: "Optional[_core.SimulatorOptions]" = None) -> None:
        self.vehicle = vehicle
        self.dt = 1.0 / physics_rate
        self.options = options if options is not None else _core.SimulatorOptions()
        self.controller = _core.GeometricController(vehicle, _gains_for(vehicle))
        self.time = 0.0
        self.mode = "STABILIZE"
        self.armed = False
        self._sim: "Optional[_core.QuadrotorSimulator]" = None  # None while landed
        self._ground = _core.RigidBodyState(position=np.zeros(3), velocity=np.zeros(3),
                                            attitude=rotation_z(START_YAW), omega=np.zeros(3))
        self._hold: Optional[Reference] = None
        self._takeoff: Optional["tuple[float, ApproachPath]"] = None
        self._target: Optional[Target] = None
        self._target_time = -math.inf
        self._arrivals = (-math.inf, -math.inf)  # (first, last) arrival of the current target stream
        self._last_stamp = -math.inf
        self._jerk = np.zeros(3)
        self._yaw_rate = 0.0  # given, or estimated from consecutive yaw targets
        self._pending: "list[tuple[float, Target]]" = []  # targets stamped ahead, in stamp order
        self._yaw_ref: Optional[float] = None  # the slewed yaw reference
        self.events: "list[str]" = []  # messages for the endpoint to report (STATUSTEXT)

    # --- state ------------------------------------------------------------------------

    @property
    def landed(self) -> bool:
        return self._sim is None

    def state(self) -> "_core.RigidBodyState":
        """The current rigid-body state (W, body rates in B)."""
        return self._ground if self._sim is None else self._sim.state()

    # --- commands (return True when accepted) --------------------------------------------

    def offboard_ready(self) -> bool:
        """PX4's proof of life: targets arriving now, for long enough."""
        first, last = self._arrivals
        return self.time - last < OFFBOARD_LOSS and last - first >= OFFBOARD_PROOF

    def set_mode(self, name: str) -> bool:
        if name not in KNOWN_MODES or (name == "OFFBOARD" and not self.offboard_ready()):
            return False
        if name == "GUIDED" and self.mode != "GUIDED":
            self._target = None  # a fresh GUIDED holds where it is until told otherwise
        self._pending.clear()
        self.mode = name
        self._hold = self._hold_here() if not self.landed else None
        if name != "GUIDED":
            self._takeoff = None
        return True

    def arm(self, arm: bool, force: bool = False) -> bool:
        if arm:
            if not self.landed:
                return self.armed
            self.armed = True
            return True
        if not self.landed and not force:
            return False
        self.armed = False
        self._land_now()
        return True

    def takeoff(self, altitude: float) -> bool:
        if not (self.armed and self.landed and self.mode == "GUIDED" and math.isfinite(altitude) and altitude > 0.2):
            return False
        p0 = np.array(self._ground.position, dtype=float)
        yaw = yaw_of(np.asarray(self._ground.attitude))
        path = ApproachPath([(p0, yaw), (p0 + np.array([0.0, 0.0, altitude - p0[2]]), yaw)], TAKEOFF_SPEED)
        self._start_flying()
        self._takeoff = (self.time, path)
        self.events.append(f"takeoff to {altitude:.1f} m")
        return True

    def set_target(self, target: Target, stamp: Optional[float] = None) -> bool:
        """A position target, followed in GUIDED (flying only, like ArduCopter) and OFFBOARD;
        ``stamp``: the sender's time of it (s), None to take it as of now."""
        first, last = self._arrivals
        self._arrivals = (first if self.time - last < OFFBOARD_LOSS else self.time, self.time)
        if self.mode == "OFFBOARD" and self.landed and self.armed:
            self._lift_off(target)
        if self.mode not in FOLLOW_MODES or self.landed:
            return False
        when = self.time
        if stamp is not None:
            if stamp <= self._last_stamp and stamp >= self._last_stamp - STREAM_RESTART:
                return True  # late and superseded: keep the newer one
            self._last_stamp = stamp
            if abs(stamp - self.time) <= STAMP_TRUST:
                when = stamp
        if when > self.time:
            self._pending.append((when, target))  # applied by _step when its time comes
        else:
            self._apply_target(target, when)
        return True

    def _lift_off(self, target: Target) -> None:
        """Leave the ground (OFFBOARD) when a target is clearly above it."""
        if target.position is not None and target.position[2] > self._ground.position[2] + 0.1:
            self._start_flying()
            self.events.append("lift-off")

    def _start_flying(self) -> None:
        self._sim = _core.QuadrotorSimulator(self.vehicle, self.options, self._ground,
                                             np.full(4, self.vehicle.hover_rotor_speed()), self.time)

    def _apply_target(self, target: Target, when: float) -> None:
        self._jerk = self._jerk_estimate(target, when)
        self._yaw_rate = self._yaw_rate_estimate(target, when)
        self._target, self._target_time = target, when
        self._takeoff = None  # a new target ends the takeoff

    def _yaw_rate_estimate(self, target: Target, when: float) -> float:
        """The yaw rate of a yaw-only target: the difference quotient of the last two yaws."""
        previous, dt = self._target, when - self._target_time
        if target.yaw_rate is not None or target.yaw is None or previous is None or previous.yaw is None:
            return 0.0 if target.yaw_rate is None else target.yaw_rate
        if not JERK_MIN_SPACING <= dt <= JERK_WINDOW:
            return self._yaw_rate if dt < JERK_MIN_SPACING else 0.0
        return math.remainder(target.yaw - previous.yaw, 2.0 * math.pi) / dt

    def _jerk_estimate(self, target: Target, when: float) -> np.ndarray:
        previous, dt = self._target, when - self._target_time
        if previous is None or previous.acceleration is None or target.acceleration is None or dt > JERK_WINDOW:
            return np.zeros(3)
        if dt < JERK_MIN_SPACING:  # too close for a difference quotient of ms stamps: keep the last one
            return self._jerk
        if previous.velocity is None or target.velocity is None:
            return (target.acceleration - previous.acceleration) / dt  # the jerk half a step ago
        # The second derivative at the newer end of the cubic Hermite matching (v, a) at both
        # ends: the jerk *now*, to O(dt^2), where the plain difference quotient lags dt / 2.
        v0, a0, v1, a1 = previous.velocity, previous.acceleration, target.velocity, target.acceleration
        return (6.0 * (v0 - v1) + dt * (2.0 * a0 + 4.0 * a1)) / (dt * dt)

    # --- time ---------------------------------------------------------------------------

    def advance(self, until: float, max_steps: int) -> int:
        """Step the physics up to time ``until`` (at most ``max_steps`` steps); returns steps."""
        steps = 0
        while self.time + self.dt <= until + 1e-12 and steps < max_steps:
            self._step()
            steps += 1
        if self.landed and self.time < until:  # nothing moves on the ground: just let time pass
            self.time = until
        return steps

    def _step(self) -> None:
        while self._pending and self._pending[0][0] <= self.time:
            when, target = self._pending.pop(0)
            self._apply_target(target, when)
        if self.mode == "OFFBOARD" and self.time - self._arrivals[1] >= OFFBOARD_LOSS:
            self.set_mode("LOITER")
            self.events.append("offboard lost: LOITER")
        if self._sim is None:
            self.time += self.dt
            return
        reference = self._soften(self.reference())
        out = self.controller.compute(self._sim.state(), reference.flat_state())
        self._sim.step(np.asarray(out.rotor_speeds), self.dt)
        self.time = self._sim.time()
        self._check_ground()

    def reference(self) -> Reference:
        """What the controller tracks now (see the module doc)."""
        if self._takeoff is not None:
            t0, path = self._takeoff
            q = path.at(self.time - t0)
            if self.time - t0 >= path.duration:
                self._takeoff, self._hold = None, Reference(q.position, np.zeros(3), np.zeros(3), q.yaw)
            return Reference(q.position, q.velocity, q.acceleration, q.yaw, q.yaw_rate)
        if self.mode == "LAND":
            return self._landing_reference()
        if self.mode in FOLLOW_MODES and self._target is not None:
            return self._target_reference()
        if self._hold is None:
            self._hold = self._hold_here()
        return self._hold

    def _soften(self, ref: Reference) -> Reference:
        """Cap the position error at LEASH and slew the yaw (see the module doc)."""
        here = np.asarray(self._sim.state().position, dtype=float)
        error = ref.position - here
        distance = float(np.linalg.norm(error))
        position = ref.position if distance <= LEASH else here + error * (LEASH / distance)
        if self._yaw_ref is None:
            self._yaw_ref = yaw_of(np.asarray(self._sim.state().attitude))
        step = (abs(ref.yaw_rate) + YAW_SLEW) * self.dt
        turn = math.remainder(ref.yaw - self._yaw_ref, 2.0 * math.pi)
        self._yaw_ref = math.remainder(self._yaw_ref + max(-step, min(step, turn)), 2.0 * math.pi)
        return Reference(position, ref.velocity, ref.acceleration, self._yaw_ref, ref.yaw_rate, ref.jerk)

    def _target_reference(self) -> Reference:
        tg, age = self._target, self.time - self._target_time
        here = self._hold_here()
        stale = age > TARGET_TIMEOUT
        tau = min(max(age, 0.0), EXTRAPOLATION_LIMIT)
        v = np.zeros(3) if tg.velocity is None or stale else tg.velocity
        a = np.zeros(3) if tg.acceleration is None or stale else tg.acceleration
        j = np.zeros(3) if tg.acceleration is None or stale else self._jerk
        p = here.position if tg.position is None else tg.position + v * tau + a * tau ** 2 / 2 + j * tau ** 3 / 6
        v, a = v + a * tau + j * tau ** 2 / 2, a + j * tau
        rate = 0.0 if stale else self._yaw_rate
        yaw = (here.yaw if tg.yaw is None else tg.yaw) + rate * tau
        return Reference(np.asarray(p, dtype=float), v, a, yaw, rate, j)

    def _landing_reference(self) -> Reference:
        hold = self._hold if self._hold is not None else self._hold_here()
        self._hold = hold
        here = np.asarray(self.state().position, dtype=float)
        z = max(here[2] - LAND_SPEED * 0.5, -0.5)  # a point below, so the descent keeps going
        return Reference(np.array([hold.position[0], hold.position[1], z]), np.array([0.0, 0.0, -LAND_SPEED]),
                         np.zeros(3), hold.yaw)

    def _hold_here(self) -> Reference:
        s = self.state()
        return Reference(np.array(s.position, dtype=float), np.zeros(3), np.zeros(3), yaw_of(np.asarray(s.attitude)))

    def _check_ground(self) -> None:
        p, v = np.asarray(self._sim.state().position), np.asarray(self._sim.state().velocity)
        if p[2] <= 0.0 and v[2] < 0.0 and self._takeoff is None:  # a takeoff starts on the ground: not a touchdown
            speed = float(np.linalg.norm(np.asarray(self._sim.state().velocity)))
            self.events.append("landed" if speed < 1.0 else f"hit the ground at {speed:.1f} m/s")
            self._land_now()
            if self.mode == "LAND":
                self.armed = False

    def _land_now(self) -> None:
        if self._sim is not None:
            s = self._sim.state()
            p = np.array(s.position, dtype=float)
            p[2] = 0.0
            self._ground = _core.RigidBodyState(position=p, velocity=np.zeros(3),
                                                attitude=rotation_z(yaw_of(np.asarray(s.attitude))), omega=np.zeros(3))
        self._sim, self._takeoff, self._hold, self._yaw_ref = None, None, None, None
        self._pending.clear()


def _gains_for(vehicle: "_core.VehicleParams") -> "_core.GeometricControllerGains":
    gains_type = _core.GeometricControllerGains
    for_vehicle = getattr(gains_type, "for_vehicle", None)
    return for_vehicle(vehicle) if for_vehicle is not None else gains_type()


__all__ = ["SimulatedCopter", "Target", "Reference", "MODES", "MODE_NAMES", "KNOWN_MODES", "FORCE_DISARM"]
