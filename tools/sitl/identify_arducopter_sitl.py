#!/usr/bin/env python3
"""Identification flights on an ArduCopter SITL: hover throttle, full-throttle climb, tilt step.

    python3 tools/sitl/identify_arducopter_sitl.py tcp:127.0.0.1:5770

Connects to a freshly started SITL (see docs/flying-ardupilot.md), sets GUID_OPTIONS 8
(SET_ATTITUDE_TARGET thrust is thrust; restored at the end), arms in GUIDED, takes off to
10 m, then:

1. hover: the mean motor PWM over 3 s -> motor command c = (pwm - pwm_at_spin_min) /
   (pwm_at_spin_max - pwm_at_spin_min) -> thrust fraction (1 - e) c + e c^2 (MOT_THST_EXPO e);
2. full throttle, level, for 0.6 s: the specific force from SIM_STATE (body z accelerometer
   of the simulator's truth) at the start, and its decay with climb speed;
3. a 0.35 rad roll step (attitude target) for 0.6 s: the time to 63 % of the step.

Prints the numbers and writes the raw samples to the JSON file given as second argument.
"""
from __future__ import annotations

import json
import math
import sys
import time

from pymavlink import mavutil

M = mavutil.mavlink


def main(url: str, out: "str | None") -> int:
    m = mavutil.mavlink_connection(url, source_system=254)
    m.wait_heartbeat(timeout=30)
    ts, tc = m.target_system, m.target_component
    log, state = [], {}

    def cmd(c, *p):
        m.mav.command_long_send(ts, tc, c, 0, *(list(p) + [0] * (7 - len(p))))

    def pump(dt):
        end = time.time() + dt
        while time.time() < end:
            msg = m.recv_match(blocking=True, timeout=0.05)
            if msg is None:
                continue
            state[msg.get_type()] = msg
            if msg.get_type() in ("LOCAL_POSITION_NED", "ATTITUDE", "SERVO_OUTPUT_RAW", "SIM_STATE"):
                d = msg.to_dict()
                d["wall"] = time.time()
                log.append(d)

    def param(name, value=None):
        for _ in range(5):
            if value is None:
                m.mav.param_request_read_send(ts, tc, name.encode(), -1)
            else:
                m.mav.param_set_send(ts, tc, name.encode(), float(value), M.MAV_PARAM_TYPE_REAL32)
            end = time.time() + 1
            while time.time() < end:
                msg = m.recv_match(type="PARAM_VALUE", blocking=True, timeout=0.2)
                if msg is not None and msg.param_id == name and (value is None or abs(msg.param_value - value) < 1e-4):
                    return msg.param_value
        raise SystemExit(f"parameter {name}: no confirmed PARAM_VALUE")

    def beat():
        m.mav.heartbeat_send(M.MAV_TYPE_ONBOARD_CONTROLLER, M.MAV_AUTOPILOT_INVALID, 0, 0, 0)

    for mid in (32, 30, 36, 108):
        cmd(M.MAV_CMD_SET_MESSAGE_INTERVAL, mid, 1e6 / 50)
    expo, spin_min, spin_max = param("MOT_THST_EXPO"), param("MOT_SPIN_MIN"), param("MOT_SPIN_MAX")
    pwm_min, pwm_max = param("MOT_PWM_MIN"), param("MOT_PWM_MAX")
    guid = param("GUID_OPTIONS")
    param("GUID_OPTIONS", int(guid) | 8)
    try:
        start = time.time()
        while not (state.get("HEARTBEAT") and state["HEARTBEAT"].custom_mode == 4
                   and state["HEARTBEAT"].base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED):
            if time.time() - start > 120:
                raise SystemExit("not in GUIDED and armed within 120 s")
            beat()
            m.set_mode(4)  # GUIDED is refused until the EKF has a position: retried with the arming
            cmd(M.MAV_CMD_COMPONENT_ARM_DISARM, 1)
            pump(2)
        cmd(M.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 10)
        for _ in range(15):
            beat()
            pump(1)
        t_hover = time.time()
        pump(3)
        pwms = [sum(d[f"servo{i}_raw"] for i in range(1, 5)) / 4 for d in log
                if d["mavpackettype"] == "SERVO_OUTPUT_RAW" and d["wall"] > t_hover]
        pwm = sum(pwms) / len(pwms)
        lo, hi = pwm_min + spin_min * (pwm_max - pwm_min), pwm_min + spin_max * (pwm_max - pwm_min)
        c = (pwm - lo) / (hi - lo)
        hover = (1 - expo) * c + expo * c * c
        yaw = state["ATTITUDE"].yaw

        def quat(roll):
            cr, sr, cy, sy = math.cos(roll / 2), math.sin(roll / 2), math.cos(yaw / 2), math.sin(yaw / 2)
            return [cr * cy, sr * cy, sr * sy, cr * sy]

        def hold(roll, thrust, seconds):
            end = time.time() + seconds
            while time.time() < end:
                m.mav.set_attitude_target_send(0, ts, tc, 0b00000111, quat(roll), 0, 0, 0, thrust)
                pump(0.02)
        t_full = time.time()
        hold(0.0, 1.0, 0.6)
        hold(0.0, hover, 2.0)
        t_tilt = time.time()
        hold(0.35, hover / math.cos(0.35), 0.6)
        hold(0.0, hover, 1.0)
        cmd(M.MAV_CMD_NAV_LAND)
        pump(1)
    finally:
        param("GUID_OPTIONS", guid)
    sim = [d for d in log if d["mavpackettype"] == "SIM_STATE" and t_full < d["wall"] < t_full + 0.6]
    rolls = [d for d in log if d["mavpackettype"] == "ATTITUDE" and d["wall"] > t_tilt]
    t63 = next((d["wall"] - t_tilt for d in rolls if d["roll"] >= 0.63 * 0.35), math.nan)
    print(f"hover: motor PWM {pwm:.1f} -> command {c:.4f} -> thrust fraction {hover:.4f} "
          f"(full thrust = m g / {hover:.4f})")
    peak = max(sim, key=lambda d: -d["zacc"])  # the first sample after the step (the motors slew in < 20 ms)
    print(f"full throttle: specific force {-peak['zacc']:.2f} m/s^2 at {-peak['vd']:.2f} m/s climb, "
          f"{-sim[-1]['zacc']:.2f} m/s^2 at {-sim[-1]['vd']:.2f} m/s climb")
    print(f"tilt step 0.35 rad: 63 % after {t63:.3f} s (wall clock, 50 Hz samples)")
    if out:
        with open(out, "w") as f:
            json.dump({"log": log, "hover_pwm": pwm, "hover_thrust_fraction": hover}, f)
    return 0


if __name__ == "__main__":
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("url", help="the SITL's MAVLink address, e.g. tcp:127.0.0.1:5770")
    parser.add_argument("out", nargs="?", default=None, help="a JSON file for the raw samples")
    args = parser.parse_args()
    sys.exit(main(args.url, args.out))
