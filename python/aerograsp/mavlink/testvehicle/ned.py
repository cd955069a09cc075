"""The test vehicle's own W <-> NED conversion, written apart from :mod:`..transport.frames`.

The flight code converts with ``transport.frames``; were the test vehicle to convert back
with the same functions, a wrong frame (say, W to NED without the x/y swap) would cancel out
end to end and every flight test would still pass. So the vehicle spells the conventions
out once more, component by component:

* position and free vectors: ``north = y_w``, ``east = x_w``, ``down = -z_w`` (W's origin is
  the vehicle's local origin);
* heading: ``yaw_ned = pi/2 - psi`` and back ``psi = pi/2 - yaw_ned``, wrapped to (-pi, pi];
* yaw rate: ``yaw_rate_ned = -yaw_rate_w``.
"""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np

#: Rows: north, east, down as combinations of (x_w, y_w, z_w).
W_TO_NED = np.array([[0.0, 1.0, 0.0],   # north = y_w
                     [1.0, 0.0, 0.0],   # east = x_w
                     [0.0, 0.0, -1.0]])  # down = -z_w


def position_w_to_ned(p_w: "Sequence[float] | np.ndarray") -> np.ndarray:
    """A W position (3,) as (north, east, down)."""
    x, y, z = (float(c) for c in p_w)
    return np.array([y, x, -z])


def position_ned_to_w(p_ned: "Sequence[float] | np.ndarray") -> np.ndarray:
    """A local NED position (3,) as W (x, y, z)."""
    north, east, down = (float(c) for c in p_ned)
    return np.array([east, north, -down])


vector_w_to_ned = position_w_to_ned  # free vectors: the same axes, no origin
vector_ned_to_w = position_ned_to_w


def yaw_ned_to_w(yaw_ned: float) -> float:
    """NED heading (from north towards east) as W yaw (from x_w = east towards y_w = north)."""
    psi = math.pi / 2.0 - float(yaw_ned)
    return math.atan2(math.sin(psi), math.cos(psi))


__all__ = ["W_TO_NED", "position_w_to_ned", "position_ned_to_w", "vector_w_to_ned", "vector_ned_to_w",
           "yaw_ned_to_w"]
