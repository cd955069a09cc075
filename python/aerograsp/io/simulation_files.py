"""The files of ``aerograsp simulate``: ``simulation.csv`` and ``simulation.json``.

simulation.csv has a header row and one row per record sample (``simulation.record_rate``):

``t, task, phase`` — time (s), task index, phase name (``transfer_in``, ``grasp``,
``transfer_out`` of the task's plan, ``hold`` after the mission's end, when the final
hover setpoint is held for ``simulation.hold_time``);
``x..r`` — the true state: position, velocity (W), attitude quaternion ``qw..qz`` (W_R_B),
body rates ``p, q, r`` (B); ``x_cmd..yaw_cmd`` — the commanded (planned) position, velocity
and yaw; ``w1..w4`` actual and ``w1_cmd..w4_cmd`` commanded rotor speeds (rad/s, after
saturation), ``saturated`` (1 when the allocation clamped a rotor); ``gripper_*`` — O_G (W),
``target_*`` — O_T of the current task's target, moving at its constant velocity as the
simulator models it, ``gripper_closure`` 0 open ... 1 closed. Every cell is a finite number.
"""
from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any, Dict, List, Optional

import numpy as np

from .. import _core
from . import PHASE_NAMES
from ..mission import MissionPlan

#: The simulation.csv header, in order.
SIMULATION_COLUMNS: List[str] = (
    ["t", "task", "phase", "x", "y", "z", "vx", "vy", "vz", "qw", "qx", "qy", "qz", "p", "q", "r"]
    + ["x_cmd", "y_cmd", "z_cmd", "vx_cmd", "vy_cmd", "vz_cmd", "yaw_cmd"]
    + ["w1", "w2", "w3", "w4", "w1_cmd", "w2_cmd", "w3_cmd", "w4_cmd", "saturated"]
    + ["gripper_x", "gripper_y", "gripper_z", "target_x", "target_y", "target_z", "gripper_closure"]
)
HOLD_PHASE = "hold"


def phase_names(record: Dict[str, np.ndarray], mission_end: float) -> List[str]:
    """The phase name of every record row (``hold`` after the mission's last plan ends)."""
    return [HOLD_PHASE if t > mission_end + 1e-12 else PHASE_NAMES[int(p)]
            for t, p in zip(record["time"], record["phase"])]


def _numeric_block(record: Dict[str, np.ndarray]) -> np.ndarray:
    n = len(record["time"])
    block = np.hstack([
        record["position"], record["velocity"], record["quaternion"], record["omega"],
        record["reference_position"], record["reference_velocity"], record["reference_yaw"].reshape(n, 1),
        record["rotor_speeds"], record["rotor_commands"],
    ])
    after = np.hstack([record["gripper"], record["target"], record["closure"].reshape(n, 1)])
    for name, values in (("state", block), ("gripper/target", after)):
        if not np.all(np.isfinite(values)):  # never write a NaN: a diverged run is a bug to report
            raise _core.AerograspError(f"internal error: non-finite {name} values in the simulation record")
    return np.hstack([block, np.asarray(record["saturated"], dtype=float).reshape(n, 1), after])


def write_simulation_csv(path: "str | Path", record: Dict[str, np.ndarray], mission_end: float) -> None:
    """Write the record of :func:`aerograsp.simulate_mission` as simulation.csv."""
    numeric = _numeric_block(record)
    phases = phase_names(record, mission_end)
    saturated_column = SIMULATION_COLUMNS.index("saturated") - 3
    with open(path, "w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(SIMULATION_COLUMNS)
        for i, row in enumerate(numeric):
            cells = [repr(float(v)) for v in row]
            cells[saturated_column] = str(int(row[saturated_column]))
            writer.writerow([repr(float(record["time"][i])), str(int(record["task"][i])), phases[i]] + cells)


def _event_doc(event: _core.GraspEvent) -> Dict[str, Any]:
    return {
        "task": event.task,
        "action": "release" if event.action == _core.GripperAction.release else "grasp",
        "start_time": event.start_time,
        "end_time": event.end_time,
        "success": event.success,
        "max_position_error": event.max_position_error,
        "max_velocity_error": event.max_velocity_error,
    }


def _finite_or_none(value: float) -> Optional[float]:
    return float(value) if math.isfinite(value) else None


def _ground_doc(result: _core.SimulationResult) -> Dict[str, Any]:
    """How low the flight went: heights (m) above the ground plane, and when it touched it."""
    return {"min_body_height": _finite_or_none(result.min_body_height),
            "min_gripper_height": _finite_or_none(result.min_gripper_height),
            "contact_time": result.ground_contact_time}


def simulation_summary(name: str, result: _core.SimulationResult, mission: MissionPlan,
                       plan_source: str, rotor_speed_margin: float, options: Dict[str, Any]) -> Dict[str, Any]:
    """The simulation.json document.

    ``success`` (every grasp and release kept the gripper within the capture tolerances for
    the whole closure, and the vehicle never touched the ground), ``ground`` (min heights of
    O_B and, outside the closures, of O_G above the ground plane; the first contact time or
    null), ``grasps`` (per task: action, closure window, success, max position
    and velocity error of O_G against the target over the closure), tracking errors over
    the whole flight, ``saturation_time`` (s with a rotor clamped), the plan flown and every
    simulation option used (``options``).
    """
    times = result.record["time"]
    return {
        "name": name,
        "success": result.success,
        "grasps": [_event_doc(e) for e in result.grasps],
        "max_tracking_error": result.max_tracking_error,
        "rms_tracking_error": result.rms_tracking_error,
        "saturation_time": result.saturation_time,
        "ground": _ground_doc(result),
        "start_time": float(times[0]),
        "end_time": float(times[-1]),
        "plan": {"source": plan_source, "task_count": mission.task_count, "total_time": mission.total_time,
                 "t_end": mission.end_time, "rotor_speed_margin": rotor_speed_margin},
        "options": options,
    }


def write_simulation_json(path: "str | Path", summary: Dict[str, Any]) -> None:
    """Write simulation.json (strict JSON: no NaN or infinity)."""
    Path(path).write_text(json.dumps(summary, indent=2, allow_nan=False) + "\n", encoding="utf-8")


__all__ = ["SIMULATION_COLUMNS", "HOLD_PHASE", "phase_names", "write_simulation_csv", "simulation_summary",
           "write_simulation_json"]
