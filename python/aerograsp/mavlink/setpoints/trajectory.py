"""A plan as a source of NED setpoints at any time (export, fly and dry-run share it).

The plan's rows are interpolated with :func:`aerograsp.mavlink.setpoints.resample.hermite`: position
from (p, v, a), velocity from (v, a, j), acceleration from (a, j, s), yaw from
(psi, psi', psi'') after unwrapping, yaw rate from (psi', psi''). Rows that repeat a time
(a phase boundary falling on a sample) are merged, keeping the later row's phase.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Optional

import numpy as np

from ...io.plan_files import PlanFiles
from ..transport.frames import LocalOrigin, NedSetpoint, position_w_to_ned, vector_w_to_ned, wrap_pi, yaw_rate_w_to_ned, yaw_w_to_ned
from .resample import hermite, interval_index

#: The NED setpoint columns of ``aerograsp export --format csv`` (and of the tlog's messages).
NED_COLUMNS = ["t", "x", "y", "z", "vx", "vy", "vz", "afx", "afy", "afz", "yaw", "yaw_rate"]


@dataclass
class WorldSamples:
    """Interpolated W-frame quantities at some times (arrays of length N or (N, 3))."""

    times: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    yaw: np.ndarray       # unwrapped
    yaw_rate: np.ndarray


class PlanTrajectory:
    """The flat outputs of a plan, evaluable at any time in [start_time, end_time]."""

    def __init__(self, plan: PlanFiles) -> None:
        t = plan.times
        keep = np.append(np.diff(t) > 1e-12, True)  # of equal times keep the last row
        self.knots = t[keep]
        self.phases = plan.columns["phase"][keep]
        self._p = plan.vector("x y z")[keep]
        self._v = plan.vector("vx vy vz")[keep]
        self._a = plan.vector("ax ay az")[keep]
        self._j = plan.vector("jx jy jz")[keep]
        self._s = plan.vector("sx sy sz")[keep]
        self._yaw = np.unwrap(plan.columns["yaw"][keep])
        self._yaw_rate = plan.columns["yaw_rate"][keep]
        self._yaw_acc = plan.columns["yaw_acc"][keep]
        self.summary = plan.summary

    @property
    def start_time(self) -> float:
        """First time of the plan, s."""
        return float(self.knots[0])

    @property
    def end_time(self) -> float:
        """Last time of the plan, s."""
        return float(self.knots[-1])

    def grasp_window(self) -> Optional["tuple[float, float]"]:
        """[start, end] of the grasp phase (s), or None when the plan has none."""
        idx = np.where(self.phases == "grasp")[0]
        if len(idx) == 0:
            return None
        end = self.knots[min(idx[-1] + 1, len(self.knots) - 1)]
        return float(self.knots[idx[0]]), float(end)

    def phase_at(self, times: np.ndarray) -> np.ndarray:
        """The phase name of the interval holding each time."""
        return self.phases[interval_index(self.knots, np.asarray(times, dtype=float))]

    def world(self, times: np.ndarray) -> WorldSamples:
        """W-frame position, velocity, acceleration, yaw and yaw rate at ``times``."""
        k, tq = self.knots, np.atleast_1d(np.asarray(times, dtype=float))
        return WorldSamples(
            times=tq,
            position=hermite(k, [self._p, self._v, self._a], tq),
            velocity=hermite(k, [self._v, self._a, self._j], tq),
            acceleration=hermite(k, [self._a, self._j, self._s], tq),
            yaw=hermite(k, [self._yaw, self._yaw_rate, self._yaw_acc], tq),
            yaw_rate=hermite(k, [self._yaw_rate, self._yaw_acc], tq),
        )

    def jerk(self, times: np.ndarray) -> np.ndarray:
        """W-frame jerk at ``times`` (N, 3), from (j, s)."""
        tq = np.atleast_1d(np.asarray(times, dtype=float))
        return hermite(self.knots, [self._j, self._s], tq)

    def ned_table(self, times: np.ndarray, origin: LocalOrigin = LocalOrigin()) -> Dict[str, np.ndarray]:
        """NED setpoints at ``times`` as one array per :data:`NED_COLUMNS` entry."""
        w = self.world(times)
        p, v, a = position_w_to_ned(w.position, origin), vector_w_to_ned(w.velocity), vector_w_to_ned(w.acceleration)
        table = {"t": w.times}
        for j, axis in enumerate("xyz"):
            table[axis], table[f"v{axis}"], table[f"af{axis}"] = p[:, j], v[:, j], a[:, j]
        table["yaw"] = yaw_w_to_ned(w.yaw)
        table["yaw_rate"] = yaw_rate_w_to_ned(w.yaw_rate)
        return table

    def setpoint(self, t: float, origin: LocalOrigin = LocalOrigin()) -> NedSetpoint:
        """The NED setpoint at plan time ``t`` (clamped to the plan)."""
        row = self.ned_table(np.array([t]), origin)
        return setpoint_from_table(row, 0)


def setpoint_from_table(table: Dict[str, np.ndarray], i: int) -> NedSetpoint:
    """Row ``i`` of a :meth:`PlanTrajectory.ned_table` as a :class:`NedSetpoint`."""
    f = {name: float(table[name][i]) for name in NED_COLUMNS}
    return NedSetpoint((f["x"], f["y"], f["z"]), (f["vx"], f["vy"], f["vz"]), (f["afx"], f["afy"], f["afz"]),
                       float(wrap_pi(f["yaw"])), f["yaw_rate"])


__all__ = ["NED_COLUMNS", "PlanTrajectory", "WorldSamples", "setpoint_from_table"]
