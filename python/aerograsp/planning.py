"""From a validated :class:`~aerograsp.scenario.Scenario` to core objects and a plan."""
from __future__ import annotations

from typing import Callable, Optional, Tuple

import numpy as np

from . import _core
from .scenario import FlatBoundary, Scenario, TargetSpec, limits_from_dict, load_scenario

ProgressCallback = Callable[[_core.PlannerProgress], None]


def vehicle_from_dict(block: dict) -> _core.VehicleParams:
    """Core :class:`VehicleParams` from a resolved ``vehicle`` block (validated)."""
    v = _core.default_vehicle()
    v.mass = block["mass"]
    v.inertia = np.asarray(block["inertia"], dtype=float)
    for key in ("arm_length", "k_f", "k_m", "rotor_speed_min", "rotor_speed_max", "gravity"):
        setattr(v, key, block[key])
    v.validate()
    return v


def gripper_from_dict(block: dict) -> _core.GripperParams:
    """Core :class:`GripperParams` from a resolved ``gripper`` block (validated)."""
    g = _core.GripperParams()
    for key in ("alpha", "beta", "rho", "grasp_time_min"):
        setattr(g, key, block[key])
    g.validate()
    return g


def flat_state_from_boundary(state: FlatBoundary) -> _core.FlatState:
    """Core :class:`FlatState` (snap and yaw acceleration zero) from a scenario boundary."""
    s = _core.FlatState()
    s.position = np.asarray(state.position, dtype=float)
    s.velocity = np.asarray(state.velocity, dtype=float)
    s.acceleration = np.asarray(state.acceleration, dtype=float)
    s.jerk = np.asarray(state.jerk, dtype=float)
    s.yaw = state.yaw
    s.yaw_rate = state.yaw_rate
    return s


def target_from_spec(spec: TargetSpec) -> _core.TargetSpec:
    """Core :class:`TargetSpec` from a scenario's target (or a task's carrier)."""
    target = _core.TargetSpec()
    target.position = np.asarray(spec.position, dtype=float)
    target.velocity = np.asarray(spec.velocity, dtype=float)
    target.timing = _core.TargetTiming.fixed if spec.timing == "fixed" else _core.TargetTiming.free
    target.reference_time = spec.time
    target.window_start, target.window_end = spec.window
    return target


def task_problem(scenario: Scenario, index: int, start: FlatBoundary, start_time: float) -> _core.GraspProblem:
    """The :class:`GraspProblem` of task ``index`` flown from ``start`` at ``start_time`` (validated)."""
    task = scenario.tasks[index]
    problem = _core.GraspProblem()
    problem.vehicle = vehicle_from_dict(scenario.vehicle)
    problem.gripper = gripper_from_dict(scenario.gripper)
    problem.start = flat_state_from_boundary(start)
    problem.start_time = start_time
    problem.goal = flat_state_from_boundary(task.goal)
    problem.target = target_from_spec(task.target)
    problem.action = _core.GripperAction.release if task.action == "release" else _core.GripperAction.grasp
    problem.limits = limits_from_dict(scenario.limits)
    problem.validate()
    return problem


def _apply_search_settings(settings, options: _core.PlannerOptions) -> None:
    """Copy the planner block's search keys that are set onto the core options."""
    if settings.local_algorithm is not None:
        options.local_algorithm = _core.local_algorithm_from_string(settings.local_algorithm)
    if settings.global_strategy is not None:
        options.global_strategy = _core.global_strategy_from_string(settings.global_strategy)
    for key in ("global_max_evaluations", "global_time_budget_s", "polish_extra_control_points",
                "polish_extra_yaw_control_points", "polish_max_rotor_acceleration",
                "polish_max_end_angular_acceleration_jump", "polish_bounded_extra_control_points", "seed"):
        value = getattr(settings, key)
        if value is not None:
            setattr(options, key, value)
    shape_search = getattr(settings, "transfer_shape_search", None)
    if shape_search is not None:
        options.transfer.shape_search = getattr(_core.TransferShapeSearch, shape_search)


def planner_options(scenario: Scenario) -> _core.PlannerOptions:
    """The :class:`PlannerOptions` of the scenario's ``planner`` block (validated)."""
    options = _core.PlannerOptions()
    options.maneuvers = [_core.maneuver_kind_from_string(name) for name in scenario.planner.maneuvers]
    options.max_evaluations = scenario.planner.max_evaluations
    options.rotor_speed_margin = scenario.planner.rotor_speed_margin
    _apply_search_settings(scenario.planner, options)
    guess = _core.ManeuverGuess()
    g = scenario.planner.initial_guess
    guess.zeta_g, guess.xi_g, guess.xi_dot_g, guess.grasp_duration = g.zeta_g, g.xi_g, g.xi_dot_g, g.grasp_duration
    options.initial_guess = guess
    options.validate()
    return options


def problem_from_scenario(scenario: Scenario) -> Tuple[_core.GraspProblem, _core.PlannerOptions]:
    """The :class:`GraspProblem` and :class:`PlannerOptions` a scenario describes.

    For a mission this is the first task's problem; the later tasks start where the
    earlier plans end, so they are built while planning (:func:`aerograsp.mission.plan_mission`).
    """
    return task_problem(scenario, 0, scenario.start, scenario.start_time), planner_options(scenario)


def plan(scenario: "Scenario | str", progress: Optional[ProgressCallback] = None) -> _core.PlanResult:
    """Plan a scenario (a :class:`Scenario` or a path to a scenario file) with Algorithm 1.

    Returns the core :class:`PlanResult`; an infeasible request is a result with
    ``feasible == False`` and a ``reason``, bad input raises :class:`InvalidParameterError`.
    """
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    if scenario.is_mission:  # later tasks depend on earlier plans: planning only the first would mislead
        raise _core.InvalidParameterError("tasks: a mission is planned with aerograsp.mission.plan_mission", "tasks")
    problem, options = problem_from_scenario(scenario)
    if progress is not None:
        options.progress = progress
    return _core.plan_grasp(problem, options)


def sample(result: _core.PlanResult, scenario: Scenario, rate: Optional[float] = None) -> dict:
    """Every trajectory.csv column of a feasible plan, as arrays (see :func:`aerograsp.sample_plan`)."""
    if not result.feasible:
        raise _core.InfeasibleError(result.reason)
    problem, _ = problem_from_scenario(scenario)
    rate = scenario.planner.sample_rate if rate is None else rate
    samples = _core.sample_plan(result.plan, problem.vehicle, problem.gripper, rate)
    for name, values in samples.items():
        if np.issubdtype(np.asarray(values).dtype, np.floating) and not np.all(np.isfinite(values)):
            raise _core.AerograspError(f"internal error: non-finite values in sampled column {name!r}")
    return samples


__all__ = ["plan", "sample", "problem_from_scenario", "task_problem", "planner_options", "target_from_spec",
           "vehicle_from_dict", "gripper_from_dict", "flat_state_from_boundary"]
