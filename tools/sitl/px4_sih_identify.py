#!/usr/bin/env python3
"""Identification flights of PX4's SIH quadrotor: check the `px4_sih_quadx` preset on the SITL.

Reads the simulator's SIH_* parameters over MAVLink (PARAM_REQUEST_READ -> PARAM_VALUE), derives
from them what the preset should say, then flies three short experiments in OFFBOARD and
compares what the vehicle does with what those parameters predict:

1. hover (position hold, 10 s): the collective thrust PX4 commands (ATTITUDE_TARGET.thrust,
   0..1 of the four rotors' full thrust) against m g / (4 SIH_T_MAX) - this checks mass,
   gravity and the rotors' full thrust together, since SIH's thrust is linear in the command;
   the hold's noise (distance of LOCAL_POSITION_NED from the setpoint, speed) and the
   estimator's error against the simulator's truth (HIL_STATE_QUATERNION);
2. full-throttle climb (SET_ATTITUDE_TARGET level, thrust 1 for 0.8 s): dv/dt = A - k v fitted
   to the vertical velocity (LOCAL_POSITION_NED, on the vehicle's clock); A against
   4 SIH_T_MAX / m - g and k against SIH_KDV / m;
3. drag (velocity hold at 3 m/s north, 5 s): the steady tilt against atan(SIH_KDV v / (m g)).

Usage (PX4 SITL running, e.g. `../shared/sitl/px4/start.sh -i 1`: its offboard port is 14540 + i):

    python3 tools/sitl/px4_sih_identify.py --connect udpin:0.0.0.0:14541 [--json out.json]

The vehicle takes off to 3 m above its start and is left in HOLD (AUTO LOITER) at the end.
``--set NAME=VALUE,...`` sets float parameters for the experiments (each write confirmed by its
PARAM_VALUE) and restores them at the end, e.g. to measure the hold noise with the gains that
``aerograsp fly --configure-autopilot`` uses.
Needs pymavlink and numpy only (not the aerograsp package). Every command is sent with a
timeout; exit 1 with one `error:` line when the vehicle does not answer.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from typing import Callable, Dict, List, Optional

import numpy as np
from pymavlink import mavutil

SIH_NAMES = ("SIH_MASS", "SIH_IXX", "SIH_IYY", "SIH_IZZ", "SIH_T_MAX", "SIH_Q_MAX", "SIH_L_ROLL", "SIH_L_PITCH",
             "SIH_KDV", "SIH_KDW", "SIH_T_TAU", "SIH_LOC_LAT0")
MPC_NAMES = ("MPC_TILTMAX_AIR", "MPC_XY_VEL_MAX", "MPC_Z_VEL_MAX_UP", "MPC_Z_VEL_MAX_DN", "MPC_THR_MIN",
             "MPC_THR_MAX", "MPC_THR_HOVER")
HOVER_Z = -3.0          # m NED: 3 m above the local origin
CLIMB_TIME = 0.8        # s of full thrust
DRAG_SPEED = 3.0        # m/s
IGNORE_ACCEL = 0b111000000
IGNORE_POSITION = 0b111
IGNORE_VELOCITY = 0b111000
IGNORE_YAW_RATE = 0b100000000000
IGNORE_BODY_RATES = 0b111


def wgs84_gravity(latitude_deg: float) -> float:
    """Normal gravity on the WGS84 ellipsoid (Somigliana), m/s^2: what SIH applies."""
    s2 = math.sin(math.radians(latitude_deg)) ** 2
    return 9.7803253359 * (1 + 0.00193185265241 * s2) / math.sqrt(1 - 0.00669437999013 * s2)


class Vehicle:
    """A minimal polled MAVLink client: heartbeats, telemetry, parameters, commands."""

    def __init__(self, url: str) -> None:
        self.m = mavutil.mavlink_connection(url, source_system=255, source_component=191)
        self.latest: Dict[str, object] = {}
        self.params: Dict[str, float] = {}
        self.recorders: List[Callable[[object], None]] = []
        self._beat = 0.0
        hb = self.m.wait_heartbeat(timeout=30)
        if hb is None or hb.autopilot != mavutil.mavlink.MAV_AUTOPILOT_PX4:
            raise SystemExit(f"error: no PX4 heartbeat on {url} within 30 s")
        self.ts = self.m.target_system

    def poll(self) -> None:
        now = time.monotonic()
        if now - self._beat > 1.0:
            self.m.mav.heartbeat_send(mavutil.mavlink.MAV_TYPE_ONBOARD_CONTROLLER, mavutil.mavlink.MAV_AUTOPILOT_INVALID,
                                      0, 0, mavutil.mavlink.MAV_STATE_ACTIVE)
            self._beat = now
        while True:
            msg = self.m.recv_match(blocking=False)
            if msg is None:
                return
            kind = msg.get_type()
            self.latest[kind] = msg
            if kind == "PARAM_VALUE":
                self.params[msg.param_id] = float(msg.param_value)
            for record in self.recorders:
                record(msg)

    def command(self, command: int, *params: float) -> None:
        p = list(params) + [0.0] * (7 - len(params))
        self.m.mav.command_long_send(self.ts, 1, command, 0, *p)

    def set_param(self, name: str, value: float) -> None:
        """PARAM_SET (REAL32), confirmed by the PARAM_VALUE echoing ``value``."""
        for _ in range(3):
            self.params.pop(name, None)
            self.m.mav.param_set_send(self.ts, 1, name.encode(), float(value), mavutil.mavlink.MAV_PARAM_TYPE_REAL32)
            deadline = time.monotonic() + 1.0
            while time.monotonic() < deadline:
                self.poll()
                if name in self.params and math.isclose(self.params[name], value, rel_tol=1e-5, abs_tol=1e-6):
                    return
                time.sleep(0.005)
        raise SystemExit(f"error: parameter {name}: writing {value:g} not confirmed")

    def param(self, name: str) -> float:
        """One parameter (float params only: every name this tool reads is a float)."""
        for _ in range(3):
            self.params.pop(name, None)
            self.m.mav.param_request_read_send(self.ts, 1, name.encode(), -1)
            deadline = time.monotonic() + 1.0
            while time.monotonic() < deadline:
                self.poll()
                if name in self.params:
                    return self.params[name]
                time.sleep(0.005)
        raise SystemExit(f"error: parameter {name}: no PARAM_VALUE")


class Offboard:
    """Streams one setpoint function at 50 Hz while waiting."""

    def __init__(self, vehicle: Vehicle) -> None:
        self.v = vehicle
        self.setpoint: Callable[[], None] = lambda: None
        self._next = 0.0

    def run(self, duration: float, until: Optional[Callable[[], bool]] = None) -> None:
        end = time.monotonic() + duration
        while time.monotonic() < end and not (until and until()):
            now = time.monotonic()
            if now >= self._next:
                self.setpoint()
                self._next = now + 0.02
            self.v.poll()
            time.sleep(0.002)

    def position(self, x: float, y: float, z: float) -> None:
        mask = IGNORE_VELOCITY | IGNORE_ACCEL | IGNORE_YAW_RATE
        self.setpoint = lambda: self.v.m.mav.set_position_target_local_ned_send(
            0, self.v.ts, 1, mavutil.mavlink.MAV_FRAME_LOCAL_NED, mask, x, y, z, 0, 0, 0, 0, 0, 0, 0.0, 0)

    def velocity(self, vx: float, vy: float, z: float) -> None:
        # position only in z (hold the height), velocity in x and y
        mask = IGNORE_ACCEL | IGNORE_YAW_RATE | 0b011  # x, y position ignored
        self.setpoint = lambda: self.v.m.mav.set_position_target_local_ned_send(
            0, self.v.ts, 1, mavutil.mavlink.MAV_FRAME_LOCAL_NED, mask, 0, 0, z, vx, vy, 0, 0, 0, 0, 0.0, 0)

    def attitude_level(self, thrust: float) -> None:
        self.setpoint = lambda: self.v.m.mav.set_attitude_target_send(
            0, self.v.ts, 1, IGNORE_BODY_RATES, [1.0, 0.0, 0.0, 0.0], 0, 0, 0, thrust)


def truth_ned(msg: object, lat0: float, lon0: float, alt0: float) -> np.ndarray:
    """HIL_STATE_QUATERNION position in a local NED frame at (lat0, lon0, alt0) (flat earth)."""
    r = 6371000.0
    north = math.radians(msg.lat * 1e-7 - lat0) * r
    east = math.radians(msg.lon * 1e-7 - lon0) * r * math.cos(math.radians(lat0))
    return np.array([north, east, -(msg.alt * 1e-3 - alt0)])


def hover(v: Vehicle, off: Offboard, x0: float, y0: float, seconds: float) -> Dict[str, float]:
    rows: List[tuple] = []
    ref = None

    def record(msg: object) -> None:
        nonlocal ref
        if msg.get_type() != "LOCAL_POSITION_NED":
            return
        truth = v.latest.get("HIL_STATE_QUATERNION")
        target = v.latest.get("ATTITUDE_TARGET")
        if truth is None or target is None:
            return
        if ref is None:  # truth frame anchored so that its mean error is measured, not its origin
            ref = (truth.lat * 1e-7, truth.lon * 1e-7, truth.alt * 1e-3)
        t = truth_ned(truth, *ref)
        rows.append((msg.x, msg.y, msg.z, msg.vx, msg.vy, msg.vz, *t, target.thrust))

    off.position(x0, y0, HOVER_Z)
    v.recorders.append(record)
    off.run(seconds)
    v.recorders.remove(record)
    a = np.array(rows)
    est, vel, tru, thrust = a[:, 0:3], a[:, 3:6], a[:, 6:9], a[:, 9]
    dist = np.linalg.norm(est - [x0, y0, HOVER_Z], axis=1)
    speed = np.linalg.norm(vel, axis=1)
    err = (est - est.mean(0)) - (tru - tru.mean(0))  # estimator error about its mean offset
    return {"samples": len(a), "thrust_mean": float(thrust.mean()), "thrust_std": float(thrust.std()),
            "hold_distance_mean_m": float(dist.mean()), "hold_distance_p95_m": float(np.percentile(dist, 95)),
            "hold_distance_max_m": float(dist.max()), "speed_mean_m_s": float(speed.mean()),
            "speed_p95_m_s": float(np.percentile(speed, 95)),
            "estimator_error_rms_m": float(np.sqrt(np.mean(np.sum(err ** 2, axis=1))))}


def climb(v: Vehicle, off: Offboard) -> Dict[str, float]:
    """Full thrust, level: fits dv/dt = A - k v (A: thrust over mass minus gravity, k: drag over mass)."""
    samples: List[tuple] = []

    def record(msg: object) -> None:
        # the estimate's velocity on the vehicle's own clock: under CPU load the lockstep
        # simulator runs slower than the wall clock, and HIL_STATE_QUATERNION has no time
        target = v.latest.get("ATTITUDE_TARGET")
        servo = v.latest.get("SERVO_OUTPUT_RAW")  # SIH's motor commands u as PWM 1000 + 1000 u
        if msg.get_type() == "LOCAL_POSITION_NED" and target is not None and servo is not None:
            u = [(getattr(servo, f"servo{i}_raw") - 1000.0) / 1000.0 for i in range(1, 5)]
            samples.append((msg.time_boot_ms / 1000.0, -msg.vz, target.thrust, float(np.mean(u))))

    off.attitude_level(1.0)
    v.recorders.append(record)
    off.run(CLIMB_TIME + 0.4)  # PX4 switches to attitude control within a few cycles
    v.recorders.remove(record)
    s = np.array(samples)
    full = np.nonzero(s[:, 2] > 0.99)[0]
    s = s[full[0]:]
    s = s[s[:, 0] >= s[0, 0] + 0.15]  # past the motors' lag (SIH_T_TAU = 0.05 s)
    s = s[np.concatenate(([True], np.diff(s[:, 0]) > 0))]  # a repeated sample carries no new time
    t, up = s[:, 0] - s[0, 0], s[:, 1]
    # integrated form (robust to the estimate's noise): v - v0 = A t - k integral(v dt)
    distance = np.concatenate(([0.0], np.cumsum(0.5 * (up[1:] + up[:-1]) * np.diff(t))))
    (a_fit, k_fit), *_ = np.linalg.lstsq(np.c_[t, -distance], up - up[0], rcond=None)
    return {"thrust_over_mass_minus_g_m_s2": float(a_fit), "drag_over_mass_1_s": float(k_fit),
            "mean_motor_command": float(s[:, 3].mean()),
            "samples": int(len(t)), "speed_range_m_s": [float(up.min()), float(up.max())]}


def drag(v: Vehicle, off: Offboard) -> Dict[str, float]:
    tilts: List[float] = []
    speeds: List[float] = []

    def record(msg: object) -> None:
        if msg.get_type() == "HIL_STATE_QUATERNION":
            w, x, y, z = msg.attitude_quaternion
            tilts.append(math.acos(max(-1.0, min(1.0, 1 - 2 * (x * x + y * y)))))
            speeds.append(math.hypot(msg.vx, msg.vy) / 100.0)

    off.velocity(DRAG_SPEED, 0.0, HOVER_Z)
    off.run(2.5)  # reach the speed
    v.recorders.append(record)
    off.run(2.5)
    v.recorders.remove(record)
    return {"speed_m_s": float(np.mean(speeds)), "tilt_rad": float(np.mean(tilts))}


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--connect", default="udpin:0.0.0.0:14540", help="pymavlink URL of PX4's offboard link")
    ap.add_argument("--hover-time", type=float, default=10.0, help="s of position hold measured (default 10)")
    ap.add_argument("--json", help="also write the results to this file")
    ap.add_argument("--set", default="", metavar="NAME=VALUE,...",
                    help="float parameters to set for the experiments (confirmed; restored at the end), e.g. "
                         "the tracking gains fly --configure-autopilot sets: MPC_XY_P=2.0,MPC_XY_VEL_P_ACC=5.0")
    args = ap.parse_args(argv)

    v = Vehicle(args.connect)
    changes = _parse_set(args.set)
    before = {name: v.param(name) for name in changes}
    for name, value in changes.items():
        v.set_param(name, value)
    try:
        return _identify(v, args)
    finally:
        for name, value in before.items():
            v.set_param(name, value)


def _parse_set(text: str) -> Dict[str, float]:
    out: Dict[str, float] = {}
    for item in filter(None, (x.strip() for x in text.split(","))):
        name, sep, value = item.partition("=")
        try:
            out[name.strip()] = float(value)
        except ValueError:
            raise SystemExit(f"error: --set: expected NAME=VALUE, got {item!r}") from None
        if not sep or not math.isfinite(out[name.strip()]):
            raise SystemExit(f"error: --set: expected NAME=VALUE (a finite number), got {item!r}")
    return out


def _identify(v: Vehicle, args: argparse.Namespace) -> int:
    p = {name: v.param(name) for name in SIH_NAMES + MPC_NAMES}
    g = wgs84_gravity(p["SIH_LOC_LAT0"])
    m, t_max, kdv = p["SIH_MASS"], p["SIH_T_MAX"], p["SIH_KDV"]
    predicted = {"gravity": g, "hover_thrust": m * g / (4 * t_max), "climb_m_s2": 4 * t_max / m - g,
                 "drag_tilt_rad": math.atan(kdv * DRAG_SPEED / (m * g))}
    for msg_id in (32, 31, 83, 115, 36):  # LOCAL_POSITION_NED, ATTITUDE_QUATERNION, ATTITUDE_TARGET, HIL_STATE_QUATERNION, SERVO_OUTPUT_RAW
        v.command(mavutil.mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, msg_id, 20000)
    while "LOCAL_POSITION_NED" not in v.latest:
        v.poll()
        time.sleep(0.01)
    lp = v.latest["LOCAL_POSITION_NED"]
    x0, y0 = float(lp.x), float(lp.y)
    off = Offboard(v)
    off.position(x0, y0, HOVER_Z)
    off.run(1.5)  # PX4 accepts OFFBOARD only once setpoints stream
    v.command(mavutil.mavlink.MAV_CMD_DO_SET_MODE, 1, 6, 0)  # custom main mode 6: OFFBOARD
    v.command(mavutil.mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1)
    print("offboard, armed; climbing to 3 m", file=sys.stderr)
    off.run(12.0)
    results = {"parameters": p, "predicted": predicted}
    results["hover"] = hover(v, off, x0, y0, args.hover_time)
    results["climb"] = climb(v, off)
    off.position(x0, y0, HOVER_Z)
    off.run(8.0)
    results["drag"] = drag(v, off)
    off.position(x0, y0, HOVER_Z)
    off.run(6.0)
    v.command(mavutil.mavlink.MAV_CMD_DO_SET_MODE, 1, 4, 3)  # AUTO LOITER (HOLD)
    off.run(0.5)
    results["uptime_load"] = open("/proc/loadavg").read().split()[:3]
    h, c, d = results["hover"], results["climb"], results["drag"]
    print(f"hover thrust {h['thrust_mean']:.4f} (predicted m g / (4 T_max) = {predicted['hover_thrust']:.4f}); "
          f"hold: distance mean {h['hold_distance_mean_m']:.3f} m, p95 {h['hold_distance_p95_m']:.3f} m, max "
          f"{h['hold_distance_max_m']:.3f} m; speed mean {h['speed_mean_m_s']:.3f} m/s, p95 {h['speed_p95_m_s']:.3f}; "
          f"estimator error about its mean {h['estimator_error_rms_m']:.3f} m RMS")
    print(f"full-throttle climb, dv/dt = A - k v fitted over {c['speed_range_m_s'][0]:.1f}-{c['speed_range_m_s'][1]:.1f} m/s: "
          f"A = {c['thrust_over_mass_minus_g_m_s2']:.2f} m/s^2 (predicted 4 T_max / m - g = {predicted['climb_m_s2']:.2f}; "
          f"with the motors' mean command u = {c['mean_motor_command']:.3f} (attitude control takes the rest): "
          f"{4 * t_max * c['mean_motor_command'] / m - g:.2f}), "
          f"k = {c['drag_over_mass_1_s']:.2f} 1/s (predicted K_dv / m = {kdv / m:.2f})")
    print(f"drag: tilt {math.degrees(d['tilt_rad']):.2f} deg at {d['speed_m_s']:.2f} m/s "
          f"(predicted atan(K_dv v / (m g)) = {math.degrees(math.atan(kdv * d['speed_m_s'] / (m * g))):.2f} deg)")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(results, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
