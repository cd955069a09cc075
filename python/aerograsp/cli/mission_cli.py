"""``aerograsp plan`` of a mission scenario (``tasks:``): plan every task, write the files.

cli.py hands a mission here; a single-target scenario keeps its own, unchanged path.
"""
from __future__ import annotations

import sys
from pathlib import Path

from .. import _core, io
from ..mission import MissionPlan, plan_mission, sample_mission
from ..planning import gripper_from_dict, vehicle_from_dict
from .progress import MissionPlanningBar
from ..scenario import Scenario

EXIT_OK, EXIT_INFEASIBLE = 0, 3


def plan_with_bar(scenario: Scenario, show_progress: bool) -> MissionPlan:
    """:func:`aerograsp.mission.plan_mission` with a progress bar over every task's evaluations."""
    bar = MissionPlanningBar(show_progress, len(scenario.tasks), len(scenario.planner.maneuvers),
                             scenario.planner.max_evaluations)
    try:
        return plan_mission(scenario, progress=bar)
    finally:
        bar.close()


def _summary_line(mission: MissionPlan) -> str:
    tasks = ", ".join(f"{t.action} {_core.to_string(t.result.kind)} at {t.result.plan.grasp_start_time:.3f} s"
                      for t in mission.tasks)
    return f"{mission.task_count} tasks: total {mission.total_time:.3f} s ({tasks}), solved in {mission.solve_time_s:.2f} s"


def plan_command(scenario: Scenario, outdir: Path, quiet: bool, show_progress: bool, figure: bool = False) -> int:
    """Plan a mission into ``outdir`` (plan.json always, trajectory.csv when feasible, and
    fig_plan.png with ``figure``); the exit code."""
    mission = plan_with_bar(scenario, show_progress)
    samples = None
    if mission.feasible:
        samples = sample_mission(mission, vehicle_from_dict(scenario.vehicle), gripper_from_dict(scenario.gripper),
                                 scenario.planner.sample_rate)
    io.write_plan_json(outdir / "plan.json", io.mission_summary(scenario, mission, samples))
    if samples is None:
        print(f"infeasible: {mission.reason}", file=sys.stderr)
        return EXIT_INFEASIBLE
    io.write_trajectory_csv(outdir / "trajectory.csv", samples)
    if figure:
        from ..plots.plan_plots import write_plan_figure

        write_plan_figure(outdir / "fig_plan.png", samples, scenario,
                          f"{scenario.name or 'mission'}: {mission.task_count} tasks, {mission.total_time:.3f} s")
    if not quiet:
        print(f"{_summary_line(mission)} -> {outdir}")
    return EXIT_OK
