"""``aerograsp simulate``: plan (or rebuild a plan), fly it in closed loop, write files and figures.

Exit codes: 0 the simulation ran (``success`` in simulation.json says whether every grasp
and release held; a failed grasp is a result, not an error), 4 the same but a grasp or
release failed and ``--require-success`` was given, 2 bad input, 3 infeasible plan, 1 a bug.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Tuple

from .. import _core, io, plots
from .help_format import ParagraphHelpFormatter
from .._fields import integer
from ..mission import MissionPlan, rebuild_mission, sample_mission
from .mission_cli import plan_with_bar
from ..io.plan_files import load_plan_dir
from ..planning import gripper_from_dict, vehicle_from_dict
from .progress import StageBar
from ..scenario import MAX_ROTOR_SPEED_MARGIN, Scenario, load_scenario
from ..io.simulation_files import simulation_summary, write_simulation_csv, write_simulation_json
from ..simulation_settings import (ALLOCATION_MODES, MAX_SEED, SimulationSettings, settings_document, to_core,
                                  validate)

EXIT_OK, EXIT_INFEASIBLE, EXIT_GRASP_FAILED = 0, 3, 4

#: Command-line overrides of the scenario's simulation block: flag, settings attribute, type, help.
OVERRIDES: Tuple[Tuple[str, str, Callable[[str], Any], str, str], ...] = (
    ("--mass-scale", "mass_scale", float, "X", "true mass / nominal mass (model mismatch), > 0"),
    ("--inertia-scale", "inertia_scale", float, "X", "true inertia / nominal inertia, > 0"),
    ("--motor-lag", "motor_time_constant", float, "S", "first-order rotor time constant, s (0: none)"),
    ("--seed", "seed", int, "N", f"seed of the sensor noise, integer in [0, {MAX_SEED}]"),
    ("--payload-mass", "payload_mass", float, "KG", "mass carried after a grasp (dropped at a release), kg"),
    ("--physics-rate", "physics_rate", float, "HZ", "RK4 integration rate, Hz, >= 500"),
    ("--control-rate", "control_rate", float, "HZ", "controller rate, Hz, <= the physics rate"),
    ("--record-rate", "record_rate", float, "HZ", "rate of simulation.csv, Hz, <= the control rate"),
    ("--hold-time", "hold_time", float, "S", "s flown on the final hover setpoint after the plan ends"),
)


def _apply_overrides(settings: SimulationSettings, args: argparse.Namespace) -> SimulationSettings:
    """The scenario's settings with the flags laid over them; a bad value names its flag."""
    settings = settings.copy()
    flag_of: Dict[str, str] = {}
    for flag, attribute, _, _, _ in OVERRIDES:
        value = getattr(args, attribute)
        if value is not None:
            if attribute == "seed":
                integer(value, flag, minimum=0, maximum=MAX_SEED)
            setattr(settings, attribute, value)
            flag_of[f"simulation.{attribute}"] = flag
    if args.noise:
        settings.sensor_noise = True
    _apply_controller_overrides(settings, args, flag_of)
    try:
        validate(settings)
    except _core.InvalidParameterError as exc:
        flag = flag_of.get(exc.field)
        if flag is None:
            raise
        message = str(exc).split(": ", 1)[-1]
        raise _core.InvalidParameterError(f"{flag}: {message}", flag) from None
    return settings


def _apply_controller_overrides(settings: SimulationSettings, args: argparse.Namespace,
                                flag_of: Dict[str, str]) -> None:
    """--drag, --allocation, --no-anti-windup and the feed-forward flags (after the others:
    --feed-forward copies the true drag and motor lag as they stand then)."""
    if args.drag is not None:
        settings.drag = [float(x) for x in args.drag]
        flag_of["simulation.drag"] = "--drag"
    if args.allocation is not None:
        settings.allocation = args.allocation
    if args.no_anti_windup:
        settings.anti_windup = False
    if args.feed_forward:
        settings.feed_forward.drag = list(settings.drag)
        settings.feed_forward.motor_time_constant = settings.motor_time_constant
    if args.ff_drag is not None:
        settings.feed_forward.drag = [float(x) for x in args.ff_drag]
        flag_of["controller.drag"] = "--ff-drag"
    if args.ff_motor_lag is not None:
        settings.feed_forward.motor_time_constant = args.ff_motor_lag
        flag_of["controller.motor_time_constant"] = "--ff-motor-lag"


def _apply_margin(scenario: Scenario, margin: Optional[float]) -> None:
    if margin is None:
        return
    if not 0.0 <= margin <= MAX_ROTOR_SPEED_MARGIN:  # also refuses NaN
        raise _core.InvalidParameterError(
            f"--rotor-speed-margin: must be in [0, {MAX_ROTOR_SPEED_MARGIN}], got {margin!r}", "--rotor-speed-margin")
    scenario.planner.rotor_speed_margin = margin


def _make_outdir(path: str) -> Path:
    outdir = Path(path)
    try:
        outdir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise _core.InvalidParameterError(f"--output: cannot create {outdir}: {exc.strerror}", "--output") from None
    return outdir


def _obtain_mission(scenario: Scenario, plan_dir: Optional[str], show_progress: bool) -> Tuple[MissionPlan, str]:
    """The mission to fly and where it came from ("planned" or the plan directory)."""
    if plan_dir is None:
        return plan_with_bar(scenario, show_progress), "planned"
    files = load_plan_dir(plan_dir)
    return rebuild_mission(scenario, files.summary), str(files.directory)


def _write_plan(outdir: Path, scenario: Scenario, mission: MissionPlan) -> None:
    """The plan flown, as `aerograsp plan` writes it: OUTDIR is itself a PLAN_DIR for --plan.
    An infeasible mission gets its plan.json (with the reason) and no trajectory.csv."""
    samples = None
    if mission.feasible:
        vehicle, gripper = vehicle_from_dict(scenario.vehicle), gripper_from_dict(scenario.gripper)
        samples = sample_mission(mission, vehicle, gripper, scenario.planner.sample_rate)
    if scenario.is_mission:
        summary = io.mission_summary(scenario, mission, samples)
    else:
        summary = io.plan_summary(scenario, mission.tasks[0].result, samples)
    io.write_plan_json(outdir / "plan.json", summary)
    if samples is not None:
        io.write_trajectory_csv(outdir / "trajectory.csv", samples)


def summary_line(result: _core.SimulationResult) -> str:
    """One line: overall success, each grasp's errors, tracking error and saturation."""
    events = "; ".join(
        f"task {e.task} {'release' if e.action == _core.GripperAction.release else 'grasp'} "
        f"{'ok' if e.success else 'FAILED'} ({1000 * e.max_position_error:.2f} mm, "
        f"{1000 * e.max_velocity_error:.1f} mm/s)" for e in result.grasps)
    ground = ("" if result.ground_contact_time is None
              else f"; the vehicle touched the ground at t = {result.ground_contact_time:.3f} s")
    return (f"simulation {'succeeded' if result.success else 'FAILED'}: {events}{ground}; max tracking error "
            f"{1000 * result.max_tracking_error:.1f} mm, {result.saturation_time:.3f} s in rotor saturation")


def _simulate(scenario: Scenario, settings: SimulationSettings, mission: MissionPlan) -> _core.SimulationResult:
    vehicle, gripper = vehicle_from_dict(scenario.vehicle), gripper_from_dict(scenario.gripper)
    options = to_core(settings, vehicle, ground=scenario.limits["ground"])  # the plan's ground is the flight's
    return _core.simulate_mission(mission.plans, vehicle, gripper, options)


def _write_outputs(outdir: Path, scenario: Scenario, settings: SimulationSettings, mission: MissionPlan,
                   result: _core.SimulationResult, source: str) -> None:
    vehicle = vehicle_from_dict(scenario.vehicle)
    write_simulation_csv(outdir / "simulation.csv", result.record, mission.end_time)
    write_simulation_json(outdir / "simulation.json", simulation_summary(
        scenario.name, result, mission, source, scenario.planner.rotor_speed_margin,
        settings_document(settings, vehicle)))


def _require_matplotlib() -> None:
    # An optional dependency: say so before simulating rather than crash after it.
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise _core.InvalidParameterError("figures: matplotlib is not installed (pip install matplotlib, "
                                          "or pass --no-figures)", "figures") from None


def _write_figures(outdir: Path, scenario: Scenario, mission: MissionPlan, result: _core.SimulationResult) -> List[Path]:
    flight = plots.flight_from_record(result.record, mission, gripper_from_dict(scenario.gripper),
                                      vehicle_from_dict(scenario.vehicle), ground=scenario.limits["ground"])
    return plots.write_figures(outdir, flight)


def run(args: argparse.Namespace) -> int:
    """The ``simulate`` subcommand; returns the exit code."""
    scenario = load_scenario(args.scenario)
    _apply_margin(scenario, args.rotor_speed_margin)
    settings = _apply_overrides(scenario.simulation, args)
    if not args.no_figures:
        _require_matplotlib()
    outdir = _make_outdir(args.output)
    show = (not args.quiet and sys.stderr.isatty()) or args.progress
    mission, source = _obtain_mission(scenario, args.plan, show)
    if not mission.feasible:  # only a fresh plan can be infeasible: a rebuilt one was checked
        _write_plan(outdir, scenario, mission)
        print(f"infeasible: {mission.reason}", file=sys.stderr)
        return EXIT_INFEASIBLE
    bar = StageBar(show, 3 if args.no_figures else 4, "simulating")
    try:
        bar.start("plan files")
        _write_plan(outdir, scenario, mission)
        bar.advance()
        bar.start("closed loop")
        result = _simulate(scenario, settings, mission)
        bar.advance()
        bar.start("simulation.csv/json")
        _write_outputs(outdir, scenario, settings, mission, result, source)
        bar.advance()
        if not args.no_figures:
            bar.start("figures")
            _write_figures(outdir, scenario, mission, result)
            bar.advance()
    finally:
        bar.close()
    if not args.quiet:
        print(f"{summary_line(result)} -> {outdir}")
    return EXIT_GRASP_FAILED if args.require_success and not result.success else EXIT_OK


DESCRIPTION = """\
Fly a scenario's plan in a closed-loop physical simulation: the geometric SE(3) controller
(flatness feed-forward, integral action) tracks the plan on a rigid-body quadrotor (RK4)
with saturated rotors and, as the scenario's `simulation` block or the flags below say,
motor lag, mass/inertia mismatch, sensor noise and a wind gust. The gripper closes over
T_g^min from each planned grasp start; a grasp (or release) succeeds when O_G stays within
the capture tolerances of the target for the whole closure.

The plan is made with Algorithm 1 (every task of a mission in order), or rebuilt exactly
from PLAN_DIR's plan.json (--plan) with the scenario's settings; its total time must then
match plan.json's to 1e-9 s. OUTDIR receives plan.json and trajectory.csv (the plan flown,
usable as --plan), simulation.csv, simulation.json and the figures fig_*.png."""

EPILOG = """\
exit codes: 0 the simulation ran -- a failed grasp is a result, reported in simulation.json
(success false) and on the summary line, not an error; 4 a grasp or release failed and
--require-success was given; 2 bad input (one line "error: <field>: ..."); 3 infeasible
plan ("infeasible: <reason>"); 1 internal error."""


def register(subparsers: "argparse._SubParsersAction") -> None:
    """Add the ``simulate`` subcommand to the ``aerograsp`` parser."""
    p = subparsers.add_parser("simulate", help="fly a scenario's plan in closed-loop simulation, write files and figures",
                              description=DESCRIPTION, epilog=EPILOG,
                              formatter_class=ParagraphHelpFormatter)
    p.add_argument("scenario", help="scenario file (.yaml, .yml or .json)")
    p.add_argument("-o", "--output", required=True, metavar="OUTDIR", help="output directory (created if missing)")
    p.add_argument("--plan", metavar="PLAN_DIR", help="fly the plan of PLAN_DIR/plan.json (from `aerograsp plan` "
                                                      "or `aerograsp simulate` of the same scenario) instead of planning")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar and no summary line")
    p.add_argument("--progress", action="store_true", help="show the progress bar even when stderr is not a terminal")
    p.add_argument("--require-success", action="store_true", help="exit with code 4 when a grasp or release fails")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.add_argument("--noise", action="store_true", help="add sensor noise (levels of simulation.noise)")
    p.add_argument("--rotor-speed-margin", type=float, metavar="M",
                   help=f"plan with this fraction of the rotor-speed range kept for feedback, in "
                        f"[0, {MAX_ROTOR_SPEED_MARGIN}] (default: planner.rotor_speed_margin)")
    for flag, attribute, kind, metavar, text in OVERRIDES:
        p.add_argument(flag, dest=attribute, type=kind, metavar=metavar,
                       help=f"{text} (default: simulation.{attribute})")
    p.add_argument("--drag", type=float, nargs=3, metavar=("DX", "DY", "DZ"),
                   help="the true vehicle's linear rotor drag along the body axes, 1/s, >= 0 (default: simulation.drag)")
    p.add_argument("--allocation", choices=ALLOCATION_MODES,
                   help="how the controller allocates at the rotor limits (default: simulation.allocation)")
    p.add_argument("--no-anti-windup", action="store_true",
                   help="keep integrating the position error while the rotors are saturated")
    p.add_argument("--feed-forward", action="store_true",
                   help="feed-forward of the true drag and motor lag (as the scenario and the flags set them)")
    p.add_argument("--ff-drag", type=float, nargs=3, metavar=("DX", "DY", "DZ"),
                   help="drag coefficients the feed-forward assumes, 1/s (default: simulation.feed_forward.drag)")
    p.add_argument("--ff-motor-lag", type=float, metavar="S",
                   help="rotor time constant the feed-forward leads by, s "
                        "(default: simulation.feed_forward.motor_time_constant)")
    p.set_defaults(handler=run)


__all__ = ["register", "run", "summary_line", "OVERRIDES"]
