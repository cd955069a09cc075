"""One point of a sweep: scenario variant -> plan -> closed-loop simulation -> one flat row.

:func:`run_point` never raises for a point that cannot be flown: a variant the scenario
format refuses is a row with status ``invalid``, an unplannable one ``infeasible``, a
library error (a singular configuration, ...) ``error``, each with its ``reason``. Only a
bug (an exception that is not an :class:`aerograsp.AerograspError`) propagates.

A point is planned with the scenario's planner settings (the spec's ``planner`` block laid over them),
except that the global stage's wall-clock budget (``PlannerOptions.global_time_budget_s``,
10 s by default) is lifted: that budget makes a plan depend on the machine's load and on how
many points run beside it, so the sweep bounds the global stage by its evaluation budget
alone, and a point's row is the same on a laptop, a loaded pool or a cluster.

The function and its argument are top-level and picklable, so that a ``spawn`` process
pool and Dask workers (threads, processes or remote machines) all run the same code.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any, Dict, Optional, Tuple, Union

from .. import _core, planning
from ..scenario import Scenario, parse_scenario
from ..simulation_settings import to_core
from .variant import apply_point

Number = Union[int, float]
Row = Dict[str, Any]

STATUSES = ("ok", "infeasible", "invalid", "error")

#: The result columns of a row, after ``index``, ``key`` and the parameter columns, with their
#: types (a missing value is None: an empty CSV cell or a Parquet null, never NaN).
RESULT_COLUMNS: Tuple[Tuple[str, type], ...] = (
    ("status", str), ("reason", str), ("maneuver", str),
    ("total_time", float), ("transfer_in_time", float), ("grasp_duration", float), ("transfer_out_time", float),
    ("t_grasp", float), ("zeta", float), ("xi", float), ("xi_dot", float), ("evaluations", int),
    ("simulated", bool), ("success", bool),
    ("grasp_position_error", float), ("grasp_velocity_error", float),
    ("max_tracking_error", float), ("rms_tracking_error", float), ("saturation_time", float),
    ("solve_time_s", float), ("simulation_time_s", float),
)
#: The global stage's wall-clock budget in a sweep: never what stops it (see the module doc).
UNBOUNDED_TIME_BUDGET_S = 1e9
#: Columns that measure the machine rather than the point: they differ between two runs.
TIMING_COLUMNS: Tuple[str, ...] = ("solve_time_s", "simulation_time_s")


@dataclass(frozen=True)
class PointTask:
    """What a worker needs for one point: the base scenario mapping and the point's values."""

    index: int
    key: str
    parameters: Dict[str, Number]
    base: Dict[str, Any]
    simulate: bool


def plan_point(scenario: Scenario) -> _core.PlanResult:
    """Algorithm 1 on a point's scenario, reproducibly (see the module doc)."""
    problem, options = planning.problem_from_scenario(scenario)
    options.global_time_budget_s = UNBOUNDED_TIME_BUDGET_S
    options.validate()
    return _core.plan_grasp(problem, options)


def _finite(x: float) -> Optional[float]:
    x = float(x)
    return x if math.isfinite(x) else None


def _empty_row(task: PointTask) -> Row:
    row: Row = {"index": task.index, "key": task.key}
    row.update({name: float(value) for name, value in task.parameters.items()})
    row.update({name: None for name, _ in RESULT_COLUMNS})
    row.update({"simulated": False, "success": False})
    return row


def _plan_fields(result: _core.PlanResult) -> Row:
    p, q = result.plan, result.parameters
    return {
        "status": "ok", "maneuver": _core.to_string(result.kind), "total_time": _finite(p.total_time),
        "transfer_in_time": _finite(p.transfer_in_duration), "grasp_duration": _finite(p.grasp_duration),
        "transfer_out_time": _finite(p.transfer_out_duration), "t_grasp": _finite(p.grasp_start_time),
        "zeta": _finite(q.zeta_g), "xi": _finite(q.xi_g), "xi_dot": _finite(q.xi_dot_g),
    }


def _simulation_fields(scenario: Scenario, result: _core.PlanResult) -> Row:
    vehicle = planning.vehicle_from_dict(scenario.vehicle)
    gripper = planning.gripper_from_dict(scenario.gripper)
    options = to_core(scenario.simulation, vehicle, ground=scenario.limits["ground"])
    started = time.perf_counter()
    flight = _core.simulate_plan(result.plan, vehicle, gripper, options)
    elapsed = time.perf_counter() - started
    grasps = list(flight.grasps)
    return {
        "simulated": True, "success": bool(flight.success) and bool(grasps),
        "grasp_position_error": _finite(max(g.max_position_error for g in grasps)) if grasps else None,
        "grasp_velocity_error": _finite(max(g.max_velocity_error for g in grasps)) if grasps else None,
        "max_tracking_error": _finite(flight.max_tracking_error),
        "rms_tracking_error": _finite(flight.rms_tracking_error),
        "saturation_time": _finite(flight.saturation_time), "simulation_time_s": elapsed,
    }


def _failure(row: Row, status: str, exc: BaseException) -> Row:
    row.update({"status": status, "reason": str(exc), "success": False})
    return row


def run_point(task: PointTask) -> Row:
    """Plan (and, when ``task.simulate``, fly) one point; returns its row (see RESULT_COLUMNS).

    ``success`` is true when the plan is feasible and, if simulated, every grasp held.
    """
    row = _empty_row(task)
    try:
        scenario = parse_scenario(apply_point(task.base, task.parameters))
        result = plan_point(scenario)
    except _core.InvalidParameterError as exc:  # a combination of values the format refuses
        return _failure(row, "invalid", exc)
    except _core.InfeasibleError as exc:
        return _failure(row, "infeasible", exc)
    except _core.AerograspError as exc:
        return _failure(row, "error", exc)
    row["solve_time_s"] = result.solve_time_s
    row["evaluations"] = sum(int(c.evaluations) for c in result.candidates)
    if not result.feasible:
        row.update({"status": "infeasible", "reason": result.reason})
        return row
    row.update(_plan_fields(result))
    row["success"] = True
    if task.simulate:
        try:
            row.update(_simulation_fields(scenario, result))
        except _core.AerograspError as exc:  # the plan stands; its flight could not be simulated
            row.update({"status": "error", "reason": f"simulation: {exc}", "success": False})
    return row


__all__ = ["PointTask", "run_point", "plan_point", "RESULT_COLUMNS", "TIMING_COLUMNS", "STATUSES", "Row"]
