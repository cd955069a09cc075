"""Errors of the MAVLink tools and the CLI exit code each one maps to.

Exit codes (CONVENTIONS.md, extended for the flight tools):

* 2 bad input: malformed plan files, a non-finite value in the plan, bad options
  (:class:`aerograsp.InvalidParameterError`, raised directly);
* 3 refused plan: the plan fails the feasibility gate (:class:`PlanRefusedError`);
* 4 link lost: no heartbeat at connection time, or the vehicle went silent in flight
  (:class:`LinkLostError`);
* 5 vehicle abort: the vehicle refused a command (mode, arm, takeoff), did not reach or
  settle at the plan's start in time, or left the commanded mode (:class:`VehicleAbortError`).
"""
from __future__ import annotations

from .. import _core

EXIT_REFUSED = 3
EXIT_LINK_LOST = 4
EXIT_VEHICLE_ABORT = 5


class MavlinkToolError(_core.AerograspError):
    """Base of the errors below; the CLI prints ``f"{prefix}: {message}"`` and exits ``exit_code``."""

    exit_code = 1
    prefix = "error"


class PlanRefusedError(MavlinkToolError):
    """The plan failed the feasibility gate; nothing was sent."""

    exit_code = EXIT_REFUSED
    prefix = "infeasible"


class LinkLostError(MavlinkToolError):
    """No heartbeat from the vehicle, or the vehicle went silent for longer than the timeout."""

    exit_code = EXIT_LINK_LOST
    prefix = "error: link lost"


class VehicleAbortError(MavlinkToolError):
    """The vehicle refused a command or left the commanded mode."""

    exit_code = EXIT_VEHICLE_ABORT
    prefix = "error: aborted"


__all__ = ["MavlinkToolError", "PlanRefusedError", "LinkLostError", "VehicleAbortError",
           "EXIT_REFUSED", "EXIT_LINK_LOST", "EXIT_VEHICLE_ABORT"]
