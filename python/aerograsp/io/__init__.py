"""Writing and reading the files of docs/files.md: ``trajectory.csv`` and ``plan.json`` (also of missions)."""
from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any, Dict, List

import numpy as np

from .. import _core
from .. import mission as mission_module
from ..planning import problem_from_scenario
from ..scenario import Scenario, TargetSpec

#: The trajectory.csv header, in order (docs/files.md).
TRAJECTORY_COLUMNS: List[str] = (
    ["t", "phase"]
    + ["x", "y", "z", "vx", "vy", "vz", "ax", "ay", "az", "jx", "jy", "jz", "sx", "sy", "sz"]
    + ["yaw", "yaw_rate", "yaw_acc"]
    + ["qw", "qx", "qy", "qz", "p", "q", "r"]
    + ["thrust", "tau_x", "tau_y", "tau_z", "w1", "w2", "w3", "w4"]
    + ["gripper_x", "gripper_y", "gripper_z", "target_x", "target_y", "target_z", "gripper_closure"]
)

PHASE_NAMES = {int(p.value): _core.phase_name(p) for p in _core.Phase.__members__.values()}


def _format(x: float) -> str:
    return repr(float(x))  # shortest string that round-trips exactly


def write_trajectory_csv(path: "str | Path", samples: Dict[str, np.ndarray]) -> None:
    """Write sampled plan columns (from :func:`aerograsp.planning.sample`) as trajectory.csv."""
    n = len(samples["time"])
    numeric = np.hstack([
        samples["flat"], samples["yaw"], samples["quaternion"], samples["body_rates"],
        samples["thrust"].reshape(n, 1), samples["torque"], samples["rotor_speeds"], samples["gripper"],
    ])
    with open(path, "w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(TRAJECTORY_COLUMNS)
        for i in range(n):
            target = [_format(v) for v in samples["target"][i]] if samples["target_known"][i] else ["", "", ""]
            writer.writerow([_format(samples["time"][i]), PHASE_NAMES[int(samples["phase"][i])]]
                            + [_format(v) for v in numeric[i]] + target + [_format(samples["gripper_closure"][i])])


def read_trajectory_csv(path: "str | Path") -> Dict[str, np.ndarray]:
    """Read trajectory.csv into one array per column (``phase`` as strings, empty cells as NaN)."""
    with open(path, newline="", encoding="utf-8") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = list(reader)
    if header != TRAJECTORY_COLUMNS:
        raise ValueError(f"{path}: unexpected header {header}")
    columns: Dict[str, np.ndarray] = {}
    for j, name in enumerate(header):
        values = [row[j] for row in rows]
        columns[name] = np.array(values) if name == "phase" else np.array([float(v) if v else math.nan for v in values])
    return columns


def _candidates(result: _core.PlanResult) -> List[Dict[str, Any]]:
    return [{
        "maneuver": _core.to_string(c.kind),
        "status": "ok" if c.feasible else "infeasible",
        "total_time": c.total_time if c.feasible else None,
        "initial_guess_total_time": c.initial_guess_total_time if c.initial_guess_feasible else None,
        "evaluations": c.evaluations,
        **({} if c.feasible else {"reason": c.reason}),
    } for c in result.candidates]


def _timing(result: _core.PlanResult) -> Dict[str, Any]:
    """The plan.json fields of one feasible plan, from total_time to maneuver_parameters."""
    p = result.plan
    q = result.parameters
    return {
        "total_time": p.total_time,
        "maneuver": _core.to_string(result.kind),
        "t_start": p.start_time,
        "t_grasp": p.grasp_start_time,
        "grasp_duration": p.grasp_duration,
        "transfer_in_time": p.transfer_in_duration,
        "transfer_out_time": p.transfer_out_duration,
        "t_end": p.end_time,
        "maneuver_parameters": {"zeta": q.zeta_g, "xi": q.xi_g, "xi_dot": q.xi_dot_g},
    }


def _target_doc(target: TargetSpec) -> Dict[str, Any]:
    doc: Dict[str, Any] = {"position": target.position, "velocity": target.velocity, "timing": target.timing}
    if target.timing == "fixed":
        doc.update({"time": target.time, "window": [w if math.isfinite(w) else None for w in target.window]})
    return doc


#: The plan's own peaks that plan.json reports under "envelope" (PlanEnvelope's fields).
ENVELOPE_PEAKS = ("min_body_height", "min_gripper_height", "min_geofence_margin", "max_speed", "max_tilt",
                  "max_horizontal_acceleration", "max_vertical_acceleration_up", "max_vertical_acceleration_down",
                  "max_body_rate", "max_jerk", "approach_max_acceleration", "approach_max_jerk")


def envelope_doc(plan: _core.GraspPlan, problem: _core.GraspProblem) -> Dict[str, Any]:
    """plan.json's "envelope": the plan's peaks against its limits (exact extrema), and the
    limit it comes closest to (``binding_limit``; ``max_violation`` <= 0 means inside,
    relative for rates, in m for positions)."""
    e = _core.plan_envelope(plan, problem)
    doc: Dict[str, Any] = {key: getattr(e, key) for key in ENVELOPE_PEAKS}
    doc.update({"binding_limit": e.binding_limit, "max_violation": e.max_violation})
    return {k: (float(v) if isinstance(v, float) else v) for k, v in doc.items()}


def plan_summary(scenario: Scenario, result: _core.PlanResult, samples: "Dict[str, np.ndarray] | None") -> Dict[str, Any]:
    """The plan.json document of docs/files.md."""
    doc: Dict[str, Any] = {"name": scenario.name, "status": "ok" if result.feasible else "infeasible"}
    if not result.feasible:
        doc["reason"] = result.reason
    else:
        doc.update(_timing(result))
        if samples is not None:
            w = samples["rotor_speeds"]
            doc["rotor_speed_range"] = [float(w.min()), float(w.max())]
    doc["candidates"] = _candidates(result)
    doc["solve_time_s"] = result.solve_time_s
    doc["vehicle"] = {k: v for k, v in scenario.vehicle.items()}
    doc["gripper"] = dict(scenario.gripper)
    doc["limits"] = scenario.limits
    if result.feasible:
        doc["envelope"] = envelope_doc(result.plan, problem_from_scenario(scenario)[0])
    doc["target"] = _target_doc(scenario.target)
    return doc


def _task_doc(scenario: Scenario, task: "mission_module.TaskPlan") -> Dict[str, Any]:
    doc: Dict[str, Any] = {"action": task.action, "status": "ok" if task.result.feasible else "infeasible"}
    if task.result.feasible:
        doc.update(_timing(task.result))
        doc["envelope"] = envelope_doc(task.result.plan, task.problem)
    else:
        doc["reason"] = task.result.reason
    doc["candidates"] = _candidates(task.result)
    doc["target"] = _target_doc(scenario.tasks[task.index].target)
    return doc


def mission_summary(scenario: Scenario, mission: "mission_module.MissionPlan",
                    samples: "Dict[str, np.ndarray] | None") -> Dict[str, Any]:
    """plan.json of a mission (``tasks:``): the top level describes the whole mission
    (total_time, t_start, t_end, rotor_speed_range over every task), ``tasks`` each task
    (action, maneuver, t_grasp, grasp_duration, transfers, parameters, candidates)."""
    doc: Dict[str, Any] = {"name": scenario.name, "status": "ok" if mission.feasible else "infeasible"}
    if not mission.feasible:
        doc["reason"] = mission.reason
    else:
        doc.update({"total_time": mission.total_time, "t_start": mission.start_time, "t_end": mission.end_time})
        if samples is not None:
            w = samples["rotor_speeds"]
            doc["rotor_speed_range"] = [float(w.min()), float(w.max())]
    doc["task_count"] = mission.task_count
    doc["tasks"] = [_task_doc(scenario, task) for task in mission.tasks]
    doc["solve_time_s"] = mission.solve_time_s
    doc["vehicle"] = {k: v for k, v in scenario.vehicle.items()}
    doc["gripper"] = dict(scenario.gripper)
    doc["limits"] = scenario.limits
    return doc


def write_plan_json(path: "str | Path", summary: Dict[str, Any]) -> None:
    """Write plan.json (strict JSON: no NaN or infinity)."""
    Path(path).write_text(json.dumps(summary, indent=2, allow_nan=False) + "\n", encoding="utf-8")
