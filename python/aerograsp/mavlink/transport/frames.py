"""The MAVLink boundary of CONVENTIONS.md: world frame W (ENU-like, z up) <-> local NED.

* ``x_ned = y_w``, ``y_ned = x_w``, ``z_ned = -z_w``, the same for velocity and acceleration;
* ``yaw_ned = pi/2 - psi`` wrapped to (-pi, pi], ``yaw_rate_ned = -yaw_rate``;
* W's origin is the vehicle's local (EKF) origin unless a :class:`LocalOrigin` offset says
  where W's origin lies in the vehicle's local NED frame.

:class:`SetpointEncoder` turns one NED setpoint into a ``SET_POSITION_TARGET_LOCAL_NED``
message in ``MAV_FRAME_LOCAL_NED``. The type_mask (bits that tell the vehicle which fields
to *ignore*) is built from pymavlink's ``POSITION_TARGET_TYPEMASK_*`` constants:

* :attr:`YawMode.ANGLE` (default): position + velocity + acceleration + yaw; yaw rate ignored.
* :attr:`YawMode.RATE`: position + velocity + acceleration + yaw rate; yaw ignored (for an
  autopilot or a use that prefers to be steered in rate; the heading then drifts with
  the vehicle's own yaw tracking instead of being pinned to the plan).

The acceleration fields are accelerations (the FORCE_SET bit is never set). Every value is
checked finite before a message is built: no NaN is ever put on the wire.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ... import _core
from .dialect import mavlink, new_encoder

#: The W -> NED axis permutation (its own inverse): ``v_ned = W_TO_NED @ v_w``.
W_TO_NED = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])


def wrap_pi(angle: "float | np.ndarray") -> "float | np.ndarray":
    """``angle`` wrapped into (-pi, pi] (so that -pi maps to +pi)."""
    wrapped = math.pi - np.remainder(math.pi - np.asarray(angle, dtype=float), 2.0 * math.pi)
    return float(wrapped) if np.ndim(wrapped) == 0 else wrapped


@dataclass(frozen=True)
class LocalOrigin:
    """Where W's origin lies in the vehicle's local NED frame (m); zero by default."""

    north: float = 0.0
    east: float = 0.0
    down: float = 0.0

    def __post_init__(self) -> None:
        for name in ("north", "east", "down"):
            if not math.isfinite(getattr(self, name)):
                raise _core.InvalidParameterError(f"--origin-offset: {name} must be finite", "--origin-offset")

    @property
    def ned(self) -> np.ndarray:
        """The offset as an (3,) array (north, east, down)."""
        return np.array([self.north, self.east, self.down])

    @staticmethod
    def parse(text: str) -> "LocalOrigin":
        """``"N,E,D"`` (metres) -> :class:`LocalOrigin`; raises InvalidParameterError('--origin-offset')."""
        parts = [p.strip() for p in text.split(",")]
        try:
            values = [float(p) for p in parts]
        except ValueError:
            values = []
        if len(values) != 3:
            raise _core.InvalidParameterError(
                f"--origin-offset: expected three numbers N,E,D in metres, got {text!r}", "--origin-offset")
        return LocalOrigin(*values)


def position_w_to_ned(p_w: "Sequence[float] | np.ndarray", origin: LocalOrigin = LocalOrigin()) -> np.ndarray:
    """Positions (3,) or (N, 3) from W to local NED, shifted by ``origin``."""
    return np.asarray(p_w, dtype=float) @ W_TO_NED.T + origin.ned


def position_ned_to_w(p_ned: "Sequence[float] | np.ndarray", origin: LocalOrigin = LocalOrigin()) -> np.ndarray:
    """Inverse of :func:`position_w_to_ned`."""
    return (np.asarray(p_ned, dtype=float) - origin.ned) @ W_TO_NED.T


def vector_w_to_ned(v_w: "Sequence[float] | np.ndarray") -> np.ndarray:
    """Free vectors (velocity, acceleration), (3,) or (N, 3), from W to NED (no offset)."""
    return np.asarray(v_w, dtype=float) @ W_TO_NED.T


def vector_ned_to_w(v_ned: "Sequence[float] | np.ndarray") -> np.ndarray:
    """Inverse of :func:`vector_w_to_ned` (the permutation is its own inverse)."""
    return np.asarray(v_ned, dtype=float) @ W_TO_NED.T


def yaw_w_to_ned(psi: "float | np.ndarray") -> "float | np.ndarray":
    """W yaw (from x_W towards y_W, i.e. from east towards north) -> NED heading, (-pi, pi]."""
    return wrap_pi(math.pi / 2.0 - np.asarray(psi, dtype=float))


def yaw_ned_to_w(yaw_ned: "float | np.ndarray") -> "float | np.ndarray":
    """Inverse of :func:`yaw_w_to_ned` (the map is an involution up to wrapping)."""
    return wrap_pi(math.pi / 2.0 - np.asarray(yaw_ned, dtype=float))


def yaw_rate_w_to_ned(yaw_rate: "float | np.ndarray") -> "float | np.ndarray":
    """W yaw rate -> NED yaw rate: the vertical axis flips, so the sign does."""
    return -np.asarray(yaw_rate, dtype=float) if np.ndim(yaw_rate) else -float(yaw_rate)


@dataclass(frozen=True)
class NedSetpoint:
    """One setpoint in the vehicle's local NED frame (m, m/s, m/s^2, rad, rad/s)."""

    position: "tuple[float, float, float]"
    velocity: "tuple[float, float, float]"
    acceleration: "tuple[float, float, float]"
    yaw: float
    yaw_rate: float

    def values(self) -> "list[float]":
        """Every field, in the message's order (x, y, z, vx, vy, vz, afx, afy, afz, yaw, yaw_rate)."""
        return [*self.position, *self.velocity, *self.acceleration, self.yaw, self.yaw_rate]


class YawMode(enum.Enum):
    """Which heading fields a setpoint carries; an unused one is flagged as ignored.
    ``BOTH``: the heading and its rate, which PX4 feeds forward to its yaw loop
    (docs/flying-px4.md, section 16)."""

    ANGLE = "yaw"
    RATE = "yaw-rate"
    BOTH = "yaw+rate"


def type_mask(yaw_mode: YawMode = YawMode.ANGLE) -> int:
    """type_mask for position + velocity + acceleration + (yaw | yaw rate).

    Only the ignore bit of the unused heading field is set; the position, velocity and
    acceleration bits stay clear (all three used, on all axes, as ArduPilot requires), and
    FORCE_SET stays clear (the acceleration fields are accelerations, not forces).
    """
    if yaw_mode is YawMode.ANGLE:
        return mavlink.POSITION_TARGET_TYPEMASK_YAW_RATE_IGNORE
    if yaw_mode is YawMode.RATE:
        return mavlink.POSITION_TARGET_TYPEMASK_YAW_IGNORE
    return 0


#: (bit, name) of every POSITION_TARGET_TYPEMASK flag, for printing a mask.
TYPE_MASK_BITS = [(int(k), e.name) for k, e in sorted(mavlink.enums["POSITION_TARGET_TYPEMASK"].items())
                  if e.name.startswith("POSITION_TARGET_TYPEMASK_") and not e.name.endswith("ENUM_END")]


def describe_type_mask(mask: int) -> str:
    """``"0x0800 (YAW_RATE_IGNORE)"`` - the mask and the names of its set bits."""
    names = [name.replace("POSITION_TARGET_TYPEMASK_", "") for bit, name in TYPE_MASK_BITS if mask & bit]
    return f"0x{mask:04X} ({' | '.join(names) if names else 'nothing ignored'})"


def _check_id(value: int, name: str) -> int:
    if not isinstance(value, int) or isinstance(value, bool) or not 0 <= value <= 255:
        raise _core.InvalidParameterError(f"{name}: must be an integer in [0, 255], got {value!r}", name)
    return value


class SetpointEncoder:
    """Builds ``SET_POSITION_TARGET_LOCAL_NED`` messages for one target.

    ``target_system`` / ``target_component``: the vehicle's MAVLink ids (1 / 1 for a usual
    autopilot; 0 broadcasts). ``yaw_mode``: see :class:`YawMode`.
    """

    def __init__(self, target_system: int = 1, target_component: int = 1,
                 yaw_mode: YawMode = YawMode.ANGLE) -> None:
        self.target_system = _check_id(target_system, "--target-system")
        self.target_component = _check_id(target_component, "--target-component")
        self.yaw_mode = yaw_mode
        self.type_mask = type_mask(yaw_mode)
        self._encoder = new_encoder()

    def message(self, time_boot_ms: int, setpoint: NedSetpoint) -> "mavlink.MAVLink_message":
        """The message for ``setpoint`` stamped ``time_boot_ms`` (ms of the stream's clock).

        Raises InvalidParameterError (field ``setpoint.<name>``) on a non-finite value, so
        that a NaN can never reach the wire.
        """
        values = setpoint.values()
        for name, value in zip(("x", "y", "z", "vx", "vy", "vz", "afx", "afy", "afz", "yaw", "yaw_rate"), values):
            if not math.isfinite(value):
                raise _core.InvalidParameterError(f"setpoint.{name}: non-finite value {value!r}", f"setpoint.{name}")
        x, y, z, vx, vy, vz, ax, ay, az, yaw, yaw_rate = values
        if self.yaw_mode is YawMode.ANGLE:
            yaw_rate = 0.0  # flagged ignored; zero rather than a stale value
        elif self.yaw_mode is YawMode.RATE:
            yaw = 0.0
        return self._encoder.set_position_target_local_ned_encode(
            int(time_boot_ms) & 0xFFFFFFFF, self.target_system, self.target_component,
            mavlink.MAV_FRAME_LOCAL_NED, self.type_mask,
            x, y, z, vx, vy, vz, ax, ay, az, yaw, yaw_rate)


def setpoint_from_message(msg: "mavlink.MAVLink_message") -> NedSetpoint:
    """The NED setpoint carried by a decoded ``SET_POSITION_TARGET_LOCAL_NED`` (float32 values)."""
    return NedSetpoint((msg.x, msg.y, msg.z), (msg.vx, msg.vy, msg.vz), (msg.afx, msg.afy, msg.afz),
                       msg.yaw, msg.yaw_rate)


__all__ = ["W_TO_NED", "wrap_pi", "LocalOrigin", "position_w_to_ned", "position_ned_to_w", "vector_w_to_ned",
           "vector_ned_to_w", "yaw_w_to_ned", "yaw_ned_to_w", "yaw_rate_w_to_ned", "NedSetpoint", "YawMode",
           "type_mask", "describe_type_mask", "TYPE_MASK_BITS", "SetpointEncoder", "setpoint_from_message"]
