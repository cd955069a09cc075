"""The ``px4_sih_quadx`` vehicle preset: PX4's SIH quadrotor (``../shared/sitl/px4``) in our model.

SIH (PX4 ``simulator_sih``, quadrotor) computes, with the motor commands ``u_i`` in [0, 1]
after a first-order lag of SIH_T_TAU = 0.05 s: the thrust ``T = SIH_T_MAX * sum(u_i)``
(linear in u), roll/pitch torques ``SIH_L_ROLL * SIH_T_MAX * (...)`` of an X frame, yaw torque
``SIH_Q_MAX * (+u0 + u1 - u2 - u3)``, a linear drag ``-SIH_KDV v`` and WGS84 gravity at
SIH_LOC_LAT0. Its default parameters, read over MAVLink from the SITL (PARAM_REQUEST_READ):
SIH_MASS 1.0 kg, SIH_IXX/IYY/IZZ 0.025/0.025/0.030 kg m^2, SIH_T_MAX 5.0 N per rotor,
SIH_Q_MAX 0.1 N m, SIH_L_ROLL = SIH_L_PITCH 0.2 m, SIH_KDV 1.0 N/(m/s), SIH_LOC_LAT0 47.3977 deg.

Mapped onto the paper's ``F_i = k_f w_i^2`` (eq. 1): ``w = w_max sqrt(u)`` with
``w_max`` = 10000 rpm (1047.2 rad/s, the rpm SIH reports for u = 1), so
``k_f = SIH_T_MAX / w_max^2`` and ``k_m = SIH_Q_MAX / w_max^2`` reproduce SIH's thrust and yaw
torque exactly. ``w_min`` is the speed of ``u = MPC_THR_MIN`` = 0.12, PX4's smallest collective
thrust in flight (conservative per rotor). The arm length is SIH_L_ROLL: our model's "+"
allocation then needs at least the per-rotor thrust change SIH's X frame needs for any
roll/pitch torque (at most twice it), so a plan feasible for the model is feasible for SIH.
Gravity: WGS84 normal gravity at 47.3977 deg, 9.8084 m/s^2.

Checked by identification flights on the SITL (tools/px4_sih_identify.py, docs/flying-px4.md):
hover thrust 0.492 of full (model: m g / (4 T_max) = 0.490); full-throttle climb
dv/dt = 9.73 - 1.02 v (model with the motors' measured mean command 0.977: 9.73 - 1.00 v);
steady tilt 16.3 deg at 2.76 m/s (atan(K_dv v / (m g)) = 15.7 deg).

The drag is not in the planner's model; it is left to the autopilot's velocity loop
(feeding it forward did not help on this SITL, docs/flying-px4.md).
"""
from __future__ import annotations

import math
from typing import Dict

#: rad/s at u = 1 (SIH reports 10000 rpm there).
W_MAX = 10000.0 * 2.0 * math.pi / 60.0
T_MAX = 5.0      # N per rotor, SIH_T_MAX
Q_MAX = 0.1      # N m per rotor, SIH_Q_MAX
THR_MIN = 0.12   # MPC_THR_MIN

PX4_SIH_QUADX: Dict[str, object] = {
    "mass": 1.0,
    "inertia": [[0.025, 0.0, 0.0], [0.0, 0.025, 0.0], [0.0, 0.0, 0.030]],
    "arm_length": 0.2,
    "k_f": T_MAX / W_MAX ** 2,
    "k_m": Q_MAX / W_MAX ** 2,
    "rotor_speed_min": W_MAX * math.sqrt(THR_MIN),
    "rotor_speed_max": W_MAX,
    "gravity": 9.8084,
}

__all__ = ["PX4_SIH_QUADX", "W_MAX"]
