// Quadrotor model of Sec. II: parameters, allocation matrix of eq. (1), rigid-body
// dynamics of eq. (2)-(3).
#pragma once

#include <cmath>

#include <Eigen/Dense>

namespace aerograsp {

/// Physical parameters of the quadrotor (SI units).
struct VehicleParams {
    double mass = 1.0;                                   ///< kg
    Eigen::Matrix3d inertia = Eigen::Vector3d(0.012, 0.012, 0.022).asDiagonal();  ///< kg m^2, body frame
    double arm_length = 0.23;                            ///< m, l in eq. (1)
    double k_f = 6.0e-6;                                 ///< N/(rad/s)^2, F_i = k_f w_i^2
    double k_m = 1.0e-7;                                 ///< N m/(rad/s)^2, M_i = k_m w_i^2
    double rotor_speed_min = 150.0;                      ///< rad/s, > 0
    double rotor_speed_max = 900.0;                      ///< rad/s
    double gravity = 9.81;                               ///< m/s^2

    /// Throws InvalidParameter (field "vehicle.<name>") unless every parameter is
    /// finite, mass > 0, inertia symmetric positive-definite, l, k_f, k_m > 0,
    /// 0 < w_min < w_max and hover is feasible: m g in [4 k_f w_min^2, 4 k_f w_max^2].
    void validate() const;

    /// Thrust-to-weight ratio at full rotor speed, 4 k_f w_max^2 / (m g).
    double thrust_to_weight() const;
    /// Rotor speed at which the four rotors together balance gravity, rad/s.
    double hover_rotor_speed() const;
};

/// The documented default vehicle: a 1 kg quadrotor of the size used in the paper's
/// simulations (see vehicle.cpp for where each number comes from).
VehicleParams default_vehicle();

/// Allocation matrix A of eq. (1): (u1, u2, u3, u4) = A (w1^2, w2^2, w3^2, w4^2).
Eigen::Matrix4d allocation_matrix(const VehicleParams& v);

/// Thrust u1 (N) and body torques (u2, u3, u4) (N m) produced by the rotor speeds w (rad/s).
Eigen::Vector4d wrench_from_rotor_speeds(const VehicleParams& v, const Eigen::Vector4d& w);

// The next three are defined here, inline: they end every rotor-speed evaluation of the
// feasibility checks and shape searches, where a call into another translation unit and
// the Vector4d returned through memory cost about a tenth of the flatness map.

/// Squared rotor speeds A^{-1} u needed for the wrench u = (u1, tau); entries can be
/// negative when the wrench is not producible. A^{-1} in closed form: the structure of
/// eq. (1) decouples into sum/difference pairs, so no matrix factorization is needed.
inline Eigen::Vector4d squared_rotor_speeds(const VehicleParams& v, double thrust, const Eigen::Vector3d& torque) {
    const double a = thrust / (4.0 * v.k_f);
    const double b = torque.x() / (2.0 * v.k_f * v.arm_length);
    const double c = torque.y() / (2.0 * v.k_f * v.arm_length);
    const double d = torque.z() / (4.0 * v.k_m);
    return {a - c + d, a + b - d, a + c + d, a - b - d};
}

/// Signed rotor speeds sign(s) sqrt(|s|) of the squared speeds s: monotonic in s, so a
/// negative entry (an unproducible wrench) is reported below w_min rather than as NaN.
inline Eigen::Vector4d signed_sqrt(const Eigen::Vector4d& s) {
    Eigen::Vector4d w;
    for (int i = 0; i < 4; ++i) w[i] = std::copysign(std::sqrt(std::abs(s[i])), s[i]);
    return w;
}

/// Rotor speeds (rad/s, signed as in signed_sqrt) for the wrench (u1, tau).
inline Eigen::Vector4d rotor_speeds_from_wrench(const VehicleParams& v, double thrust, const Eigen::Vector3d& torque) {
    return signed_sqrt(squared_rotor_speeds(v, thrust, torque));
}

/// Full rigid-body state of eq. (2)-(3), in W except omega (body frame B).
struct RigidBodyState {
    Eigen::Vector3d position = Eigen::Vector3d::Zero();   ///< m
    Eigen::Vector3d velocity = Eigen::Vector3d::Zero();   ///< m/s
    Eigen::Matrix3d attitude = Eigen::Matrix3d::Identity();  ///< R = W_R_B
    Eigen::Vector3d omega = Eigen::Vector3d::Zero();      ///< rad/s, body frame
};

/// Time derivative of a RigidBodyState.
struct RigidBodyStateDot {
    Eigen::Vector3d velocity;       ///< dr/dt
    Eigen::Vector3d acceleration;   ///< d2r/dt2, eq. (2)
    Eigen::Matrix3d attitude_rate;  ///< dR/dt = R [omega]x
    Eigen::Vector3d omega_dot;      ///< eq. (3)
};

/// Right-hand side of eq. (2)-(3) for thrust u1 (N) and body torque tau (N m).
RigidBodyStateDot dynamics(const VehicleParams& v, const RigidBodyState& x, double thrust,
                           const Eigen::Vector3d& torque);

/// Skew-symmetric matrix [a]x with [a]x b = a x b.
Eigen::Matrix3d hat(const Eigen::Vector3d& a);
/// Inverse of hat() for a (nearly) skew-symmetric matrix.
Eigen::Vector3d vee(const Eigen::Matrix3d& m);

}  // namespace aerograsp
