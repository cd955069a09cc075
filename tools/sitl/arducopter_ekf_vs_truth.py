#!/usr/bin/env python3
"""How far ArduCopter's EKF3 is from the SITL's truth over a flown plan, from the SITL's own log.

    python3 tools/sitl/arducopter_ekf_vs_truth.py OUTDIR SITL_RUNDIR/logs/00000001.BIN

OUTDIR is ``aerograsp fly -o OUTDIR`` (flight.csv, flight.json); the log is the dataflash log
the SITL writes while armed (``start.sh -d SITL_RUNDIR``). Both the estimate (XKF1, core 0) and
the truth (SIM2, 400 Hz) carry the autopilot's own microsecond stamps there, so their
difference is free of any MAVLink timing. The flight's plan time is placed on the log's clock
by matching flight.csv's estimate rows (LOCAL_POSITION_NED, stamped with time_boot_ms) to XKF1.

Prints, in W (east, north, up), cm: truth - estimate over the plan stage (its value just
before the plan removed: the two origins differ by a constant), its mean over the grasp
window and the velocity's there (cm/s); and how late flight.csv's truth rows (SIM_STATE, stamped on arrival) are against SIM2.
"""
from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path
from typing import Dict, List

import numpy as np
from pymavlink import DFReader

KEPT = ("XKF1", "SIM2")


def read_log(path: Path) -> Dict[str, List[dict]]:
    """The XKF1 (core 0) and SIM2 records of a dataflash log."""
    log = DFReader.DFReader_binary(str(path))
    out: Dict[str, List[dict]] = {k: [] for k in KEPT}
    while True:
        msg = log.recv_msg()
        if msg is None:
            return out
        kind = msg.get_type()
        if kind in KEPT and (kind != "XKF1" or msg.C == 0):
            out[kind].append(msg.to_dict())


def series(rows: List[dict], north: str, east: str, down: str) -> "tuple[np.ndarray, np.ndarray]":
    """Times (s) and W vectors (east, north, up) of three NED fields."""
    t = np.array([r["TimeUS"] for r in rows], dtype=float) / 1e6
    return t, np.array([[r[east], r[north], -r[down]] for r in rows], dtype=float)


def at(t: np.ndarray, ts: np.ndarray, values: np.ndarray) -> np.ndarray:
    return np.column_stack([np.interp(t, ts, values[:, k]) for k in range(values.shape[1])])


def flight_rows(outdir: Path, source: str) -> np.ndarray:
    """t, x, y, z, vx, vy, vz, stage-is-plan of flight.csv's rows of ``source``."""
    rows = [r for r in csv.DictReader((outdir / "flight.csv").open()) if r["source"] == source]
    return np.array([[float(r[k]) for k in ("t", "x", "y", "z", "vx", "vy", "vz")] + [r["stage"] == "plan"]
                     for r in rows])


def clock_offset(estimate: np.ndarray, tk: np.ndarray, pk: np.ndarray) -> float:
    """Log time of plan time 0: the shift that best lays flight.csv's estimate on XKF1."""
    def mismatch(offset: float) -> float:
        t = estimate[:, 0] + offset
        inside = (t > tk[0]) & (t < tk[-1])
        if inside.sum() < 50:
            return np.inf
        return float(np.sqrt(((at(t[inside], tk, pk) - estimate[inside, 1:4]) ** 2).sum(1).mean()))
    coarse = min(np.arange(tk[0] - estimate[-1, 0], tk[-1] - estimate[0, 0], 0.05), key=mismatch)
    return float(min(np.arange(coarse - 0.1, coarse + 0.1, 0.0005), key=mismatch))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("outdir", type=Path)
    parser.add_argument("log", type=Path)
    args = parser.parse_args()
    log = read_log(args.log)
    tk, pk = series(log["XKF1"], "PN", "PE", "PD")
    _, vk = series(log["XKF1"], "VN", "VE", "VD")
    ts, ps = series(log["SIM2"], "PN", "PE", "PD")
    _, vs = series(log["SIM2"], "VN", "VE", "VD")
    estimate, truth = flight_rows(args.outdir, "estimate"), flight_rows(args.outdir, "truth")
    offset = clock_offset(estimate, tk, pk)
    plan = estimate[estimate[:, 7] == 1]
    t0, t1 = plan[0, 0] + offset, plan[-1, 0] + offset
    d = at(tk, ts, ps) - pk
    d -= d[(tk > t0 - 2.0) & (tk < t0)].mean(0)
    in_plan = (tk >= t0) & (tk <= t1)
    window = json.loads((args.outdir / "flight.json").read_text()).get("grasp_window")
    print(f"plan time 0 = log time {offset:.3f} s")
    print("truth - estimate over the plan (cm, E/N/U): RMS", np.round(np.sqrt((d[in_plan] ** 2).mean(0)) * 100, 1),
          "max |horizontal|", round(float(np.abs(d[in_plan, :2]).max()) * 100, 1),
          "max |vertical|", round(float(np.abs(d[in_plan, 2]).max()) * 100, 1))
    if window:
        in_window = (tk >= window[0] + offset) & (tk <= window[1] + offset)
        print("truth - estimate over the grasp window (cm, E/N/U): mean", np.round(d[in_window].mean(0) * 100, 1))
        dv = (at(tk, ts, vs) - vk)[in_window]
        print("truth - estimate velocity over the grasp window (cm/s, E/N/U): mean", np.round(dv.mean(0) * 100, 1),
              "max |.|", round(float(np.linalg.norm(dv, axis=1).max()) * 100, 1))
    rows = truth[truth[:, 7] == 1]
    if len(rows):
        def lateness(shift: float) -> float:
            return float(np.median(np.linalg.norm(rows[:, 4:7] - at(rows[:, 0] + offset - shift, ts, vs), axis=1)))
        shifts = np.arange(-0.03, 0.0301, 0.0025)
        best = min(shifts, key=lateness)
        print(f"flight.csv truth rows (SIM_STATE) against SIM2: best shift {best * 1000:.1f} ms, median velocity "
              f"difference {lateness(best) * 100:.2f} cm/s ({lateness(0.0) * 100:.2f} cm/s at 0 ms)")


if __name__ == "__main__":
    main()
