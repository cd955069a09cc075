"""The ``aerograsp`` command line.

Exit codes (docs/cli.md): 0 success, 2 bad input (one line ``error: <field>: ...``),
3 infeasible request (one line ``infeasible: <reason>``), 1 anything else (a bug).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import List, Optional

from .. import _core, io, planning
from ..scenario import checked_sample_rate, load_scenario

EXIT_OK, EXIT_BUG, EXIT_BAD_INPUT, EXIT_INFEASIBLE = 0, 1, 2, 3


class _Progress:
    """A tqdm bar over the objective evaluations of every maneuver case (stderr)."""

    def __init__(self, enabled: bool, cases: int, per_case: int) -> None:
        self._bar = None
        self._last = 0
        if enabled:
            from tqdm import tqdm

            self._bar = tqdm(total=cases * per_case, desc="planning", unit="eval", file=sys.stderr, leave=False)

    def __call__(self, p: _core.PlannerProgress) -> None:
        if self._bar is None:
            return
        done = p.case_index * p.max_evaluations + min(p.evaluations, p.max_evaluations)
        self._bar.update(max(done - self._last, 0))
        self._last = max(done, self._last)
        best = "-" if p.best_total_time == float("inf") else f"{p.best_total_time:.3f} s"
        self._bar.set_postfix_str(f"{_core.to_string(p.kind)} best {best}", refresh=False)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


def _cmd_plan(args: argparse.Namespace) -> int:
    scenario = load_scenario(args.scenario)
    if args.sample_rate is not None:
        scenario.planner.sample_rate = checked_sample_rate(args.sample_rate, "--sample-rate")
    outdir = Path(args.output)
    try:
        outdir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise _core.InvalidParameterError(f"--output: cannot create {outdir}: {exc.strerror}", "--output") from None
    if args.figure:
        _require_matplotlib()
    if scenario.is_mission:  # tasks: planned one after the other (aerograsp.cli.mission_cli)
        from . import mission_cli

        return mission_cli.plan_command(scenario, outdir, args.quiet, not args.quiet and sys.stderr.isatty() or args.progress,
                                        figure=args.figure)
    progress = _Progress(not args.quiet and sys.stderr.isatty() or args.progress, len(scenario.planner.maneuvers),
                         scenario.planner.max_evaluations)
    try:
        result = planning.plan(scenario, progress=progress)
    finally:
        progress.close()
    samples = planning.sample(result, scenario) if result.feasible else None
    io.write_plan_json(outdir / "plan.json", io.plan_summary(scenario, result, samples))
    if samples is None:
        print(f"infeasible: {result.reason}", file=sys.stderr)
        return EXIT_INFEASIBLE
    io.write_trajectory_csv(outdir / "trajectory.csv", samples)
    p = result.plan
    line = (f"{_core.to_string(result.kind)}: total {p.total_time:.3f} s "
            f"(transfer in {p.transfer_in_duration:.3f} s, grasp {p.grasp_duration:.3f} s, "
            f"transfer out {p.transfer_out_duration:.3f} s)")
    if args.figure:
        from ..plots.plan_plots import write_plan_figure

        write_plan_figure(outdir / "fig_plan.png", samples, scenario, f"{scenario.name or 'plan'}: {line}")
    if not args.quiet:
        print(f"{line}, solved in {result.solve_time_s:.2f} s -> {outdir}")
    return EXIT_OK


def _require_matplotlib() -> None:
    # An optional dependency: say so before planning rather than fail after it.
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise _core.InvalidParameterError("--figure: matplotlib is not installed (pip install matplotlib)",
                                          "--figure") from None


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="aerograsp",
        description="Minimum-time planning for a quadrotor grasping a moving target "
                    "(Spica et al., IROS 2012). SI units, world frame z up.",
        epilog="Exit codes: 0 ok, 2 bad input, 3 infeasible request, 1 internal error.")
    parser.add_argument("--version", action="version", version=f"aerograsp {_core.__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

    plan = sub.add_parser("plan", help="plan a scenario file and write trajectory.csv and plan.json",
                          description="Plan a scenario (YAML or JSON; keys: docs/scenario-format.md) with Algorithm 1 "
                                      "over its maneuver classes and write OUTDIR/trajectory.csv and "
                                      "OUTDIR/plan.json. An infeasible request exits with code 3 and still "
                                      "writes plan.json with the reason.")
    plan.add_argument("scenario", help="scenario file (.yaml, .yml or .json)")
    plan.add_argument("-o", "--output", required=True, metavar="OUTDIR", help="output directory (created if missing)")
    plan.add_argument("-q", "--quiet", action="store_true", help="no progress bar and no summary line")
    plan.add_argument("--progress", action="store_true", help="show the progress bar even when stderr is not a terminal")
    plan.add_argument("--sample-rate", type=float, metavar="HZ",
                      help="sample rate of trajectory.csv, Hz (default: the scenario's planner.sample_rate, 200)")
    plan.add_argument("--figure", action="store_true",
                      help="also draw OUTDIR/fig_plan.png: the paths of the body, the gripper and the target, "
                           "and the rotor speeds against their bounds")
    plan.set_defaults(handler=_cmd_plan)
    _register_mavlink_tools(sub)
    _register_simulation(sub)
    _register_sweep(sub)
    return parser


def _register_mavlink_tools(sub: "argparse._SubParsersAction") -> None:
    """export, fly, sitl (aerograsp.mavlink); their modules load pymavlink only when run."""
    from ..mavlink.flight import fly
    from ..mavlink.setpoints import export
    from ..mavlink.testvehicle import sitl

    for tool in (export, fly, sitl):
        tool.register(sub)


def _register_simulation(sub: "argparse._SubParsersAction") -> None:
    """simulate (aerograsp.cli.simulate_cli)."""
    from . import simulate_cli

    simulate_cli.register(sub)


def _register_sweep(sub: "argparse._SubParsersAction") -> None:
    """sweep (aerograsp.sweep.cli)."""
    from ..sweep import cli as sweep_cli

    sweep_cli.register(sub)


def main(argv: Optional[List[str]] = None) -> int:
    """Entry point of the ``aerograsp`` console script; returns the exit code."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: usage errors exit 2 already, --help/--version 0
        return int(exc.code or 0)
    try:
        return args.handler(args)
    except (_core.InvalidParameterError, _core.SingularConfigurationError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except _core.InfeasibleError as exc:
        print(f"infeasible: {exc}", file=sys.stderr)
        return EXIT_INFEASIBLE
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130
