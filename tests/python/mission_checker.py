"""An independent checker of a mission's trajectory.csv and plan.json, task by task.

The CSV is split into tasks by its own phase column (a ``transfer_out`` row followed by a
``transfer_in`` row starts the next task), not by plan.json; each task's rows, with the
shared boundary row that starts the next task appended as its end, are checked by
:func:`independent_checker.check_task` against that task's own boundary states and its
own carrier (a grasp window against the carrier of that task, nothing else). Then
plan.json's mission-level fields are checked against the whole CSV.
"""
from __future__ import annotations

from typing import Dict, List

import numpy as np

from independent_checker import CheckReport, check_rotor_range, check_task


def split_tasks(csv: Dict[str, np.ndarray]) -> List[np.ndarray]:
    """Row indices of each task, each ending with the row the next task starts with."""
    phase = csv["phase"]
    starts = [0] + [i for i in range(1, len(phase)) if phase[i - 1] == "transfer_out" and phase[i] == "transfer_in"]
    ends = starts[1:] + [len(phase) - 1]
    return [np.arange(a, b + 1) for a, b in zip(starts, ends)]


def _segment(csv: Dict[str, np.ndarray], rows: np.ndarray, last: bool) -> Dict[str, np.ndarray]:
    part = {name: values[rows].copy() for name, values in csv.items()}
    if not last:  # the shared boundary row ends this task's transfer out
        part["phase"][-1] = "transfer_out"
        # Its closure belongs to the next task's gripper schedule; this task ends as it left off.
        part["gripper_closure"][-1] = part["gripper_closure"][-2]
    return part


def _task_start(scenario: dict, plan: dict, k: int) -> dict:
    if k == 0:
        return scenario["start"]
    previous_goal = scenario["tasks"][k - 1]["goal"]
    return {**previous_goal, "time": plan["tasks"][k]["t_start"]}


def check_mission(csv: Dict[str, np.ndarray], plan: dict, scenario: dict) -> CheckReport:
    """Every property of check_plan for each task of a mission scenario (``tasks:``), plus
    the mission-level fields of plan.json; returns the failures (empty = pass)."""
    r = CheckReport()
    r.require(plan["status"] == "ok", "plan.json status is not ok")
    tasks = scenario["tasks"]
    segments = split_tasks(csv)
    r.require(len(segments) == len(tasks) == len(plan["tasks"]),
              f"{len(segments)} tasks in the CSV, {len(tasks)} in the scenario, {len(plan['tasks'])} in plan.json")
    if r.failures:
        return r
    for k, (rows, task, entry) in enumerate(zip(segments, tasks, plan["tasks"])):
        last = k == len(tasks) - 1
        goal = scenario["goal"] if last else task["goal"]
        action = task.get("action", "grasp")
        report = check_task(_segment(csv, rows, last), entry, plan["vehicle"], plan["gripper"],
                            _task_start(scenario, plan, k), goal, task["target"], action)
        r.failures += [f"task {k}: {f}" for f in report.failures]
        r.numbers.update({f"task{k}_{name}": value for name, value in report.numbers.items()})
        r.require(entry["action"] == action, f"task {k}: plan.json action {entry['action']!r} != {action!r}")
        if k > 0:
            r.require(abs(entry["t_start"] - plan["tasks"][k - 1]["t_end"]) <= 1e-9,
                      f"task {k}: does not start when task {k - 1} ends")
    t = csv["t"]
    r.require(bool(np.all(np.diff(t) > 0)), "times do not strictly increase (a duplicated boundary row?)")
    r.require(abs(plan["total_time"] - (t[-1] - t[0])) <= 1e-9, "plan.json total_time != CSV duration")
    r.require(abs(plan["t_start"] - t[0]) <= 1e-9 and abs(plan["t_end"] - t[-1]) <= 1e-9,
              "plan.json t_start/t_end != CSV")
    check_rotor_range(csv, plan, r)
    return r
