#!/usr/bin/env python3
"""Where a PX4 flight's gripper error over the closure comes from: the centre, or the attitude.

    python3 tools/sitl/px4_closure_parts.py PLAN_DIR FLIGHT_DIR PX4_RUN_DIR [FLIGHT_DIR PX4_RUN_DIR ...]

For each flight (``aerograsp fly -o FLIGHT_DIR`` on a PX4 started with ``start.sh -d
PX4_RUN_DIR``) it reads PX4's own log (the newest ``.ulg`` under PX4_RUN_DIR/log, with
``pyulog`` from PyPI), finds the log's time of the plan's start by matching the log's
``vehicle_local_position`` to flight.csv's estimate, and over the closure window (plan.json)
splits the gripper's error ``O_G - O_T`` (O_G = p + R r_G, from PX4's estimate) into

* the centre's error ``p - p_plan`` (W: x, y, z), and
* the attitude's part ``(R - R_plan) r_G`` and the angle between the thrust axes ``z_B``,
  ``z_B,plan`` (tilt error), and the yaw error.

``--drag-tilt`` shifts the centre on purpose so that the two parts cancel (drag_tilt.py):
then the centre error includes that shift. Means over the window are printed.
"""
from __future__ import annotations

import csv
import json
import sys
from pathlib import Path
from typing import Dict, List

import numpy as np

W_TO_NED = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
FLU_TO_FRD = np.diag([1.0, -1.0, -1.0])


def quaternion_to_r(q) -> np.ndarray:
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def columns(path: Path) -> Dict[str, np.ndarray]:
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) if r[k] else np.nan for r in rows]) for k in rows[0] if k not in ("phase",)}


def plan_at(plan: Dict[str, np.ndarray], t: float, names: List[str]) -> np.ndarray:
    return np.array([np.interp(t, plan["t"], plan[n]) for n in names])


def log_offset(flight: Path, log_t: np.ndarray, log_p_w: np.ndarray) -> float:
    """Log time minus flight.csv time, from the estimate's positions (coarse, then fine)."""
    with open(flight / "flight.csv") as f:
        rows = [r for r in csv.DictReader(f) if r["stage"] == "plan" and r["source"] == "estimate"]
    t = np.array([float(r["t"]) for r in rows])[::7]
    p = np.array([[float(r[k]) for k in "xyz"] for r in rows])[::7]

    def cost(off: float) -> float:
        q = np.column_stack([np.interp(t + off, log_t, log_p_w[:, k]) for k in range(3)])
        return float(np.mean(np.linalg.norm(q - p, axis=1)))
    coarse = min(np.arange(0.0, log_t[-1] - t[-1], 0.1), key=cost)
    return float(min(np.arange(coarse - 0.1, coarse + 0.1, 0.002), key=cost))


def analyse(plan_dir: Path, flight: Path, run_dir: Path) -> str:
    from pyulog import ULog  # only this tool needs it

    plan = columns(plan_dir / "trajectory.csv")
    window = json.loads((flight / "flight.json").read_text())["grasp_window"]
    ulg = sorted(run_dir.glob("log/*/*.ulg"))[-1]
    log = ULog(str(ulg), ["vehicle_attitude", "vehicle_local_position"])
    att = log.get_dataset("vehicle_attitude").data
    lp = log.get_dataset("vehicle_local_position").data
    t_att, t_lp = att["timestamp_sample"] / 1e6, lp["timestamp_sample"] / 1e6
    p_w = (W_TO_NED @ np.vstack([lp["x"], lp["y"], lp["z"]])).T
    offset = log_offset(flight, t_lp, p_w)
    parts = []
    for tp in np.arange(window[0], window[1] + 1e-9, 0.02):
        tl = tp + offset  # flight.csv's t is plan time
        i = min(np.searchsorted(t_att, tl), len(t_att) - 1)
        r = W_TO_NED @ quaternion_to_r([att[f"q[{k}]"][i] for k in range(4)]) @ FLU_TO_FRD
        p = np.array([np.interp(tl, t_lp, p_w[:, k]) for k in range(3)])
        p_ref = plan_at(plan, tp, ["x", "y", "z"])
        q_ref = plan_at(plan, tp, ["qw", "qx", "qy", "qz"])
        r_ref = quaternion_to_r(q_ref / np.linalg.norm(q_ref))
        r_g = r_ref.T @ (plan_at(plan, tp, ["gripper_x", "gripper_y", "gripper_z"]) - p_ref)
        target = plan_at(plan, tp, ["target_x", "target_y", "target_z"])
        tilt = np.degrees(np.arccos(np.clip(r[:, 2] @ r_ref[:, 2], -1.0, 1.0)))
        yaw = np.degrees(np.arctan2(r[1, 0], r[0, 0]) - np.arctan2(r_ref[1, 0], r_ref[0, 0]))
        parts.append([np.linalg.norm(p + r @ r_g - target), *(p - p_ref), *((r - r_ref) @ r_g), tilt,
                      (yaw + 180.0) % 360.0 - 180.0])
    a = np.array(parts)
    a = a[np.isfinite(a[:, 0])]
    m = a.mean(axis=0)
    return (f"{flight.name}: gripper max {a[:, 0].max():.3f} m | centre {m[1]:+.3f} {m[2]:+.3f} {m[3]:+.3f} m | "
            f"attitude part {m[4]:+.3f} {m[5]:+.3f} {m[6]:+.3f} m | tilt error {m[7]:.1f} deg, yaw error {m[8]:+.1f} deg")


def main(argv: List[str]) -> int:
    if len(argv) < 3 or len(argv) % 2 == 0:
        print(__doc__, file=sys.stderr)
        return 2
    plan_dir = Path(argv[0])
    for flight, run in zip(argv[1::2], argv[2::2]):
        print(analyse(plan_dir, Path(flight), Path(run)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
