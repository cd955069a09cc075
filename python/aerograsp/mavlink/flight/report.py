"""What ``aerograsp fly`` reports: the ``--dry-run`` description, and flight.csv / flight.json."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any, Dict

from ..autopilot.profiles import AutopilotProfile
from ..setpoints.resample import uniform_times
from ..setpoints.trajectory import PlanTrajectory, setpoint_from_table
from ..transport.frames import SetpointEncoder, describe_type_mask
from .sequence import PX4_PRESTREAM, Flight, FlyConfig
from .track import write_summary


def dry_run(trajectory: PlanTrajectory, profile: AutopilotProfile, config: FlyConfig,
            encoder: SetpointEncoder, out=sys.stdout) -> None:
    """Print the sequence and the setpoints ``fly`` would send, without connecting."""
    times = uniform_times(trajectory.start_time, trajectory.end_time, config.rate)
    table = trajectory.ned_table(times, config.origin)
    start, end = setpoint_from_table(table, 0), setpoint_from_table(table, len(times) - 1)
    steps = ["wait for the vehicle's HEARTBEAT; send ours at 1 Hz",
             f"MAV_CMD_SET_MESSAGE_INTERVAL: LOCAL_POSITION_NED and ATTITUDE at {config.telemetry_rate:g} Hz"]
    if config.external_position is not None:
        steps.append(f"external position ({config.external_position}): forward each fix as ODOMETRY "
                     f"(MAV_FRAME_LOCAL_NED, noise {config.external_noise:g} m"
                     + ("" if config.external_velocity_noise is None
                        else f", velocity too, noise {config.external_velocity_noise:g} m/s")
                     + "); the estimator is set to fuse it "
                     "instead of GNSS (with the parameters below), and the flight waits until it follows it")
    if profile.parameter_table is not None:
        steps.append("read the parameters the plan depends on; " + (
            "set the unmet ones (each confirmed by PARAM_VALUE), restored after the flight"
            if config.configure_autopilot else "refuse the plan (exit 3) if any is unmet"))
    if profile.prestream:
        steps.append(f"stream a hold setpoint at the current position for {PX4_PRESTREAM:g} s")
    steps += [f"MAV_CMD_DO_SET_MODE {profile.offboard_mode}", "MAV_CMD_COMPONENT_ARM_DISARM (arm)"]
    if profile.takeoff_command:
        steps.append(f"MAV_CMD_NAV_TAKEOFF to {max(-start.position[2], config.min_takeoff_altitude):.2f} m")
    steps += [f"minimum-jerk approach at <= {config.approach_speed:g} m/s to the start "
              f"NED ({start.position[0]:.3f}, {start.position[1]:.3f}, {start.position[2]:.3f}), "
              f"yaw {start.yaw:.4f} rad",
              f"settle: within {config.settle_tolerance:g} m and {config.settle_speed:g} m/s for "
              f"{config.settle_time:g} s",
              f"stream {len(times)} " + ("SET_ATTITUDE_TARGET (aerograsp's SE(3) loop on LOCAL_POSITION_NED)"
                                         if config.control == "attitude" else "setpoints")
              + f" over {trajectory.end_time - trajectory.start_time:.3f} s at {config.rate:g} Hz"
              + _stream_note(trajectory, config),
              f"hold the final setpoint NED ({end.position[0]:.3f}, {end.position[1]:.3f}, "
              f"{end.position[2]:.3f}) for {config.hold_time:g} s"]
    if profile.prestream:
        steps.append(f"MAV_CMD_DO_SET_MODE {profile.hold_mode} (PX4 HOLD), stop streaming")
    print(f"dry run ({profile.name}): the plan passed the feasibility gate; nothing is sent", file=out)
    for i, step in enumerate(steps, 1):
        print(f"  {i}. {step}", file=out)
    print("the plan's own setpoints (before the additions named in the streaming step):", file=out)
    print(f"SET_POSITION_TARGET_LOCAL_NED: MAV_FRAME_LOCAL_NED, type_mask {describe_type_mask(encoder.type_mask)}, "
          f"target {encoder.target_system}/{encoder.target_component}, speed-up {config.speedup:g}", file=out)
    shown = sorted({0, 1, 2, len(times) - 2, len(times) - 1} & set(range(len(times))))
    for i in shown:
        print(f"  t = {times[i]:8.3f} s  {encoder.message(int(round((times[i] - times[0]) * 1000)), setpoint_from_table(table, i))}",
              file=out)


def _stream_note(trajectory: PlanTrajectory, config: FlyConfig) -> str:
    """What is added to the plan as it is streamed (start correction, leads, drag, learning):
    the setpoints printed below are the plan's own, so each addition is named here."""
    notes = []
    window = trajectory.grasp_window()
    if config.start_correction and window is not None:
        notes.append(f"from the measured state, the offset faded out by t = {window[0]:.3f} s (start correction)")
    if config.lead > 0.0:
        notes.append(f"{config.lead:g} s ahead (--lead)")
    if config.accel_lead > 0.0 and config.control == "position":
        notes.append(f"acceleration {config.accel_lead:g} s further ahead (--accel-lead)")
    if config.drag.active:
        notes.append(f"drag fed forward ({config.drag.linear:g} N/(m/s) linear, "
                     f"{config.drag.quadratic:g} N/(m/s)^2 quadratic)")
        if config.drag_tilt and config.control == "position":
            notes.append("the centre shifted so that the gripper keeps the plan's path under the drag's tilt "
                         "(--drag-tilt)")
    if config.learned is not None:
        notes.append("the correction learned from earlier flights (--learn-from)")
    if config.reanchor is not None:
        notes.append(f"re-anchored to the measured state {config.reanchor.before:g} s before the closure (--reanchor)")
    if config.closure_loop is not None and window is not None:
        notes.append(f"the gripper's error closed on from t = {window[0] - config.closure_loop.lead_time:.3f} s "
                     f"to {window[1]:.3f} s (--closure-loop)")
    return "" if not notes else ", " + "; ".join(notes)


def flight_summary(flight: Flight, status: str, message: str, args: argparse.Namespace) -> Dict[str, Any]:
    """The flight.json document (converts the track's times to plan time, once)."""
    for row in flight.recorder.rows:  # stream clock -> plan time
        row.t = flight.plan_time(row.t)
    doc: Dict[str, Any] = {"status": status, "message": message, "autopilot": flight.profile.name,
                           "connect": args.connect, "rate_hz": flight.cfg.rate, "speedup": flight.cfg.speedup,
                           "setpoints_sent": flight.sent, "plan_start": flight.plan.start_time,
                           "plan_end": flight.plan.end_time}
    doc["control"] = flight.cfg.control
    doc["drag_feedforward"] = flight.cfg.drag.as_dict()
    if flight.cfg.control == "attitude":
        g = flight.cfg.gains
        doc["loop_gains"] = {"kp": list(g.kp), "kd": list(g.kd), "ki": list(g.ki), "lead_s": g.lead,
                             "velocity_window_s": flight.cfg.velocity_window}
    doc["plan_demands"] = None if flight.demands is None else flight.demands.as_dict()
    doc["autopilot_parameters"] = flight.parameters
    doc["start_correction"] = flight.start_offset
    doc["lead_s"] = flight.cfg.lead
    doc["accel_lead_s"] = flight.cfg.accel_lead
    doc["learned_correction"] = None if flight.cfg.learned is None else flight.cfg.learned.describe()
    doc["reanchoring"] = None if flight.reanchoring is None else flight.reanchoring.describe()
    doc["closure_loop"] = None if flight.closure_loop is None else flight.closure_loop.describe()
    doc["drag_tilt"] = flight.drag_tilt_active and flight.cfg.control == "position"
    doc["external_position"] = None if flight.external is None else flight.external.describe()
    doc.update(flight.recorder.summary(flight.plan.grasp_window()))
    return doc


def write_outputs(flight: Flight, outdir: Path, status: str, message: str, args: argparse.Namespace) -> None:
    """Write OUTDIR/flight.csv and OUTDIR/flight.json and print the tracking errors."""
    summary = flight_summary(flight, status, message, args)
    flight.recorder.write_csv(outdir / "flight.csv")
    write_summary(outdir / "flight.json", summary)
    e, g = summary["tracking_error_m"], summary["grasp_tracking_error_m"]
    if e["max"] is not None:
        grasp = "" if g["max"] is None else f"; grasp window max {g['max']:.3f} m, RMS {g['rms']:.3f} m"
        flight.progress.milestone(f"tracking error max {e['max']:.3f} m, RMS {e['rms']:.3f} m{grasp}")
    for source, stats in summary["gripper_to_target_m"].items():
        vel = summary["gripper_velocity_error_m_s"][source]
        if stats["max"] is not None:
            flight.progress.milestone(f"gripper to target over the closure ({source}): max {stats['max']:.3f} m, "
                                      f"RMS {stats['rms']:.3f} m; velocity error max {vel['max']:.3f} m/s")
    loop = summary["closure_loop"]
    if loop is not None:
        flight.progress.milestone(f"closure loop (ki {loop['settings']['ki_xy_1_s']:g} / {loop['settings']['ki_z_1_s']:g} "
                                  f"1/s from t = {loop['from']:.2f} s): largest shift {loop['peak_offset_m']:.3f} m, "
                                  f"rate {loop['peak_rate_m_s']:.3f} m/s, over {loop['updates']} measurements")
    flight.progress.milestone(f"{status}: track and summary -> {outdir / 'flight.csv'}, {outdir / 'flight.json'}")


__all__ = ["dry_run", "flight_summary", "write_outputs"]
