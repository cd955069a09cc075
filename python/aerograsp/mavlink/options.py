"""Command-line options shared by ``aerograsp export`` and ``aerograsp fly``, and their checks.

Values are checked in the command handlers (not by argparse ``type=`` callables) so that a
bad value is one ``error: --option: ...`` line with exit code 2, like every other bad input.
Registering the options imports nothing heavy: pymavlink (~50 ms) is only loaded by the
functions that build messages, so ``aerograsp plan`` does not pay for it.
"""
from __future__ import annotations

import argparse
import math
from typing import TYPE_CHECKING, Optional

from .. import _core

if TYPE_CHECKING:  # annotations only: importing frames loads pymavlink
    from .transport.frames import LocalOrigin, SetpointEncoder

YAW_MODES = ("yaw", "yaw-rate", "yaw+rate")  # the values of frames.YawMode
#: The highest setpoint or telemetry rate asked for, Hz: above any autopilot's control loop
#: (PX4's and ArduPilot's run at 400 Hz at most), and a plan resampled faster only fills memory.
MAX_RATE = 1000.0


def add_setpoint_options(parser: argparse.ArgumentParser) -> None:
    """--origin-offset, --yaw-mode, --target-system, --target-component."""
    parser.add_argument("--origin-offset", metavar="N,E,D", default=None,
                        help="where W's origin lies in the vehicle's local NED frame, metres "
                             "(default 0,0,0: W's origin is the vehicle's local origin)")
    parser.add_argument("--yaw-mode", choices=YAW_MODES, default=YAW_MODES[0],
                        help="heading field of the setpoints: 'yaw' (type_mask 0x0800, yaw rate ignored), "
                             "'yaw-rate' (type_mask 0x0400, yaw ignored) or 'yaw+rate' (type_mask 0, the "
                             "yaw and its rate, which PX4 feeds forward); default 'yaw'")
    parser.add_argument("--target-system", type=int, default=None, metavar="ID",
                        help="MAVLink system id of the vehicle (default: 1 for export; for fly, the id of "
                             "the first autopilot heartbeat heard)")
    parser.add_argument("--target-component", type=int, default=1, metavar="ID",
                        help="MAVLink component id of the autopilot (default 1)")


def positive(value: Optional[float], option: str) -> Optional[float]:
    """``value`` if it is None or a finite number > 0, else InvalidParameterError(option)."""
    if value is not None and not (math.isfinite(value) and value > 0.0):
        raise _core.InvalidParameterError(f"{option}: must be a finite number > 0, got {value!r}", option)
    return value


def in_range(value: float, option: str, low: float, high: float, unit: str) -> float:
    """``value`` as a float if it is finite and in [low, high] (in ``unit``), else
    InvalidParameterError(option)."""
    if not (math.isfinite(value) and low <= value <= high):
        raise _core.InvalidParameterError(f"{option}: must be in [{low:g}, {high:g}] {unit}, got {value!r}", option)
    return float(value)


def checked_rate(value: Optional[float], option: str) -> Optional[float]:
    """``value`` if it is None or a rate in (0, MAX_RATE] Hz, else InvalidParameterError(option)."""
    positive(value, option)
    if value is not None and value > MAX_RATE:
        raise _core.InvalidParameterError(f"{option}: must be <= {MAX_RATE:g} Hz, got {value!r}", option)
    return value


def origin_from(args: argparse.Namespace) -> "LocalOrigin":
    """The --origin-offset option as a :class:`~aerograsp.mavlink.transport.frames.LocalOrigin`."""
    from .transport.frames import LocalOrigin

    return LocalOrigin() if args.origin_offset is None else LocalOrigin.parse(args.origin_offset)


def encoder_from(args: argparse.Namespace, target_system: Optional[int] = None) -> "SetpointEncoder":
    """A :class:`~aerograsp.mavlink.transport.frames.SetpointEncoder` for the ids and yaw mode of the options."""
    from .transport.frames import SetpointEncoder, YawMode

    system = args.target_system if args.target_system is not None else (1 if target_system is None else target_system)
    return SetpointEncoder(system, args.target_component, YawMode(args.yaw_mode))


__all__ = ["add_setpoint_options", "positive", "in_range", "checked_rate", "MAX_RATE", "origin_from", "encoder_from", "YAW_MODES"]
