"""Missions: the tasks of a scenario planned one after the other (the paper's Fig. 8).

Task k is Problem 1 from task k-1's goal, starting when task k-1's plan ends, towards its
own goal, grasping (or releasing onto) its own target; each is solved with Algorithm 1
(:func:`aerograsp.plan_grasp`). A single-target scenario is a mission of one grasp task, so
the same code serves both. A plan on disk is rebuilt exactly with
:func:`aerograsp.evaluate_candidate` from the scenario and plan.json's maneuver and
parameters (the planner is deterministic), so that what is simulated is what was archived.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Mapping, Optional

import numpy as np

from . import _core
from .planning import planner_options, task_problem
from .scenario import Scenario

#: Called with the task index and the planner's progress after every objective evaluation.
TaskProgress = Callable[[int, _core.PlannerProgress], None]
#: Largest |total_time| difference between plan.json and the rebuilt plan, s.
REBUILD_TOLERANCE = 1e-9


@dataclass
class TaskPlan:
    """One task's problem and the planner's result for it."""

    index: int
    action: str  # "grasp" | "release"
    problem: _core.GraspProblem
    result: _core.PlanResult


@dataclass
class MissionPlan:
    """The plans of a mission in order; planning stops at the first infeasible task."""

    tasks: List[TaskPlan]
    task_count: int
    is_mission: bool

    @property
    def feasible(self) -> bool:
        """Every task was planned and is feasible."""
        return len(self.tasks) == self.task_count and all(t.result.feasible for t in self.tasks)

    @property
    def reason(self) -> str:
        """Why the mission is infeasible ("" when feasible); a mission names the task."""
        for t in self.tasks:
            if not t.result.feasible:
                return f"task {t.index} ({t.action}): {t.result.reason}" if self.is_mission else t.result.reason
        return ""

    @property
    def plans(self) -> List[_core.GraspPlan]:
        """The feasible plans, in order (all of them when :attr:`feasible`)."""
        return [t.result.plan for t in self.tasks if t.result.feasible]

    @property
    def start_time(self) -> float:
        """s, when the first plan starts."""
        return self.plans[0].start_time

    @property
    def end_time(self) -> float:
        """s, when the last plan ends."""
        return self.plans[-1].end_time

    @property
    def total_time(self) -> float:
        """s, from the first plan's start to the last plan's end."""
        return self.end_time - self.start_time

    @property
    def solve_time_s(self) -> float:
        """Wall-clock time of every solve, s."""
        return float(sum(t.result.solve_time_s for t in self.tasks))


def _next_start(scenario: Scenario, index: int, previous: Optional[TaskPlan]):
    # A task starts exactly at the previous task's goal (the plan ends on it), when it ends.
    if previous is None:
        return scenario.start, scenario.start_time
    return scenario.tasks[index - 1].goal, previous.result.plan.end_time


def plan_mission(scenario: Scenario, progress: Optional[TaskProgress] = None) -> MissionPlan:
    """Plan every task of ``scenario`` in order with Algorithm 1.

    Bad input raises :class:`InvalidParameterError`; an infeasible task ends planning and
    the mission is a result with ``feasible == False`` and a ``reason`` naming the task.
    """
    options = planner_options(scenario)
    mission = MissionPlan(tasks=[], task_count=len(scenario.tasks), is_mission=scenario.is_mission)
    previous: Optional[TaskPlan] = None
    for k, task in enumerate(scenario.tasks):
        start, start_time = _next_start(scenario, k, previous)
        problem = task_problem(scenario, k, start, start_time)
        if progress is not None:
            options.progress = lambda p, k=k: progress(k, p)
        previous = TaskPlan(index=k, action=task.action, problem=problem, result=_core.plan_grasp(problem, options))
        mission.tasks.append(previous)
        if not previous.result.feasible:
            break
    return mission


def _bad(field: str, message: str) -> _core.InvalidParameterError:
    return _core.InvalidParameterError(f"{field}: {message}", field)


def _task_entries(summary: Mapping[str, Any], scenario: Scenario) -> List[Mapping[str, Any]]:
    if summary.get("status") != "ok":
        raise _bad("plan.json.status", f"is {summary.get('status')!r}, not 'ok': there is no plan to simulate")
    entries = summary.get("tasks")
    if not scenario.is_mission:
        if entries is not None:
            raise _bad("plan.json.tasks", "PLAN_DIR holds a mission plan, the scenario has a single target")
        return [summary]  # a single-target plan.json describes its only task at the top level
    if not isinstance(entries, list):
        raise _bad("plan.json.tasks", f"missing: PLAN_DIR holds a single-target plan, the scenario is a mission "
                                      f"of {len(scenario.tasks)} tasks")
    if len(entries) != len(scenario.tasks):
        raise _bad("plan.json.tasks", f"has {len(entries)} tasks, the scenario {len(scenario.tasks)}")
    return entries


def _parameters(entry: Mapping[str, Any], field: str) -> "tuple[_core.ManeuverKind, _core.ManeuverParameters]":
    try:
        kind = _core.maneuver_kind_from_string(entry["maneuver"])
        q = entry["maneuver_parameters"]
        values = {"zeta_g": float(q["zeta"]), "xi_g": float(q["xi"]), "xi_dot_g": float(q["xi_dot"]),
                  "grasp_duration": float(entry["grasp_duration"])}
    except (KeyError, TypeError, ValueError, _core.InvalidParameterError) as exc:
        raise _bad(field, f"no usable maneuver, maneuver_parameters and grasp_duration ({exc!r})") from None
    if not all(np.isfinite(list(values.values()))):
        raise _bad(field, "maneuver parameters must be finite")
    return kind, _core.ManeuverParameters(**values)


def _check_same_models(summary: Mapping[str, Any], scenario: Scenario) -> None:
    # A plan made for another vehicle or gripper would be flown with the wrong model.
    for name, ours in (("vehicle", scenario.vehicle), ("gripper", scenario.gripper)):
        theirs = summary.get(name)
        if not isinstance(theirs, Mapping) or any(theirs.get(k) != v for k, v in ours.items()):
            raise _bad(f"plan.json.{name}", f"differs from the scenario's {name} block (planned for another scenario?)")


def _check_total_time(entry: Mapping[str, Any], rebuilt: float, field: str) -> None:
    recorded = entry.get("total_time")
    if isinstance(recorded, bool) or not isinstance(recorded, (int, float)) or abs(recorded - rebuilt) > REBUILD_TOLERANCE:
        raise _bad(f"{field}.total_time", f"{recorded!r} s in plan.json, but the scenario rebuilds a plan of "
                                          f"{rebuilt!r} s (planned from another scenario or margin?)")


def rebuild_mission(scenario: Scenario, summary: Mapping[str, Any]) -> MissionPlan:
    """The mission of plan.json (``summary``) rebuilt exactly from ``scenario``.

    Each task is re-evaluated with its recorded maneuver and parameters (no optimization)
    and its total time must match plan.json's to :data:`REBUILD_TOLERANCE`, else
    :class:`InvalidParameterError` (field ``plan.json...``) is raised.
    """
    _check_same_models(summary, scenario)
    entries = _task_entries(summary, scenario)
    options = planner_options(scenario)
    mission = MissionPlan(tasks=[], task_count=len(entries), is_mission=scenario.is_mission)
    previous: Optional[TaskPlan] = None
    for k, entry in enumerate(entries):
        field = f"plan.json.tasks[{k}]" if scenario.is_mission else "plan.json"
        if not isinstance(entry, Mapping):
            raise _bad(field, "must be an object")
        action = scenario.tasks[k].action
        if entry.get("action", "grasp") != action:  # the trajectory alone would not tell
            raise _bad(f"{field}.action", f"is {entry.get('action')!r} in plan.json, {action!r} in the scenario")
        start, start_time = _next_start(scenario, k, previous)
        problem = task_problem(scenario, k, start, start_time)
        kind, parameters = _parameters(entry, field)
        result = _core.evaluate_candidate(problem, kind, parameters, options)
        if not result.feasible:
            raise _bad(field, f"the recorded maneuver is infeasible for this scenario: {result.reason}")
        _check_total_time(entry, result.plan.total_time, field)
        previous = TaskPlan(index=k, action=action, problem=problem, result=result)
        mission.tasks.append(previous)
    if scenario.is_mission:
        _check_total_time(summary, mission.total_time, "plan.json")
    return mission


def _continue_yaw(parts: List[Dict[str, np.ndarray]]) -> None:
    """Shift each task's yaw by the multiple of 2 pi that continues the previous task's.

    A task may end at its goal yaw plus a turn (the planner's yaw is not wrapped) while the
    next one starts at the goal yaw as written; the attitude is the same, but a yaw column
    that jumps by 2 pi at the boundary would look like a full turn in no time to anything
    that differentiates or interpolates it (a setpoint stream, a plot)."""
    for previous, part in zip(parts, parts[1:]):
        yaw = np.array(part["yaw"], dtype=float)  # (N, 3): yaw and its two derivatives
        gap = float(np.asarray(previous["yaw"])[-1, 0]) - yaw[0, 0]
        yaw[:, 0] += 2.0 * np.pi * round(gap / (2.0 * np.pi))
        part["yaw"] = yaw


def sample_mission(mission: MissionPlan, vehicle: _core.VehicleParams, gripper: _core.GripperParams,
                   rate: float) -> Dict[str, np.ndarray]:
    """The trajectory.csv columns of a feasible mission: the tasks' samples back to back.

    Task k ends exactly where and when task k+1 starts, so that shared row is kept once:
    as task k+1's first row, the later phase answering at a boundary as within a plan.
    ``task`` (N,) holds each row's task index.
    """
    if not mission.feasible:
        raise _core.InfeasibleError(mission.reason)
    parts = [_core.sample_plan(plan, vehicle, gripper, rate) for plan in mission.plans]
    _continue_yaw(parts)
    last = len(parts) - 1
    cut = [slice(None) if k == last else slice(0, len(p["time"]) - 1) for k, p in enumerate(parts)]
    samples = {name: np.concatenate([np.asarray(p[name])[c] for p, c in zip(parts, cut)]) for name in parts[0]}
    samples["task"] = np.concatenate([np.full(len(np.asarray(p["time"])[c]), k) for k, (p, c) in
                                      enumerate(zip(parts, cut))])
    for name, values in samples.items():
        if np.issubdtype(values.dtype, np.floating) and not np.all(np.isfinite(values)):
            raise _core.AerograspError(f"internal error: non-finite values in sampled column {name!r}")
    return samples


__all__ = ["MissionPlan", "TaskPlan", "plan_mission", "rebuild_mission", "sample_mission", "REBUILD_TOLERANCE"]
