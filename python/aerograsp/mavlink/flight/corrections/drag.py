"""Aerodynamic drag of the vehicle, fed forward so that the commanded acceleration is the plan's.

The planner's model (eq. 2) has no drag; a real vehicle (and ArduPilot's SITL physics) has
it. Flown without compensation, drag decelerates the vehicle by |D| / m along its velocity
and the autopilot's integrators catch up late (ahead of the plan afterwards). The model is
ArduPilot's SITL one (``SIM_Frame.cpp``, ``SIM_Motor.cpp``), in body axes with ``v_b = R^T v``:

* momentum (rotor) drag, linear in the body velocity and in sqrt(rotor thrust):
  ``-linear * sqrt(T / T_hover) * v_b`` (Faessler et al. 2018's rotor drag has this form);
* bluff-body drag, quadratic per body axis: ``-quadratic * v_b,i |v_b,i|``.

PX4's SIH applies plain linear drag, ``-SIH_KDV v`` (world frame, independent of thrust):
that is the model with ``thrust_scaled=False`` (isotropic, so body or world frame is the same).

The force is added to the acceleration fed forward: ``a_ff = a + R D(R^T v) / m`` with
``D = -drag``, so the thrust covers it (``flight.json`` records the coefficients used).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict

import numpy as np

from .... import _core


@dataclass(frozen=True)
class DragModel:
    """Coefficients: ``linear`` N/(m/s) at hover thrust, ``quadratic`` N/(m/s)^2;
    ``thrust_scaled``: the linear drag grows with sqrt(thrust / hover thrust) (rotor drag,
    ArduPilot's SITL) or not (PX4 SIH's linear drag)."""

    linear: float = 0.0
    quadratic: float = 0.0
    thrust_scaled: bool = True

    def __post_init__(self) -> None:
        for name in ("linear", "quadratic"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0.0):
                raise _core.InvalidParameterError(f"--drag: {name} must be a finite number >= 0, got {value!r}",
                                                  "--drag")

    @property
    def active(self) -> bool:
        return self.linear > 0.0 or self.quadratic > 0.0

    def force(self, velocity_w: np.ndarray, r_w: np.ndarray, thrust_ratio: float = 1.0) -> np.ndarray:
        """The drag force (W, N) on a body moving at ``velocity_w`` with attitude ``r_w``;
        ``thrust_ratio``: total thrust over hover thrust."""
        v_b = r_w.T @ np.asarray(velocity_w, dtype=float)
        scale = np.sqrt(max(thrust_ratio, 0.0)) if self.thrust_scaled else 1.0
        f_b = -self.linear * scale * v_b - self.quadratic * v_b * np.abs(v_b)
        return r_w @ f_b

    def as_dict(self) -> Dict[str, float]:
        return {"linear_n_per_m_s": self.linear, "quadratic_n_per_m2_s2": self.quadratic,
                "thrust_scaled": self.thrust_scaled}


#: ArduPilot's SITL quad (model-source/SIM_Frame.cpp defaults, air density at the SITL's home,
#: 488 m AMSL): momentum drag 4 x mdrag_coef sqrt(rho A_prop) sqrt(T_hover / 4) = 0.728 N/(m/s)
#: (mdrag_coef 0.2, A_prop = 0.385 / 4 m^2, rho 1.169 kg/m^3, T_hover = 29.4 N); bluff-body
#: 0.5 rho areaCd = 0.102 N/(m/s)^2 (areaCd 0.174 m^2 from refSpd 15.08 m/s at refAngle 45 deg).
ARDUCOPTER_SITL_DRAG = DragModel(linear=0.728, quadratic=0.102)
#: PX4 SIH's quadrotor: SIH_KDV = 1.0 N/(m/s), linear, world frame (docs/flying-px4.md measures
#: k = 1.02 1/s on the 1 kg vehicle).
PX4_SIH_DRAG = DragModel(linear=1.0, quadratic=0.0, thrust_scaled=False)
#: The drag model of a plan's vehicle preset (none for the others: the planner's model has no drag).
PRESET_DRAG = {"arducopter_sitl": ARDUCOPTER_SITL_DRAG, "px4_sih_quadx": PX4_SIH_DRAG}


def attitude_of_acceleration(acceleration_w: np.ndarray, yaw: float, gravity: float) -> np.ndarray:
    """``R`` whose z_B is along ``a + g e3`` with heading ``yaw`` (the flat output's attitude)."""
    thrust = np.asarray(acceleration_w, dtype=float) + np.array([0.0, 0.0, gravity])
    return np.asarray(_core.attitude_from_thrust_direction_and_yaw(thrust / np.linalg.norm(thrust), yaw))


def drag_acceleration(model: DragModel, velocity_w: np.ndarray, acceleration_w: np.ndarray, yaw: float,
                      mass: float, gravity: float) -> np.ndarray:
    """The acceleration (W) to add to a flat-output acceleration so that the thrust also
    cancels drag: ``-D / m`` at the plan's own attitude and thrust."""
    if not model.active:
        return np.zeros(3)
    r = attitude_of_acceleration(acceleration_w, yaw, gravity)
    ratio = float(np.linalg.norm(np.asarray(acceleration_w) + np.array([0.0, 0.0, gravity])) / gravity)
    return -model.force(velocity_w, r, ratio) / mass


__all__ = ["DragModel", "ARDUCOPTER_SITL_DRAG", "PX4_SIH_DRAG", "PRESET_DRAG", "drag_acceleration", "attitude_of_acceleration"]
