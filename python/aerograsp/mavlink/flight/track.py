"""The flown track: LOCAL_POSITION_NED samples against the reference, and the flight summary.

Each sample is taken at its own ``time_boot_ms`` (the stream clock is the vehicle's,
:mod:`.clock`), converted to W, and compared with the reference position the stream was
commanding *at that time* - the plan during the ``plan`` stage, the approach path or the
start point before it, the final point after it. The tracking error is the distance
between the two.

Files (in W, SI units):

* ``flight.csv``: ``t, stage, phase, x, y, z, vx, vy, vz, x_ref, y_ref, z_ref, error``;
  ``t`` is plan time (before the plan starts it is negative relative to ``t_start``, i.e.
  ``t < t_start``), ``stage`` one of takeoff, approach, settle, plan, hold, and ``phase``
  the plan's phase (``-`` outside the plan).
* ``flight.json``: status, counts, and max / RMS tracking error over the ``plan`` stage and
  over its grasp window (plus the final hold error).
"""
from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional

import numpy as np

TRACK_COLUMNS = ["t", "stage", "phase", "x", "y", "z", "vx", "vy", "vz", "x_ref", "y_ref", "z_ref", "error"]


@dataclass
class TrackRow:
    t: float
    stage: str
    phase: str
    position: np.ndarray
    velocity: np.ndarray
    reference: np.ndarray

    @property
    def error(self) -> float:
        return float(np.linalg.norm(self.position - self.reference))


def error_stats(errors: List[float]) -> Dict[str, Optional[float]]:
    """max and RMS of a list of errors (None for an empty list)."""
    if not errors:
        return {"max": None, "rms": None, "samples": 0}
    e = np.asarray(errors)
    return {"max": float(e.max()), "rms": float(math.sqrt(float(np.mean(e * e)))), "samples": int(len(e))}


@dataclass
class FlightRecorder:
    """Collects :class:`TrackRow` samples; ``reference`` gives the commanded W position at a
    plan time for the current stage."""

    rows: List[TrackRow] = field(default_factory=list)
    max_rows: int = 2_000_000  # a bound, not a limit anyone should reach (hours at 50 Hz)

    def add(self, t: float, stage: str, phase: str, position: np.ndarray, velocity: np.ndarray,
            reference: np.ndarray) -> TrackRow:
        """Append one sample (dropped beyond ``max_rows``)."""
        row = TrackRow(t, stage, phase, position, velocity, reference)
        if len(self.rows) < self.max_rows:
            self.rows.append(row)
        return row

    def errors(self, keep: Callable[[TrackRow], bool]) -> List[float]:
        """Tracking errors of the rows ``keep`` selects."""
        return [r.error for r in self.rows if keep(r)]

    def write_csv(self, path: "str | Path") -> None:
        """Write ``flight.csv`` (see the module doc)."""
        with open(path, "w", newline="", encoding="utf-8") as f:
            w = csv.writer(f)
            w.writerow(TRACK_COLUMNS)
            for r in self.rows:
                w.writerow([repr(r.t), r.stage, r.phase, *(repr(float(v)) for v in r.position),
                            *(repr(float(v)) for v in r.velocity), *(repr(float(v)) for v in r.reference),
                            repr(r.error)])

    def summary(self, grasp_window: Optional["tuple[float, float]"]) -> Dict[str, Any]:
        """Tracking statistics: overall (the plan stage), grasp window, final hold."""
        in_plan = self.errors(lambda r: r.stage == "plan")
        in_grasp = self.errors(lambda r: r.stage == "plan" and grasp_window is not None
                               and grasp_window[0] <= r.t <= grasp_window[1])
        return {
            "tracking_error_m": error_stats(in_plan),
            "grasp_window": None if grasp_window is None else list(grasp_window),
            "grasp_tracking_error_m": error_stats(in_grasp),
            "hold_tracking_error_m": error_stats(self.errors(lambda r: r.stage == "hold")),
            "samples": len(self.rows),
        }


def write_summary(path: "str | Path", summary: Dict[str, Any]) -> None:
    """Write ``flight.json`` (strict JSON)."""
    Path(path).write_text(json.dumps(summary, indent=2, allow_nan=False) + "\n", encoding="utf-8")


__all__ = ["FlightRecorder", "TrackRow", "TRACK_COLUMNS", "error_stats", "write_summary"]
