"""Attitudes at the MAVLink boundary: body FRD in NED (the wire) <-> ``R = W_R_B`` (B FLU in W).

``R_ned_frd = W_TO_NED R FRD`` with ``FRD = diag(1, -1, -1)`` (B's y and z flip). Body rates
flip the same way: ``(p, q, r)_frd = (p, -q, -r)_flu``. Quaternions on the wire are
``(w, x, y, z)`` of ``R_ned_frd`` (ATTITUDE_QUATERNION, SET_ATTITUDE_TARGET, SIM_STATE).
"""
from __future__ import annotations

import math
from typing import Sequence, Tuple

import numpy as np

from .frames import W_TO_NED

FRD = np.diag([1.0, -1.0, -1.0])


def euler_ned_to_r(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """``R = W_R_B`` of an ATTITUDE's Z-Y-X Euler angles (FRD body in NED)."""
    cr, sr, cp, sp, cy, sy = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch), math.cos(yaw), math.sin(yaw)
    r_ned = np.array([[cp * cy, sr * sp * cy - cr * sy, cr * sp * cy + sr * sy],
                      [cp * sy, sr * sp * sy + cr * cy, cr * sp * sy - sr * cy],
                      [-sp, sr * cp, cr * cp]])
    return W_TO_NED.T @ r_ned @ FRD


def quaternion_ned_to_r(q: Sequence[float]) -> np.ndarray:
    """``R = W_R_B`` of a wire quaternion (w, x, y, z) of the FRD body in NED."""
    w, x, y, z = (float(c) for c in q)
    n = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    r_ned = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                      [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                      [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    return W_TO_NED.T @ r_ned @ FRD


def r_to_quaternion_ned(r_w: np.ndarray) -> Tuple[float, float, float, float]:
    """The wire quaternion (w, x, y, z), w >= 0, of ``R = W_R_B``."""
    m = W_TO_NED @ np.asarray(r_w, dtype=float) @ FRD
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0.0:
        s = 2.0 * math.sqrt(tr + 1.0)
        q = (0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s)
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = ((m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s)
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = ((m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s)
    else:
        s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = ((m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s)
    sign = 1.0 if q[0] >= 0.0 else -1.0
    n = math.sqrt(sum(c * c for c in q))
    return tuple(sign * c / n for c in q)  # type: ignore[return-value]


def rates_frd_to_flu(rates: Sequence[float]) -> np.ndarray:
    """Body rates (p, q, r) of the wire (FRD) in B (FLU); the map is its own inverse."""
    return np.asarray(rates, dtype=float) * np.array([1.0, -1.0, -1.0])


__all__ = ["FRD", "euler_ned_to_r", "quaternion_ned_to_r", "r_to_quaternion_ned", "rates_frd_to_flu"]
