"""Reading a plan directory (``aerograsp plan ... -o PLAN_DIR``): ``trajectory.csv`` + ``plan.json``.

The tools downstream of the planner (export, fly, simulate) read a plan from disk rather
than re-planning, so that what is flown is exactly what was checked and archived. Every
problem is an :class:`aerograsp.InvalidParameterError` naming the file (and column, when
it is a column's fault), so that the CLI reports it as one ``error:`` line with exit code 2.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict

import numpy as np

from .. import _core
from . import TRAJECTORY_COLUMNS, read_trajectory_csv

#: Vehicle keys every plan.json ``vehicle`` block must hold (docs/files.md, resolved block).
VEHICLE_KEYS = ("mass", "inertia", "arm_length", "k_f", "k_m", "rotor_speed_min", "rotor_speed_max", "gravity")


@dataclass
class PlanFiles:
    """A plan read from disk: the CSV columns (numpy arrays, ``phase`` as strings) and plan.json."""

    directory: Path
    columns: Dict[str, np.ndarray]
    summary: Dict[str, Any]

    @property
    def vehicle(self) -> Dict[str, Any]:
        """plan.json's resolved ``vehicle`` block."""
        return self.summary["vehicle"]

    @property
    def times(self) -> np.ndarray:
        """Sample times ``t`` of trajectory.csv, s."""
        return self.columns["t"]

    def vector(self, names: str) -> np.ndarray:
        """Columns stacked side by side, ``vector("x y z")`` -> (N, 3)."""
        return np.column_stack([self.columns[n] for n in names.split()])


def _bad(field: str, message: str) -> _core.InvalidParameterError:
    return _core.InvalidParameterError(f"{field}: {message}", field)


def read_plan_summary(path: Path) -> Dict[str, Any]:
    try:
        summary = json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise _bad("plan.json", f"cannot read {path}: {exc.strerror}") from None
    except json.JSONDecodeError as exc:
        raise _bad("plan.json", f"not valid JSON ({exc.msg} at line {exc.lineno})") from None
    if not isinstance(summary, dict):
        raise _bad("plan.json", "must be a JSON object")
    vehicle = summary.get("vehicle")
    if not isinstance(vehicle, dict):
        raise _bad("plan.json.vehicle", "missing (the resolved vehicle block is required)")
    for key in VEHICLE_KEYS:
        if key not in vehicle:
            raise _bad(f"plan.json.vehicle.{key}", "missing")
    return summary


def _read_columns(path: Path) -> Dict[str, np.ndarray]:
    try:
        columns = read_trajectory_csv(path)
    except OSError as exc:
        raise _bad("trajectory.csv", f"cannot read {path}: {exc.strerror}") from None
    except StopIteration:
        raise _bad("trajectory.csv", "empty file") from None
    except ValueError as exc:  # a bad header or a cell that is not a number
        raise _bad("trajectory.csv", str(exc)) from None
    if len(columns["t"]) < 2:
        raise _bad("trajectory.csv", f"needs at least 2 rows, has {len(columns['t'])}")
    return columns


def load_plan_dir(directory: "str | Path") -> PlanFiles:
    """Read ``directory/trajectory.csv`` and ``directory/plan.json``.

    Raises :class:`aerograsp.InvalidParameterError` (field ``PLAN_DIR``, ``plan.json...`` or
    ``trajectory.csv``) when a file is missing or malformed. Values are not judged here
    (non-finite cells are read as NaN); see :mod:`aerograsp.mavlink.setpoints.gate` for that.
    """
    d = Path(directory)
    if not d.is_dir():
        raise _bad("PLAN_DIR", f"{d} is not a directory")
    for name in ("trajectory.csv", "plan.json"):
        if not (d / name).is_file():
            raise _bad("PLAN_DIR", f"{d / name} is missing (write it with `aerograsp plan SCENARIO -o {d}`)")
    summary = read_plan_summary(d / "plan.json")
    columns = _read_columns(d / "trajectory.csv")
    return PlanFiles(directory=d, columns=columns, summary=summary)


__all__ = ["PlanFiles", "load_plan_dir", "read_plan_summary", "TRAJECTORY_COLUMNS", "VEHICLE_KEYS"]
