// Differential flatness of the quadrotor (Sec. IV-A): the flat outputs sigma = (r, psi)
// and their derivatives determine the whole state and the inputs, and back.
#pragma once

#include <Eigen/Dense>

#include "aerograsp/model/vehicle.hpp"

namespace aerograsp {

/// Flat outputs and their derivatives at one instant: body position r (W) up to snap,
/// yaw psi (Z-Y-X Euler yaw, docs/conventions.md) up to its second derivative.
struct FlatState {
    Eigen::Vector3d position = Eigen::Vector3d::Zero();      ///< m
    Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      ///< m/s
    Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  ///< m/s^2
    Eigen::Vector3d jerk = Eigen::Vector3d::Zero();          ///< m/s^3
    Eigen::Vector3d snap = Eigen::Vector3d::Zero();          ///< m/s^4
    double yaw = 0.0;        ///< rad
    double yaw_rate = 0.0;   ///< rad/s
    double yaw_acc = 0.0;    ///< rad/s^2
};

/// Everything the flat outputs determine: state, its derivatives and the inputs.
struct FullState {
    Eigen::Vector3d position = Eigen::Vector3d::Zero();      ///< W, m
    Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      ///< W, m/s
    Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  ///< W, m/s^2
    Eigen::Matrix3d attitude = Eigen::Matrix3d::Identity();  ///< R = W_R_B
    Eigen::Vector3d omega = Eigen::Vector3d::Zero();         ///< body rates (p, q, r) in B, rad/s
    Eigen::Vector3d omega_dot = Eigen::Vector3d::Zero();     ///< body angular acceleration in B, rad/s^2
    double thrust = 0.0;                                     ///< u1, N
    double thrust_rate = 0.0;                                ///< du1/dt, N/s
    Eigen::Vector3d torque = Eigen::Vector3d::Zero();        ///< (u2, u3, u4), N m, eq. (3)
    Eigen::Vector4d rotor_speeds = Eigen::Vector4d::Zero();  ///< w1..w4, rad/s (signed: negative = unproducible)
};

/// Flatness map sigma -> (state, inputs). Throws SingularConfiguration where it is not
/// defined: specific thrust |a + g e3| below 1e-6 m/s^2 (free fall), or z_B within 1e-6
/// rad of the yaw reference y_C so that x_B has no direction.
FullState flat_to_full_state(const FlatState& sigma, const VehicleParams& v);

/// Only the rotor speeds of flat_to_full_state (the hot path of feasibility checks).
Eigen::Vector4d flat_to_rotor_speeds(const FlatState& sigma, const VehicleParams& v);

/// A boundary state as a user or a flight stack knows it.
struct BoundaryState {
    Eigen::Vector3d position = Eigen::Vector3d::Zero();      ///< m, W
    Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      ///< m/s, W
    Eigen::Matrix3d attitude = Eigen::Matrix3d::Identity();  ///< R = W_R_B
    Eigen::Vector3d omega = Eigen::Vector3d::Zero();         ///< rad/s, body frame
    double thrust = 0.0;        ///< u1, N (> 0)
    double thrust_rate = 0.0;   ///< du1/dt, N/s
};

/// Inverse map at a boundary: (r, v, R, omega, u1, du1) -> (r, r', r'', r''', psi, psi').
/// Snap and yaw_acc of the result are zero (not determined by the state). Throws
/// SingularConfiguration when u1 <= 0, when x_B is vertical (yaw undefined) or when
/// z_B points downwards (the yaw convention cannot represent the attitude), and
/// InvalidParameter when R is not a rotation matrix.
FlatState flat_state_from_boundary(const BoundaryState& x, const VehicleParams& v);

/// The flat state of the same boundary: a full state x -> BoundaryState, for round trips.
BoundaryState boundary_from_full_state(const FullState& x);

/// Yaw psi = atan2(R10, R00) and its first two time derivatives, given the body rates
/// omega and their derivative omega_dot (both in B). Throws SingularConfiguration when
/// x_B is vertical.
Eigen::Vector3d yaw_derivatives(const Eigen::Matrix3d& R, const Eigen::Vector3d& omega,
                                const Eigen::Vector3d& omega_dot);

/// Attitude from a thrust direction z_B and a yaw psi (docs/conventions.md construction).
/// Throws SingularConfiguration when z_B is parallel to y_C.
Eigen::Matrix3d attitude_from_thrust_direction_and_yaw(const Eigen::Vector3d& z_body, double yaw);

}  // namespace aerograsp
