#!/usr/bin/env python3
"""The centre's error against the plan when the closure starts, from flight.csv (no PX4 log needed).

    python3 tools/sitl/closure_start_error.py PLAN_DIR FLIGHT_DIR [FLIGHT_DIR ...]

For each completed flight (``aerograsp fly -o FLIGHT_DIR``): the estimate's sample nearest the
start of the closure window (flight.json's ``grasp_window``) against flight.csv's reference
(the plan with the start correction and the drag-tilt shift; not ``--learn-from``'s or
``--reanchor``'s corrections, which are sent but not recorded), and its velocity against the
plan's (trajectory.csv), W frame; then the mean and standard deviation over the flights. This
is what is left of the transfer's overshoot when the gripper starts to close (docs/flying-px4.md,
sections 11 and 18).
"""
from __future__ import annotations

import csv
import json
import sys
from pathlib import Path
from typing import List

import numpy as np


def plan_velocity(plan_dir: Path, t: float) -> np.ndarray:
    with open(plan_dir / "trajectory.csv") as f:
        rows = list(csv.DictReader(f))
    ts = np.array([float(r["t"]) for r in rows])
    return np.array([np.interp(t, ts, [float(r[k]) for r in rows]) for k in ("vx", "vy", "vz")])


def closure_start(plan_dir: Path, flight: Path):
    """(position error, velocity error) at the closure's start, or None for a flight that did not complete."""
    summary = json.loads((flight / "flight.json").read_text())
    if summary["status"] != "completed" or not summary.get("grasp_window"):
        return None
    t0 = summary["grasp_window"][0]
    with open(flight / "flight.csv") as f:
        rows = [r for r in csv.DictReader(f) if r["stage"] == "plan" and r["source"] == "estimate"]
    r = min(rows, key=lambda r: abs(float(r["t"]) - t0))
    dp = np.array([float(r[k]) - float(r[k + "_ref"]) for k in "xyz"])
    dv = np.array([float(r["v" + k]) for k in "xyz"]) - plan_velocity(plan_dir, float(r["t"]))
    return dp, dv


def main(argv: List[str]) -> int:
    if len(argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    plan_dir, errors = Path(argv[0]), []
    for name in argv[1:]:
        got = closure_start(plan_dir, Path(name))
        if got is None:
            print(f"{name}: not completed, skipped")
            continue
        errors.append(np.concatenate(got))
        print(f"{name}: position {got[0][0]:+.3f} {got[0][1]:+.3f} {got[0][2]:+.3f} m, "
              f"velocity {got[1][0]:+.3f} {got[1][1]:+.3f} {got[1][2]:+.3f} m/s")
    if errors:
        e = np.array(errors)
        m, s = e.mean(axis=0), e.std(axis=0)
        print(f"mean over {len(e)}: position " + " ".join(f"{x:+.3f}" for x in m[:3]) + " m (sd "
              + " ".join(f"{x:.3f}" for x in s[:3]) + "), velocity " + " ".join(f"{x:+.3f}" for x in m[3:])
              + " m/s (sd " + " ".join(f"{x:.3f}" for x in s[3:]) + ")")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
