"""``aerograsp export``: a plan's setpoints in NED, as CSV or as a MAVLink telemetry log.

The file formats are those of :mod:`.setpoint_files`. Without ``--rate`` the rows are the
plan's own samples; with it, the plan is resampled on ``t_start, t_start + 1/rate, ...``
(plus ``t_end``) by Hermite interpolation of its rows (:mod:`.resample`: position from
p, v, a; velocity from v, a, j; acceleration from a, j, s; yaw from psi, psi', psi''). The
plan passes the feasibility gate (:mod:`.gate`) first. ``mavutil.mavlink_connection(FILE)``,
MAVProxy and MAVExplorer read the tlog.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from ... import _core
from ...io.plan_files import load_plan_dir
from ..errors import MavlinkToolError
from ..options import add_setpoint_options, checked_rate, encoder_from, origin_from
from . import gate


def _output_path(text: str) -> Path:
    path = Path(text)
    if not path.parent.is_dir():
        raise _core.InvalidParameterError(f"--output: directory {path.parent} does not exist", "--output")
    return path


def run(args: argparse.Namespace) -> int:
    """The ``export`` command handler; returns the exit code."""
    # Imported here, not at the top: pymavlink is only loaded when a tool that needs it runs.
    from .setpoint_files import setpoint_table, write_setpoint_csv, write_setpoint_tlog
    from .trajectory import PlanTrajectory

    rate = checked_rate(args.rate, "--rate")
    origin, encoder = origin_from(args), encoder_from(args)
    log_start = time.time() if args.log_start is None else args.log_start
    if not log_start >= 0.0:
        raise _core.InvalidParameterError(f"--log-start: must be >= 0 (Unix seconds), got {log_start!r}", "--log-start")
    output = _output_path(args.output)
    plan = load_plan_dir(args.plan_dir)
    try:
        gate.check_plan(plan)
    except MavlinkToolError as exc:
        print(f"{exc.prefix}: plan refused: {exc}", file=sys.stderr)
        return exc.exit_code
    table = setpoint_table(PlanTrajectory(plan), rate, origin)
    if args.format == "csv":
        write_setpoint_csv(output, table)
    else:
        write_setpoint_tlog(output, table, encoder, log_start)
    if not args.quiet:
        how = "the plan's samples" if rate is None else f"{rate:g} Hz"
        print(f"{len(table['t'])} setpoints ({args.format}, {how}) -> {output}", file=sys.stderr)
    return 0


def register(subparsers: "argparse._SubParsersAction") -> None:
    """Add the ``export`` subcommand to the ``aerograsp`` parser."""
    p = subparsers.add_parser(
        "export", help="write a plan's NED setpoints as CSV or as a MAVLink .tlog",
        description="Export PLAN_DIR (from `aerograsp plan`) as local-NED setpoints: a CSV "
                    "(t, x, y, z, vx, vy, vz, afx, afy, afz, yaw, yaw_rate) or a MAVLink telemetry log of "
                    "SET_POSITION_TARGET_LOCAL_NED messages (MAV_FRAME_LOCAL_NED, position + velocity + "
                    "acceleration + yaw, time_boot_ms from the plan's start). The plan must pass the "
                    "feasibility gate.",
        epilog="Exit codes: 0 ok, 2 bad input (options, malformed or non-finite plan), 3 plan refused by the "
               "feasibility gate, 1 internal error.")
    p.add_argument("plan_dir", metavar="PLAN_DIR", help="directory holding trajectory.csv and plan.json")
    p.add_argument("--format", choices=["csv", "tlog"], required=True, help="output format")
    p.add_argument("-o", "--output", required=True, metavar="FILE", help="output file")
    p.add_argument("--rate", type=float, metavar="HZ",
                   help="resample at this rate (Hz, <= 1000) by Hermite interpolation of the plan's rows "
                        "(default: the plan's own rows)")
    p.add_argument("--log-start", type=float, metavar="UNIX_S",
                   help="tlog only: Unix time (s) of the first message (default: now)")
    p.add_argument("-q", "--quiet", action="store_true", help="no summary line")
    add_setpoint_options(p)
    p.set_defaults(handler=run)


__all__ = ["register", "run"]
