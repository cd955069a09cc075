"""Files of NED setpoints: the CSV and the ``.tlog`` that ``aerograsp export`` writes.

* CSV: header ``t, x, y, z, vx, vy, vz, afx, afy, afz, yaw, yaw_rate``; ``t`` is the plan's
  time (s), the rest the local-NED setpoint (m, m/s, m/s^2, rad, rad/s), shortest
  round-trip floats.
* tlog: one ``SET_POSITION_TARGET_LOCAL_NED`` per row (MAV_FRAME_LOCAL_NED, the type_mask of
  :mod:`aerograsp.mavlink.transport.frames`), ``time_boot_ms`` = ms since the first row, logged at Unix time
  ``log_start + (t - t_first)``.
"""
from __future__ import annotations

import csv
from pathlib import Path
from typing import Dict, Optional

import numpy as np

from ..transport.frames import LocalOrigin, SetpointEncoder
from .resample import uniform_times
from .tlog import TlogWriter
from .trajectory import NED_COLUMNS, PlanTrajectory, setpoint_from_table


def setpoint_table(trajectory: PlanTrajectory, rate: Optional[float],
                   origin: LocalOrigin = LocalOrigin()) -> Dict[str, np.ndarray]:
    """The NED rows: at the plan's own times, or on a uniform grid at ``rate`` Hz (plus the end)."""
    times = trajectory.knots if rate is None else uniform_times(trajectory.start_time, trajectory.end_time, rate)
    return trajectory.ned_table(times, origin)


def write_setpoint_csv(path: "str | Path", table: Dict[str, np.ndarray]) -> None:
    """Write the NED table with the :data:`~aerograsp.mavlink.setpoints.trajectory.NED_COLUMNS` header."""
    with open(path, "w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(NED_COLUMNS)
        for i in range(len(table["t"])):
            writer.writerow([repr(float(table[name][i])) for name in NED_COLUMNS])


def write_setpoint_tlog(path: "str | Path", table: Dict[str, np.ndarray], encoder: SetpointEncoder,
                        log_start: float) -> int:
    """Write the NED table as SET_POSITION_TARGET_LOCAL_NED messages; returns their count."""
    t0 = float(table["t"][0])
    with TlogWriter(path) as log:
        for i in range(len(table["t"])):
            elapsed = float(table["t"][i]) - t0
            log.write(log_start + elapsed, encoder.message(int(round(elapsed * 1000.0)), setpoint_from_table(table, i)))
        return log.count


__all__ = ["setpoint_table", "write_setpoint_csv", "write_setpoint_tlog"]
