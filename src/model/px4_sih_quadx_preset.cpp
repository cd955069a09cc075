// PX4's SIH quadrotor (simulator_sih, SIH_VEHICLE_TYPE 0) in the paper's model.
//
// SIH, with motor commands u_i in [0, 1] (after a first-order lag SIH_T_TAU = 0.05 s), applies
// the thrust T = SIH_T_MAX sum(u_i) (linear in u), an X frame's roll/pitch torques
// SIH_L_ROLL SIH_T_MAX (...), the yaw torque SIH_Q_MAX (u0 + u1 - u2 - u3), a linear drag
// -SIH_KDV v and WGS84 gravity at SIH_LOC_LAT0. Its defaults, read over MAVLink from the SITL:
// SIH_MASS 1.0 kg, SIH_IXX/IYY/IZZ 0.025/0.025/0.030 kg m^2, SIH_T_MAX 5.0 N per rotor,
// SIH_Q_MAX 0.1 N m, SIH_L_ROLL = SIH_L_PITCH 0.2 m, SIH_KDV 1.0 N/(m/s), latitude 47.3977 deg.
//
// Onto F_i = k_f w_i^2 (eq. 1) with w = w_max sqrt(u), w_max = 10000 rpm (the rpm SIH reports
// at u = 1): k_f = SIH_T_MAX / w_max^2 and k_m = SIH_Q_MAX / w_max^2 reproduce SIH's thrust and
// yaw torque exactly. w_min is the speed of u = MPC_THR_MIN = 0.12, PX4's least collective
// thrust in flight (conservative per rotor). The arm is SIH_L_ROLL: our "+" allocation then
// needs at least the per-rotor thrust change that SIH's X frame needs for any roll/pitch
// torque (at most twice it), so what is feasible for the model is feasible for SIH.
// Checked by identification flights on the SITL (tools/sitl/px4_sih_identify.py,
// docs/flying-px4.md): hover thrust 0.492 of full (model 0.490), full-throttle climb
// dv/dt = 9.73 - 1.02 v (model at the motors' measured mean command: 9.73 - 1.00 v).
//
// Envelope: the tilt PX4 allows by default (MPC_TILTMAX_AIR 45 deg; fly --configure-autopilot
// raises it to the plan's tilt + 10 deg anyway) and 5 m/s, where SIH's drag (not in the
// planner's model) takes 5 N of the 20 N of thrust - beyond it the velocity loop runs out of
// the thrust margin it needs to make up for it.
#include "px4_sih_quadx_preset.hpp"

#include <cmath>

namespace aerograsp {

VehiclePreset px4_sih_quadx_preset() {
    constexpr double kPi = 3.14159265358979323846;
    const double w_max = 10000.0 * 2.0 * kPi / 60.0;  // rad/s at u = 1
    const double t_max = 5.0, q_max = 0.1, thr_min = 0.12;
    VehicleParams v;
    v.mass = 1.0;
    v.inertia = Eigen::Vector3d(0.025, 0.025, 0.030).asDiagonal();
    v.arm_length = 0.2;
    v.k_f = t_max / (w_max * w_max);
    v.k_m = q_max / (w_max * w_max);
    v.rotor_speed_min = w_max * std::sqrt(thr_min);
    v.rotor_speed_max = w_max;
    v.gravity = 9.8084;  // WGS84 normal gravity at 47.3977 deg
    FlightLimits limits;
    limits.max_tilt = 45.0 * kPi / 180.0;
    limits.max_speed = 5.0;
    return {"px4_sih_quadx",
            "PX4's SIH quadrotor (SIH_* defaults, 1 kg, 4 x 5 N); envelope: 45 deg tilt, 5 m/s",
            v, limits};
}

}  // namespace aerograsp
