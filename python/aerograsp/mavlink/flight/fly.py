"""``aerograsp fly``: fly a plan on an ArduPilot Copter or PX4 vehicle over MAVLink.

The plan passes the feasibility gate (:mod:`aerograsp.mavlink.setpoints.gate`) before any connection is opened, so a
refused plan never sends a byte. Then :class:`~aerograsp.mavlink.flight.sequence.Flight` runs the
sequence (connect, prepare, approach, settle, stream, hold), and the flown track and its
summary are written to ``OUTDIR/flight.csv`` and ``OUTDIR/flight.json`` (also after an abort).

Exit codes: 0 flown; 2 bad input (options, malformed or non-finite plan, wrong autopilot);
3 plan refused by the feasibility gate; 4 link lost (no heartbeat at start, or silence in
flight); 5 vehicle abort (a command refused, start not reached, commanded mode left);
130 interrupted (Ctrl-C, after asking for a hold).
"""
from __future__ import annotations

import argparse
import math
import sys
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING
from ... import _core
from ...io.plan_files import load_plan_dir
from ..errors import EXIT_LINK_LOST, EXIT_REFUSED, EXIT_VEHICLE_ABORT, MavlinkToolError
from ..options import add_setpoint_options, checked_rate, encoder_from, in_range, positive
from ..setpoints import gate

if TYPE_CHECKING:  # annotations only: importing flight loads pymavlink
    from ..autopilot.profiles import AutopilotProfile
    from .attitude_loop import LoopGains
    from .corrections.drag import DragModel
    from .sequence import FlyConfig

AUTOPILOTS = ("ardupilot", "px4")  # the keys of autopilot.PROFILES
CONTROLS = ("position", "attitude")  # FlyConfig.control
#: The control path of each autopilot when --control is not given (measured: docs/flying-ardupilot.md).
DEFAULT_CONTROL = {"ardupilot": "attitude", "px4": "position"}

EPILOG = (f"Exit codes: 0 flown, 2 bad input, {EXIT_REFUSED} plan refused by the feasibility gate (nothing is "
          f"sent), {EXIT_LINK_LOST} link lost (no heartbeat, or nothing heard for --link-timeout s), "
          f"{EXIT_VEHICLE_ABORT} vehicle abort (command refused, start not reached, mode left), "
          "1 internal error, 130 interrupted.")


def config_from(args: argparse.Namespace, profile: "AutopilotProfile | None" = None) -> "FlyConfig":
    """The FlyConfig of the options (each checked > 0); unset settle options and
    ``--start-correction auto`` take ``profile``'s defaults."""
    names = {"rate": "--rate", "speedup": "--speedup", "telemetry_rate": "--telemetry-rate",
             "approach_speed": "--approach-speed", "settle_tolerance": "--settle-tolerance",
             "settle_speed": "--settle-speed",
             "settle_time": "--settle-time", "settle_timeout": "--settle-timeout", "hold_time": "--hold-time",
             "heartbeat_wait": "--heartbeat-timeout", "arm_timeout": "--arm-timeout"}
    from .sequence import FlyConfig
    from ..options import origin_from

    values = {key: positive(getattr(args, key), option) for key, option in names.items()}
    for key in ("rate", "telemetry_rate"):
        checked_rate(values[key], names[key])
    for key in ("settle_tolerance", "settle_speed"):
        if values[key] is None:
            values[key] = getattr(profile, key) if profile is not None else getattr(FlyConfig, key)
    choice = getattr(args, "start_correction", "auto")
    values["lead"] = in_range(args.lead, "--lead", 0.0, 0.5, "s")
    accel_lead = getattr(args, "accel_lead", None)
    if accel_lead is None:
        accel_lead = profile.accel_lead if profile is not None else 0.0
    values["accel_lead"] = in_range(accel_lead, "--accel-lead", 0.0, 0.5, "s")
    tilt = getattr(args, "drag_tilt", "auto")
    values["drag_tilt"] = tilt == "on" or (tilt == "auto" and profile is not None and profile.drag_tilt)
    values["start_correction"] = (choice == "on" or (choice == "auto" and profile is not None
                                                     and profile.start_correction))
    if values["rate"] <= 2.0:  # PX4 leaves OFFBOARD below 2 Hz; no autopilot flies a plan well that slowly
        raise _core.InvalidParameterError(f"--rate: must be > 2 Hz, got {args.rate:g}", "--rate")
    control = args.control if args.control is not None else DEFAULT_CONTROL.get(args.autopilot, "position")
    if control not in CONTROLS:
        raise _core.InvalidParameterError(f"--control: must be one of {', '.join(CONTROLS)}, got {args.control!r}",
                                          "--control")
    values.update(_external_from(args, profile))
    values["reanchor"] = reanchor_from(args, control, values["lead"])
    values["closure_loop"] = closure_loop_from(args, profile, control)
    if getattr(args, "airframe_rate_gains", False):
        if profile is None or profile.airframe_table is None:
            raise _core.InvalidParameterError("--airframe-rate-gains: only with --autopilot px4 (PX4's SIH airframe)",
                                              "--airframe-rate-gains")
        if control != "position":  # the gains were measured under PX4's own attitude loop
            raise _core.InvalidParameterError(f"--airframe-rate-gains: only with --control position, got {control}",
                                              "--airframe-rate-gains")
    return FlyConfig(origin=origin_from(args), configure_autopilot=bool(args.configure_autopilot),
                     airframe_rate_gains=bool(getattr(args, "airframe_rate_gains", False)), control=control, **values)


def reanchor_from(args: argparse.Namespace, control: str, lead: float):
    """The ReanchorSchedule of --reanchor and its options (None: off), each checked; the
    options refused by name without --reanchor, with --lead, or on the attitude path."""
    from .corrections.reanchoring import ReanchorSchedule

    choice = getattr(args, "reanchor", "auto") or "auto"
    extras = {"--reanchor-every": getattr(args, "reanchor_every", None),
              "--reanchor-until": getattr(args, "reanchor_until", None),
              "--reanchor-state": getattr(args, "reanchor_state", None),
              "--reanchor-max-acceleration": getattr(args, "reanchor_max_acceleration", None)}
    if choice in ("auto", "off"):  # auto: no autopilot re-anchors by default (measured: docs/flying-px4.md section 18)
        before = None
    else:
        try:
            before = float(choice)
        except ValueError:
            raise _core.InvalidParameterError(f"--reanchor: expected auto, off or seconds before the closure, "
                                              f"got {choice!r}", "--reanchor") from None
    if before is None:
        given = [name for name, value in extras.items() if value is not None]
        if given:
            raise _core.InvalidParameterError(f"{given[0]}: only with --reanchor S", given[0])
        return None
    if control != "position":  # the attitude loop closes its own loop on the measured state
        raise _core.InvalidParameterError(f"--reanchor: only with --control position, got {control}", "--reanchor")
    if lead > 0.0:  # the setpoint would be anchored at the plan's time, then sent --lead s ahead
        raise _core.InvalidParameterError("--reanchor: not with --lead (the anchor is the measured state now, "
                                          "--lead sends the plan ahead of time)", "--reanchor")
    state = extras["--reanchor-state"] or "position+velocity"
    if state not in ("position+velocity", "position"):
        raise _core.InvalidParameterError(f"--reanchor-state: must be position+velocity or position, got {state!r}",
                                          "--reanchor-state")
    every = extras["--reanchor-every"]
    accel = extras["--reanchor-max-acceleration"]
    return ReanchorSchedule.checked(before, 0.0 if every is None else float(every),
                                    extras["--reanchor-until"] or "closure-start", state == "position+velocity",
                                    3.0 if accel is None else float(accel))


def _numbers(text: str, count: int, option: str, what: str) -> "list[float]":
    """``count`` comma-separated finite numbers, or InvalidParameterError naming ``option``."""
    try:
        values = [float(x) for x in text.split(",")]
    except ValueError:
        values = []
    if len(values) != count or not all(math.isfinite(x) for x in values):
        raise _core.InvalidParameterError(f"{option}: expected {what}, got {text!r}", option)
    return values


def closure_loop_from(args: argparse.Namespace, profile: "AutopilotProfile | None", control: str):
    """The ClosureLoopSettings of --closure-loop and its tuning options (None when off); the
    tuning options without the loop, or the loop on the attitude path, are refused."""
    from .corrections.closure_loop import ClosureLoopSettings

    choice = getattr(args, "closure_loop", "auto")
    on = choice == "on" or (choice == "auto" and profile is not None and profile.closure_loop
                            and control == "position")
    tuning = {name: getattr(args, name, None) for name in ("closure_loop_gains", "closure_loop_from",
                                                            "closure_loop_limits")}
    if not on:
        given = [name for name, value in tuning.items() if value is not None]
        if given:
            option = "--" + given[0].replace("_", "-")
            raise _core.InvalidParameterError(f"{option}: only with the closure loop on (--closure-loop on)", option)
        return None
    if control != "position":  # the loop shifts position setpoints; the attitude path has its own integrator
        raise _core.InvalidParameterError(f"--closure-loop: only with --control position, got {control}",
                                          "--closure-loop")
    settings = ClosureLoopSettings()
    if tuning["closure_loop_gains"] is not None:
        ki_xy, ki_z = _numbers(tuning["closure_loop_gains"], 2, "--closure-loop-gains", "KI_XY,KI_Z (1/s)")
        settings = replace(settings, ki_xy=ki_xy, ki_z=ki_z).checked("--closure-loop-gains")
    if tuning["closure_loop_from"] is not None:
        settings = replace(settings, lead_time=float(tuning["closure_loop_from"])).checked("--closure-loop-from")
    if tuning["closure_loop_limits"] is not None:
        offset, rate = _numbers(tuning["closure_loop_limits"], 2, "--closure-loop-limits", "M,M_S")
        settings = replace(settings, max_offset=offset, max_rate=rate).checked("--closure-loop-limits")
    return settings.checked()


def _external_from(args: argparse.Namespace, profile: "AutopilotProfile | None") -> dict:
    """The FlyConfig fields of --external-position and its noise and latency (each checked)."""
    from .external_position import ExternalPositionSource

    name = getattr(args, "external_position", None)
    noise = float(getattr(args, "external_position_noise", 0.005))
    delay = float(getattr(args, "external_position_delay", 0.015))
    velocity_noise = getattr(args, "external_velocity_noise", None)
    ExternalPositionSource(noise, delay, velocity_noise)  # InvalidParameterError naming the option when out of range
    if name is not None and profile is not None and profile.external_position_table is None:
        raise _core.InvalidParameterError(f"--external-position: not available for {profile.name} (aerograsp "
                                          "configures an external position source on PX4 only)",
                                          "--external-position")
    return {"external_position": name, "external_noise": noise, "external_delay": delay,
            "external_velocity_noise": None if velocity_noise is None else float(velocity_noise)}


def drag_from(args: argparse.Namespace, preset: "str | None") -> "DragModel":
    """--drag LINEAR,QUADRATIC, or the plan's preset's drag model (none for presets without one)."""
    from .corrections.drag import PRESET_DRAG, DragModel

    preset_model = PRESET_DRAG.get(preset or "", DragModel())
    if args.drag is None:
        return preset_model
    values = _numbers(args.drag, 2, "--drag", "LINEAR,QUADRATIC (two numbers)")
    return DragModel(*values, thrust_scaled=preset_model.thrust_scaled)  # the preset's drag law, new coefficients


def loop_gains_from(args: argparse.Namespace, profile: "AutopilotProfile", gains: "LoopGains") -> "LoopGains":
    """``gains`` with the profile's loop lead, then --loop-lead and --loop-gains, each checked.

    --loop-gains KP,KD,KI sets every axis; KP,KD,KI,KPZ,KDZ,KIZ the horizontal and the
    vertical axes apart (the defaults differ: a vertical correction needs no tilt)."""
    lead = args.loop_lead if args.loop_lead is not None else profile.loop_lead
    if lead is not None:
        gains = replace(gains, lead=in_range(lead, "--loop-lead", 0.0, 0.5, "s"))
    if args.loop_gains is None:
        if profile.loop_horizontal_gains is None:
            return gains
        kp, kd, ki = profile.loop_horizontal_gains
        return replace(gains, kp=(kp, kp, gains.kp[2]), kd=(kd, kd, gains.kd[2]), ki=(ki, ki, gains.ki[2]))
    try:
        values = [float(x) for x in args.loop_gains.split(",")]
    except ValueError:
        values = []
    triples = [values[i:i + 3] for i in range(0, len(values), 3)]
    if (len(values) not in (3, 6) or not all(math.isfinite(k) and k >= 0.0 for k in values)
            or any(kp <= 0.0 or kd <= 0.0 for kp, kd, _ in triples)):
        raise _core.InvalidParameterError(f"--loop-gains: expected KP,KD,KI or KP,KD,KI,KPZ,KDZ,KIZ (KP, KD > 0, "
                                          f"KI >= 0), got {args.loop_gains!r}", "--loop-gains")
    horizontal, vertical = triples[0], triples[-1]
    return replace(gains, **{name: (horizontal[i], horizontal[i], vertical[i])
                             for i, name in enumerate(("kp", "kd", "ki"))})


def _output_dir(args: argparse.Namespace) -> Path:
    outdir = Path(args.output if args.output is not None else args.plan_dir)
    try:
        outdir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise _core.InvalidParameterError(f"--output: cannot create {outdir}: {exc.strerror}", "--output") from None
    return outdir


def run(args: argparse.Namespace) -> int:
    """The ``fly`` command handler; returns the exit code."""
    # Imported here, not at the top: pymavlink is only loaded when a tool that needs it runs.
    from ..autopilot.profiles import profile_for
    from ..setpoints.demands import plan_demands
    from ..setpoints.trajectory import PlanTrajectory
    from ..transport.link import VehicleLink
    from .grasp import grasp_reference
    from .corrections.learned_correction import LearnedCorrection
    from .progress import FlightProgress
    from .report import dry_run, write_outputs
    from .sequence import Flight

    profile = profile_for(args.autopilot, args.hold_mode)
    config = config_from(args, profile)
    positive(args.link_timeout, "--link-timeout")
    encoder = encoder_from(args)
    if not args.dry_run and not args.connect:
        raise _core.InvalidParameterError("--connect: required (a pymavlink URL) unless --dry-run", "--connect")
    plan = load_plan_dir(args.plan_dir)
    config.drag = drag_from(args, plan.vehicle.get("preset"))
    if config.control == "attitude" and profile.hover_throttle_parameter is None:
        raise _core.InvalidParameterError(f"--control: attitude is not available for {profile.name} "
                                          "(no hover-throttle parameter to scale thrust by)", "--control")
    config.gains = loop_gains_from(args, profile, config.gains)
    window = args.loop_velocity_window if args.loop_velocity_window is not None else profile.loop_velocity_window
    config.velocity_window = in_range(window, "--loop-velocity-window", 0.0, 5.0, "s")
    try:
        gate.check_plan(plan)  # before any connection: a refused plan sends nothing
    except MavlinkToolError as exc:
        print(f"{exc.prefix}: plan refused: {exc}", file=sys.stderr)
        return exc.exit_code
    warning = gate.headroom_warning(plan)
    if warning:  # shown with -q too: it is about the vehicle, not about progress
        print(f"warning: {warning}", file=sys.stderr)
    trajectory = PlanTrajectory(plan)
    if getattr(args, "learn_from", None):
        if config.control != "position":
            raise _core.InvalidParameterError("--learn-from: only with --control position", "--learn-from")
        config.learned = LearnedCorrection.from_flights(args.learn_from, trajectory.start_time, trajectory.end_time)
    if config.reanchor is not None:  # refused before any connection when the plan has no room for it
        if trajectory.grasp_window() is None:
            raise _core.InvalidParameterError("--reanchor: the plan has no closure window to re-anchor before",
                                              "--reanchor")
        config.reanchor.times(trajectory.grasp_window(), trajectory.start_time)
    if args.dry_run:
        dry_run(trajectory, profile, config, encoder)
        return 0
    outdir = _output_dir(args)
    progress = FlightProgress(quiet=args.quiet, force_live=args.progress)
    link = VehicleLink(args.connect, profile, target_system=args.target_system,
                       target_component=args.target_component, link_timeout=args.link_timeout,
                       log=progress.milestone)
    flight = Flight(trajectory, config, link, encoder, progress, demands=plan_demands(plan),
                    grasp=grasp_reference(plan, trajectory.grasp_window()))
    link.connect()
    status, message, code = "completed", "", 0
    try:
        flight.run()
    except MavlinkToolError as exc:
        status, message, code = type(exc).__name__, str(exc), exc.exit_code
        progress.close()
        print(f"{exc.prefix}: {exc}", file=sys.stderr)
    except KeyboardInterrupt:
        status, message, code = "interrupted", "interrupted", 130
        progress.close()
        print("error: interrupted (a hold was requested)", file=sys.stderr)
    finally:
        link.close()
        progress.close()
        write_outputs(flight, outdir, status, message, args)
    return code


def register(subparsers: "argparse._SubParsersAction") -> None:
    """Add the ``fly`` subcommand to the ``aerograsp`` parser."""
    p = subparsers.add_parser(
        "fly", help="fly a plan on an ArduPilot Copter or PX4 vehicle over MAVLink",
        description="Fly PLAN_DIR (from `aerograsp plan`) with SET_POSITION_TARGET_LOCAL_NED setpoints "
                    "(position + velocity + acceleration + yaw, MAV_FRAME_LOCAL_NED). ArduPilot: GUIDED, arm, "
                    "takeoff, approach and settle at the start; PX4: pre-stream, OFFBOARD, arm, approach and "
                    "settle. Then the plan is streamed in real time and the final setpoint held. The plan must "
                    "pass the feasibility gate first (nothing is sent otherwise). Writes OUTDIR/flight.csv "
                    "(the flown track, W frame) and OUTDIR/flight.json (max and RMS tracking error overall "
                    "and in the grasp window).",
        epilog=EPILOG)
    _add_vehicle_arguments(p)
    _add_autopilot_parameter_options(p)
    _add_control_path_options(p)
    _add_attitude_loop_options(p)
    _add_external_position_options(p)
    _add_sequence_options(p)
    _add_setpoint_encoding_options(p)
    _add_output_options(p)
    p.set_defaults(handler=run)


def _add_vehicle_arguments(p: argparse.ArgumentParser) -> None:
    """PLAN_DIR, the link and the flight stack."""
    p.add_argument("plan_dir", metavar="PLAN_DIR", help="directory holding trajectory.csv and plan.json")
    p.add_argument("--connect", metavar="URL",
                   help="pymavlink connection: udpin:HOST:PORT, udpout:HOST:PORT, tcp:HOST:PORT, or a serial "
                        "device[,baud] (required unless --dry-run)")
    p.add_argument("--autopilot", choices=AUTOPILOTS, required=True, help="the vehicle's flight stack")


def _add_autopilot_parameter_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("autopilot parameters",
                             "what fly sets on the autopilot (each write confirmed, all restored)")
    g.add_argument("--configure-autopilot", action="store_true",
                   help="set the autopilot parameters the plan needs (lean angle, speed, acceleration and jerk "
                        "limits, ...), each write confirmed, and restore them afterwards (after an abort too). "
                        f"Without it a plan those limits would reshape is refused (exit {EXIT_REFUSED}, before arming)")
    g.add_argument("--airframe-rate-gains", action="store_true",
                   help="with --configure-autopilot on PX4's SIH quadrotor (airframe 10040 with SIH's default "
                        "inertia, arms and rotors), position path: also set the roll and pitch rate gains "
                        "measured for it (MC_*RATE_P 0.4, I 0.3, D 0.016; restored afterwards): its rate loop "
                        "follows 35 ms sooner and its body-rate wobble halves, the grasp's closure error did "
                        "not improve (docs/flying-px4.md); any other vehicle is asked for nothing")


def _add_control_path_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("control path", "how the plan becomes setpoints, and what fly adds to it")
    g.add_argument("--control", choices=CONTROLS, default=None,
                   help="attitude (default for ardupilot): attitude + thrust + body-rate targets "
                        "(SET_ATTITUDE_TARGET) from aerograsp's own SE(3) loop on the vehicle's telemetry; "
                        "position (default for px4): position + velocity + acceleration setpoints through the "
                        "autopilot's offboard mode")
    g.add_argument("--drag", metavar="LINEAR,QUADRATIC",
                   help="drag fed forward, N/(m/s) (rotor drag at hover thrust) and N/(m/s)^2 (bluff body), "
                        "e.g. 0,0 for none (default: the plan's vehicle preset's model; arducopter_sitl: 0.728,0.102 "
                        "rotor drag growing with sqrt(thrust); px4_sih_quadx: 1.0,0, SIH's plain linear drag)")
    g.add_argument("--drag-tilt", choices=("auto", "on", "off"), default="auto",
                   help="--control position: shift the setpoints so that the gripper, not the centre, stays on "
                        "the plan's path while the vehicle tilts further to carry the drag fed forward "
                        "(drag_tilt.py); auto (default): on for PX4, off for ArduPilot")
    g.add_argument("--start-correction", choices=("auto", "on", "off"), default="auto",
                   help="on: stream the plan from the vehicle's measured state, the offset fading out (quintic) "
                        "by the closure, which stays at the plan's times; auto (default): on for PX4, off for "
                        "ArduPilot")
    g.add_argument("--lead", type=float, default=0.0, metavar="S",
                   help="--control position: send the plan S s ahead of time, to make up for the autopilot's "
                        "response lag (flight.csv's reference stays the plan at its time); default 0")
    g.add_argument("--accel-lead", type=float, default=None, metavar="S",
                   help="--control position: take the acceleration fed forward S s further ahead than the "
                        "position and velocity setpoints (the autopilot's attitude and thrust lag: tilting "
                        "takes time); default PX4 0.1, ArduPilot 0")
    g.add_argument("--learn-from", nargs="+", metavar="FLIGHT_DIR",
                   help="--control position: earlier completed flights (-o OUTDIR) of the same plan; their mean "
                        "tracking error, smoothed (a Gaussian of 0.1 s), is subtracted from the setpoints with its derivatives "
                        "(iterative learning: the repeatable part of the autopilot's miss taken out). flight.csv's "
                        "reference stays the plan")
    g.add_argument("--closure-loop", choices=("auto", "on", "off"), default="auto",
                   help="--control position: from --closure-loop-from s before the closure window to its end, "
                        "close an outer loop on the gripper's error (p + R r_G from LOCAL_POSITION_NED and "
                        "ATTITUDE against the plan's gripper point): an integral shift of the centre's setpoint "
                        "with its rate fed forward, bounded, faded in, frozen and faded out after the closure "
                        "(closure_loop.py); auto (default): on for PX4 (vertical only, see --closure-loop-gains), "
                        "off for ArduPilot and on the attitude path")
    g.add_argument("--closure-loop-gains", metavar="KI_XY,KI_Z",
                   help="the closure loop's integral gains, horizontal and vertical, 1/s (0..10; default 0,2.5: horizontally it made PX4 SIH's closure worse, docs/flying-px4.md section 17)")
    g.add_argument("--closure-loop-from", type=float, metavar="S",
                   help="the closure loop starts S s before the closure window (default 1.5)")
    g.add_argument("--closure-loop-limits", metavar="M,M_S",
                   help="the closure loop's bounds: largest shift, m, and largest rate, m/s (default 0.15,0.3)")
    g.add_argument("--reanchor", default="auto", metavar="S",
                   help="--control position: S s before the closure, re-anchor the setpoint to the vehicle's "
                        "measured state (LOCAL_POSITION_NED), the offset fading out (quintic) by the closure, so "
                        "the autopilot follows a planned return instead of unwinding its own overshoot "
                        "(reanchoring.py); off; auto (default): off")
    g.add_argument("--reanchor-every", type=float, default=None, metavar="S",
                   help="... and again every S s until the closure (default 0: once)")
    g.add_argument("--reanchor-until", choices=("closure-start", "closure-middle"), default=None,
                   help="... the offset faded out by the closure window's start (default) or its middle")
    g.add_argument("--reanchor-state", choices=("position+velocity", "position"), default=None,
                   help="... what is re-anchored (default position+velocity)")
    g.add_argument("--reanchor-max-acceleration", type=float, default=None, metavar="M_S2",
                   help="... an anchor that would add more acceleration than this is not taken (reported), m/s^2 "
                        "(default 3)")


def _add_attitude_loop_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("aerograsp's attitude loop", "with --control attitude only")
    g.add_argument("--loop-lead", type=float, metavar="S",
                   help="--control attitude: how far ahead the feed-forward is taken, s (the autopilot's "
                        "attitude lag; default 0.04 on ardupilot, 0.12 on px4)")
    g.add_argument("--loop-gains", metavar="KP,KD,KI[,KPZ,KDZ,KIZ]",
                   help="--control attitude: position, velocity and integral gains of the loop, 1/s^2, 1/s, "
                        "1/s^3: every axis, or horizontal then vertical (default 6,6,1,30,11,10 on ardupilot, "
                        "8,6,3,30,11,10 on px4)")
    g.add_argument("--loop-velocity-window", type=float, metavar="S",
                   help="--control attitude: the loop's velocity is the reported one plus the mean over S s of "
                        "how far the reported position's rate differs from it (0: the reported velocity as is; "
                        "default 0 on ardupilot, 0.5 on px4, whose EKF2 velocity strayed from its position's rate)")


def _add_external_position_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("external position",
                             "a motion-capture-like position source for the estimator instead of GNSS")
    g.add_argument("--external-position", choices=("sitl-truth",), default=None, metavar="SOURCE",
                   help="feed the estimator an external position source instead of GNSS, as motion capture "
                        "is in a lab (PX4: ODOMETRY to EKF2 as external vision; needs --configure-autopilot, "
                        "which sets EKF2_EV_CTRL, EKF2_HGT_REF, EKF2_GPS_CTRL, EKF2_EVP_NOISE "
                        "and restores them, and warns about EKF2_DELAY_MAX and EKF2_EV_DELAY, read at boot only). "
                        "sitl-truth: SITL ONLY, a motion-capture stand-in forwarding the simulator's ground truth "
                        "plus --external-position-noise")
    g.add_argument("--external-position-noise", type=float, default=0.005, metavar="M",
                   help="1-sigma position noise of the external source, m: added to sitl-truth's fixes and "
                        "declared to the estimator (default 0.005, a lab motion-capture system)")
    g.add_argument("--external-position-delay", type=float, default=0.015, metavar="S",
                   help="latency of the external source, s: fly checks that EKF2_EV_DELAY (read at boot only) "
                        "matches it (default 0.015, sitl-truth's measured latency)")
    g.add_argument("--external-velocity-noise", type=float, default=None, metavar="M_S",
                   help="also fuse the external source's velocity, with this 1-sigma noise, m/s (added to "
                        "sitl-truth's velocity and declared to the estimator: EKF2_EV_CTRL bit 2, EKF2_EVV_NOISE); "
                        "default: velocity not fused")


def _add_sequence_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("sequence",
                             "the steps around the plan: approach, settle, stream, hold, and when to give up")
    g.add_argument("--speedup", type=float, default=1.0, metavar="K",
                   help="the vehicle's clock runs K times faster than the wall clock (a simulator's speed-up, "
                        "e.g. `aerograsp sitl --speedup K`); 1 for a real vehicle (default)")
    g.add_argument("--telemetry-rate", type=float, default=50.0, metavar="HZ",
                   help="LOCAL_POSITION_NED rate asked of the vehicle, Hz (<= 1000; default 50)")
    g.add_argument("--approach-speed", type=float, default=1.0, metavar="M_S",
                   help="peak speed on the way to the plan's start, m/s (default 1)")
    g.add_argument("--settle-tolerance", type=float, default=None, metavar="M",
                   help="settled: within this distance of the start, m (default: ArduPilot 0.1, PX4 0.5, from "
                        "the hold noise measured on its SITL) ...")
    g.add_argument("--settle-speed", type=float, default=None, metavar="M_S",
                   help="... below this speed (default: ArduPilot 0.1, PX4 0.8)")
    g.add_argument("--settle-time", type=float, default=1.0, metavar="S", help="... for this long, s (default 1)")
    g.add_argument("--settle-timeout", type=float, default=30.0, metavar="S",
                   help="give up (exit 5) when not settled within this time, s (default 30)")
    g.add_argument("--hold-time", type=float, default=2.0, metavar="S",
                   help="how long the final setpoint is held, s (default 2)")
    g.add_argument("--hold-mode", metavar="MODE",
                   help="mode asked for on abort and (PX4) at the end: default LOITER (ArduPilot LOITER, PX4 HOLD); "
                        "e.g. BRAKE on ArduPilot")
    g.add_argument("--heartbeat-timeout", type=float, default=30.0, metavar="S", dest="heartbeat_wait",
                   help=f"wait this long for the vehicle's first heartbeat, s (default 30; then exit {EXIT_LINK_LOST})")
    g.add_argument("--link-timeout", type=float, default=1.0, metavar="S",
                   help=f"link lost (exit {EXIT_LINK_LOST}) after this long without any message once telemetry "
                        "streams, s (default 1; also after 3 s without a HEARTBEAT)")
    g.add_argument("--arm-timeout", type=float, default=60.0, metavar="S",
                   help="keep retrying to arm this long, s (default 60: SITL's EKF needs a while)")


def _add_setpoint_encoding_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("setpoint encoding", "as for `aerograsp export`")
    g.add_argument("--rate", type=float, default=50.0, metavar="HZ", help="setpoint rate, Hz (> 2, <= 1000; default 50)")
    add_setpoint_options(g)


def _add_output_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("output", "what is written and printed")
    g.add_argument("--dry-run", action="store_true", help="check the plan and print what would be sent; no link")
    g.add_argument("-o", "--output", metavar="OUTDIR", help="where flight.csv and flight.json go (default PLAN_DIR)")
    g.add_argument("-q", "--quiet", action="store_true", help="no milestones and no progress line")
    g.add_argument("--progress", action="store_true", help="print the progress line even when stderr is not a terminal")


__all__ = ["register", "run", "config_from", "EPILOG", "AUTOPILOTS"]
