#!/usr/bin/env python3
"""SIH's simulated GPS and barometer, and EKF2's estimate, against the simulator's truth, from PX4's own log.

    python3 tools/sitl/px4_sensors_vs_truth.py RUNDIR/log/DATE/TIME.ulg [--flight OUTDIR] [--skip S]

The log is the .ulg PX4 SITL writes in its run directory (``start.sh -d RUNDIR``; from arming
to disarming by default). Everything in it carries PX4's own microsecond stamps: the GPS fixes
(vehicle_gps_position), the barometer (vehicle_air_data), the estimate (vehicle_local_position,
vehicle_global_position) and the simulator's truth (vehicle_*_position_groundtruth), so the
differences are free of any MAVLink timing. Prints:

* the GPS fix minus the truth at its sample time (north, east, down position; velocity): mean,
  standard deviation, the correlation of successive fixes (lag 1, 5, 25 fixes; ~0 for white
  noise) and the trend; the accuracy the receiver reports (eph, epv, sacc);
* the barometer's altitude minus the truth: offset, its dependence on height, the residual's
  standard deviation and correlation, 20 s block means (a drift would show there);
* the noise EKF2 was told for each (estimator_aid_src_*: the observation's standard deviation);
* the estimate minus the truth (north, east, down; the truth mapped with the log's own EKF
  origin) over the airborne part and, with ``--flight OUTDIR`` (``aerograsp fly -o OUTDIR``),
  over that flight's plan and closure window: the plan time is placed on the log's clock by
  matching flight.csv's estimate rows to vehicle_local_position (time shift and the constant
  offset between the W and local origins fitted).

Needs pyulog (``pip install pyulog``) and numpy.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
from pathlib import Path
from typing import Dict

import numpy as np
from pyulog import ULog

#: Earth radius PX4's map projection uses, m (only differences over metres are taken here).
EARTH_RADIUS = 6371000.0


def topics(path: Path) -> Dict[str, dict]:
    """Instance 0 of every logged topic: name -> field -> array."""
    return {d.name: d.data for d in ULog(str(path)).data_list if d.multi_id == 0}


def autocorrelation(x: np.ndarray, lag: int) -> float:
    x = x - x.mean()
    return float(np.dot(x[:-lag], x[lag:]) / np.dot(x, x)) if len(x) > lag else math.nan


def describe(name: str, x: np.ndarray, t: np.ndarray, unit: str) -> str:
    trend = np.polyfit(t, x, 1)[0] * 60.0
    lags = " ".join(f"{autocorrelation(x, k):+.2f}" for k in (1, 5, 25))
    return (f"  {name}: mean {x.mean():+.3f}, std {x.std():.3f} {unit}; successive-fix correlation (lag 1, 5, 25) "
            f"{lags}; trend {trend:+.3f} {unit}/min")


def gps_report(d: Dict[str, dict], t0: float) -> None:
    gps, gt, lt = d["vehicle_gps_position"], d["vehicle_global_position_groundtruth"], d["vehicle_local_position_groundtruth"]
    t = gps["timestamp_sample"] * 1e-6
    keep = t >= t0
    t = t[keep]
    tg = gt["timestamp_sample"] * 1e-6
    lat0 = math.radians(float(gt["lat"][0]))
    north = np.radians(gps["latitude_deg"][keep] - np.interp(t, tg, gt["lat"])) * EARTH_RADIUS
    east = np.radians(gps["longitude_deg"][keep] - np.interp(t, tg, gt["lon"])) * EARTH_RADIUS * math.cos(lat0)
    down = -(gps["altitude_msl_m"][keep] - np.interp(t, tg, gt["alt"]))
    print(f"GPS: {keep.sum()} fixes over {t[-1] - t[0]:.0f} s ({keep.sum() / (t[-1] - t[0]):.2f} Hz); fix - truth:")
    for name, x in (("north", north), ("east", east), ("down", down)):
        print(describe(name, x, t, "m"))
    tl = lt["timestamp_sample"] * 1e-6
    for name, field, truth in (("v north", "vel_n_m_s", "vx"), ("v east", "vel_e_m_s", "vy"), ("v down", "vel_d_m_s", "vz")):
        print(describe(name, gps[field][keep] - np.interp(t, tl, lt[truth]), t, "m/s"))
    print(f"  reported: eph {np.median(gps['eph'][keep]):.2f} m, epv {np.median(gps['epv'][keep]):.2f} m, "
          f"sacc {np.median(gps['s_variance_m_s'][keep]):.2f} m/s")


def baro_report(d: Dict[str, dict], t0: float) -> None:
    air, gt = d["vehicle_air_data"], d["vehicle_global_position_groundtruth"]
    t = air["timestamp_sample"] * 1e-6
    keep = t >= t0
    t = t[keep]
    truth = np.interp(t, gt["timestamp_sample"] * 1e-6, gt["alt"])
    error = air["baro_alt_meter"][keep] - truth
    height = truth - truth.min()
    fit = np.polyfit(height, error, 1) if np.ptp(height) > 0.5 else np.array([0.0, error.mean()])
    residual = error - np.polyval(fit, height)
    blocks = [error[(t >= s) & (t < s + 20)].mean() for s in np.arange(t[0], t[-1] - 19.9, 20)]
    print(f"barometer: {keep.sum()} samples logged; altitude - truth: offset {fit[1]:+.3f} m + {fit[0]:+.4f} m per m "
          f"of height; residual std {residual.std():.3f} m, correlation (lag 1, 10 samples) "
          f"{autocorrelation(residual, 1):+.2f} {autocorrelation(residual, 10):+.2f}")
    print("  20 s block means: " + (" ".join(f"{b:+.3f}" for b in blocks) or "(shorter than 20 s)"))


def told_report(d: Dict[str, dict], t0: float) -> None:
    print("EKF2 told (observation std, median; fused fraction):")
    for name in ("estimator_aid_src_gnss_pos", "estimator_aid_src_gnss_vel", "estimator_aid_src_gnss_hgt",
                 "estimator_aid_src_baro_hgt"):
        src = d.get(name)
        if src is None:
            continue
        keep = src["timestamp"] * 1e-6 >= t0
        stds = " ".join(f"{math.sqrt(np.median(src[k][keep])):.3f}" for k in sorted(src)
                        if k.startswith("observation_variance"))
        print(f"  {name[len('estimator_aid_src_'):]}: {stds}; fused {np.mean(src['fused'][keep]):.2f}")


def truth_ned(d: Dict[str, dict], t: np.ndarray) -> np.ndarray:
    """The truth at times ``t`` (s, PX4's clock) in the EKF's local NED frame (its origin)."""
    lp, gt = d["vehicle_local_position"], d["vehicle_global_position_groundtruth"]
    lat0, lon0, alt0 = (float(np.nanmax(lp[k])) for k in ("ref_lat", "ref_lon", "ref_alt"))
    tg = gt["timestamp_sample"] * 1e-6
    north = np.radians(np.interp(t, tg, gt["lat"]) - lat0) * EARTH_RADIUS
    east = np.radians(np.interp(t, tg, gt["lon"]) - lon0) * EARTH_RADIUS * math.cos(math.radians(lat0))
    return np.column_stack([north, east, -(np.interp(t, tg, gt["alt"]) - alt0)])


def error_line(label: str, error: np.ndarray) -> str:
    return (f"  {label}: mean N {error[:, 0].mean():+.3f}, E {error[:, 1].mean():+.3f}, D {error[:, 2].mean():+.3f} m; "
            f"std {error[:, 0].std():.3f}, {error[:, 1].std():.3f}, {error[:, 2].std():.3f} m; "
            f"3-D RMS {math.sqrt(np.mean(np.sum(error ** 2, axis=1))):.3f} m")


def estimate_report(d: Dict[str, dict], flight: "Path | None") -> None:
    lp = d["vehicle_local_position"]
    t = lp["timestamp_sample"] * 1e-6
    est = np.column_stack([lp["x"], lp["y"], lp["z"]])
    error = est - truth_ned(d, t)
    airborne = lp["z"] < lp["z"][0] - 1.0
    print("estimate - truth (EKF2's local position against the simulator's, on PX4's clock):")
    if airborne.any():
        print(error_line("airborne", error[airborne]))
    if flight is None:
        return
    doc = json.loads((flight / "flight.json").read_text())
    with open(flight / "flight.csv", newline="") as fh:
        rows = [r for r in csv.DictReader(fh) if r["source"] == "estimate" and r["stage"] == "plan"]
    plan_t = np.array([float(r["t"]) for r in rows])
    # W (east, north, up) -> NED; the W origin's offset is fitted as a constant below
    flown = np.array([[float(r["y"]), float(r["x"]), -float(r["z"])] for r in rows])
    tl = lp["timestamp"] * 1e-6  # LOCAL_POSITION_NED is sent from vehicle_local_position as published
    best = (math.inf, 0.0)
    for shift in np.arange(tl[0] - plan_t[0], tl[-1] - plan_t[-1], 0.005):
        logged = np.column_stack([np.interp(plan_t + shift, tl, est[:, k]) for k in range(3)])
        cost = float(np.sum(np.var(logged - flown, axis=0)))
        best = min(best, (cost, shift))
    shift = best[1]
    print(f"  flight.csv placed on the log's clock: plan t = 0 at {plan_t[0] + shift:.2f} s of the log "
          f"(residual {math.sqrt(best[0]):.4f} m RMS)")
    in_plan = (tl >= plan_t[0] + shift) & (tl <= plan_t[-1] + shift)
    w0, w1 = doc["grasp_window"]
    closure = (tl >= w0 + shift) & (tl <= w1 + shift)
    print(error_line("plan", error[in_plan]))
    print(error_line("closure window", error[closure]))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("ulog", type=Path, help="PX4's .ulg log of the flight")
    parser.add_argument("--flight", type=Path, metavar="OUTDIR", help="the `aerograsp fly -o` directory of that flight")
    parser.add_argument("--skip", type=float, default=0.0, metavar="S", help="leave out the log's first S s")
    args = parser.parse_args()
    if not args.ulog.is_file():
        parser.exit(2, f"error: no such log {args.ulog}\n")
    if args.flight is not None and not (args.flight / "flight.json").is_file():
        parser.exit(2, f"error: no flight.json in {args.flight}\n")
    d = topics(args.ulog)
    t0 = float(d["vehicle_gps_position"]["timestamp_sample"][0]) * 1e-6 + args.skip
    gps_report(d, t0)
    baro_report(d, t0)
    told_report(d, t0)
    estimate_report(d, args.flight)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
