"""The grasp as flown: the gripper point O_G = p + R r_G against the target, in the closure window.

The plan's gripper (plan.json ``gripper``: alpha, beta, rho) gives ``r_G`` in B
(CONVENTIONS.md); its velocity is ``v + R (omega x r_G)``. The target follows trajectory.csv's
``target_*`` columns (a constant velocity, plan.json ``target.velocity``), extrapolated
linearly beyond them. The closure window is the plan's grasp phase.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

from ... import _core
from ...io.plan_files import PlanFiles


@dataclass
class GraspReference:
    """What a flown sample is compared with during the closure."""

    offset_body: np.ndarray       # r_G in B, m
    target_time: float            # s, a time with a known target position ...
    target_position: np.ndarray   # ... that position (W), m
    target_velocity: np.ndarray   # W, m/s
    window: Optional[Tuple[float, float]]

    def target(self, t: float) -> np.ndarray:
        """O_T at plan time ``t`` (W)."""
        return self.target_position + self.target_velocity * (t - self.target_time)

    def gripper(self, p: np.ndarray, r: np.ndarray) -> np.ndarray:
        """O_G of a body at ``p`` with attitude ``r`` (W)."""
        return p + r @ self.offset_body

    def gripper_velocity(self, v: np.ndarray, r: np.ndarray, omega_body: np.ndarray) -> np.ndarray:
        """The velocity of O_G (W); ``omega_body`` in B."""
        return v + r @ np.cross(omega_body, self.offset_body)

    def in_window(self, t: float) -> bool:
        return self.window is not None and self.window[0] <= t <= self.window[1]


def grasp_reference(plan: PlanFiles, window: Optional[Tuple[float, float]]) -> Optional[GraspReference]:
    """The reference of a plan with a target (None for a plan without one)."""
    g, target = plan.summary.get("gripper"), plan.summary.get("target")
    if not g or not target or "target_x" not in plan.columns:
        return None
    known = np.where(np.isfinite(plan.columns["target_x"]))[0]
    if len(known) == 0:
        return None
    i = int(known[0])
    gripper = _core.GripperParams(alpha=float(g["alpha"]), beta=float(g["beta"]), rho=float(g["rho"]),
                                  grasp_time_min=float(g["grasp_time_min"]))
    return GraspReference(offset_body=np.asarray(gripper.offset_body(), dtype=float), target_time=float(plan.times[i]),
                          target_position=plan.vector("target_x target_y target_z")[i].astype(float),
                          target_velocity=np.asarray(target["velocity"], dtype=float), window=window)


__all__ = ["GraspReference", "grasp_reference"]
