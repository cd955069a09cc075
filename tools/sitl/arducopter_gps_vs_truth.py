#!/usr/bin/env python3
"""What the ArduCopter SITL's GPS fixes carry, against the simulator's truth, from the SITL's log.

    python3 tools/sitl/arducopter_gps_vs_truth.py SITL_RUNDIR/logs/00000001.BIN

Each fix (GPS and GPA records, instance 0) is compared, while the vehicle moves faster than
0.5 m/s, with the truth (SIM position, SIM2 velocity; all on the autopilot's microsecond clock)
under two models, against GPA's sample time ``SMS``, the time the GPS driver stamps on the fix
and EKF3 counts the lag it is told (GPS1_DELAY_MS) back from:

* a plain lag: the fix is the truth ``lag`` before ``SMS`` (the best lag is printed);
* the SITL's own model (ArduPilot's ``SIM_GPS.cpp``): the simulator samples the truth at the
  GPS rate (SIM_GPS1_HZ, 5 Hz) and interpolates that 200 ms history by SIM_GPS1_LAG_MS, so a
  100 ms lag is the mean of two samples 200 ms apart: ``(truth(T) + truth(T - 0.2 s)) / 2``
  with T the sampling time, ``SMS + shift`` (the best shift is printed). Against the truth
  100 ms before T that mean is off by ``a (0.1 s)^2 / 2`` in position and ``j (0.1 s)^2 / 2``
  in velocity (acceleration a, jerk j): the fix's position leads along the acceleration.

Prints the RMS position and velocity mismatch of each model at its best lag or shift.
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Dict, List

import numpy as np
from pymavlink import DFReader

EARTH_RADIUS = 6378100.0  # m, ArduPilot's RADIUS_OF_EARTH
GPS_PERIOD = 0.2          # s, SIM_GPS1_HZ 5


def read_log(path: Path) -> Dict[str, List[dict]]:
    """The GPS / GPA (instance 0), SIM and SIM2 records of a dataflash log."""
    log = DFReader.DFReader_binary(str(path))
    out: Dict[str, List[dict]] = {"GPS": [], "GPA": [], "SIM": [], "SIM2": []}
    while True:
        msg = log.recv_msg()
        if msg is None:
            return out
        kind = msg.get_type()
        if kind in out and (kind not in ("GPS", "GPA") or msg.I == 0):
            out[kind].append(msg.to_dict())


def interp(t: np.ndarray, ts: np.ndarray, values: np.ndarray) -> np.ndarray:
    return np.column_stack([np.interp(t, ts, values[:, k]) for k in range(values.shape[1])])


def rms(a: np.ndarray) -> float:
    return float(np.sqrt((a ** 2).sum(axis=1).mean()))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("log", type=Path)
    log = read_log(parser.parse_args().log)
    lat0, lng0 = log["SIM"][0]["Lat"], log["SIM"][0]["Lng"]

    def north_east(lat: np.ndarray, lng: np.ndarray) -> np.ndarray:
        return np.column_stack([np.radians(lat - lat0) * EARTH_RADIUS,
                                np.radians(lng - lng0) * EARTH_RADIUS * math.cos(math.radians(lat0))])

    t_sim = np.array([r["TimeUS"] for r in log["SIM"]]) / 1e6
    p_sim = north_east(np.array([r["Lat"] for r in log["SIM"]]), np.array([r["Lng"] for r in log["SIM"]]))
    t_vel = np.array([r["TimeUS"] for r in log["SIM2"]]) / 1e6
    v_true = np.array([[r["VN"], r["VE"]] for r in log["SIM2"]])
    n = min(len(log["GPS"]), len(log["GPA"]))
    sms = np.array([r["SMS"] for r in log["GPA"][:n]]) / 1e3
    gps = log["GPS"][:n]
    p_fix = north_east(np.array([r["Lat"] for r in gps]), np.array([r["Lng"] for r in gps]))
    course = np.radians([r["GCrs"] for r in gps])
    v_fix = np.column_stack([[r["Spd"] for r in gps] * np.cos(course), [r["Spd"] for r in gps] * np.sin(course)])
    moving = np.linalg.norm(interp(sms, t_vel, v_true), axis=1) > 0.5
    print(f"{n} fixes, {int(moving.sum())} while moving; fix stamps SMS every "
          f"{np.median(np.diff(sms)) * 1000:.0f} ms; logged {np.median([r['TimeUS'] / 1e6 for r in gps] - sms) * 1000:.1f} ms after SMS")

    def plain(lag: float) -> "tuple[float, float]":
        t = sms[moving] - lag
        return rms(p_fix[moving] - interp(t, t_sim, p_sim)), rms(v_fix[moving] - interp(t, t_vel, v_true))

    def sitl_model(shift: float) -> "tuple[float, float]":
        t = sms[moving] + shift
        p = 0.5 * (interp(t, t_sim, p_sim) + interp(t - GPS_PERIOD, t_sim, p_sim))
        v = 0.5 * (interp(t, t_vel, v_true) + interp(t - GPS_PERIOD, t_vel, v_true))
        return rms(p_fix[moving] - p), rms(v_fix[moving] - v)

    for name, model, grid in (("plain lag before SMS", plain, np.arange(0.0, 0.2501, 0.0025)),
                              ("SITL model, T = SMS +", sitl_model, np.arange(-0.1, 0.1001, 0.0025))):
        fits = [(x, *model(x)) for x in grid]
        by_pos = min(fits, key=lambda f: f[1])
        by_vel = min(fits, key=lambda f: f[2])
        print(f"{name}: position fits {by_pos[0] * 1000:.1f} ms (RMS {by_pos[1] * 100:.2f} cm, velocity there "
              f"{by_pos[2] * 100:.2f} cm/s), velocity fits {by_vel[0] * 1000:.1f} ms (RMS {by_vel[2] * 100:.2f} cm/s)")


if __name__ == "__main__":
    main()
