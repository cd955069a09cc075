#include "aerograsp/model/flatness.hpp"

#include <cmath>

#include "aerograsp/errors.hpp"
#include "model/attitude_jet.hpp"
#include "model/lane_pair.hpp"

namespace aerograsp {
namespace {

using detail::kMinNormOfXb;

// The map's derivatives (attitude_jet.hpp) of a flat state.
detail::FlatJet<double> flat_jet(const FlatState& s) {
    return {s.acceleration, s.jerk, s.snap, s.yaw, s.yaw_rate, s.yaw_acc};
}

}  // namespace

FullState flat_to_full_state(const FlatState& sigma, const VehicleParams& v) {
    const detail::AttitudeJet<double> a = detail::attitude_jet<double, true>(flat_jet(sigma), v.gravity);
    FullState x;
    x.position = sigma.position;
    x.velocity = sigma.velocity;
    x.acceleration = sigma.acceleration;
    x.attitude = a.R;
    x.omega = a.omega;
    x.omega_dot = a.omega_dot;
    x.thrust = v.mass * a.specific_thrust;
    x.thrust_rate = v.mass * a.specific_thrust_rate;
    x.torque = detail::euler_torque<double>(v.inertia, a.omega, a.omega_dot);
    x.rotor_speeds = rotor_speeds_from_wrench(v, x.thrust, x.torque);
    return x;
}

Eigen::Vector4d flat_to_rotor_speeds(const FlatState& sigma, const VehicleParams& v) {
    const detail::AttitudeJet<double> a = detail::attitude_jet<double, false>(flat_jet(sigma), v.gravity);
    return rotor_speeds_from_wrench(v, v.mass * a.specific_thrust, detail::euler_torque<double>(v.inertia, a.omega, a.omega_dot));
}

namespace detail {

void flat_to_rotor_speeds_pair(const FlatState& a, const FlatState& b, const VehicleParams& v, Eigen::Vector4d& wa,
                               Eigen::Vector4d& wb) {
    const auto both = [](const Eigen::Vector3d& p, const Eigen::Vector3d& q) -> Vector3<LanePair> {
        return {LanePair(p.x(), q.x()), LanePair(p.y(), q.y()), LanePair(p.z(), q.z())};
    };
    const FlatJet<LanePair> s{both(a.acceleration, b.acceleration), both(a.jerk, b.jerk), both(a.snap, b.snap),
                              LanePair(a.yaw, b.yaw), LanePair(a.yaw_rate, b.yaw_rate), LanePair(a.yaw_acc, b.yaw_acc)};
    const AttitudeJet<LanePair> j = attitude_jet<LanePair, false>(s, v.gravity);
    const Vector3<LanePair> torque = euler_torque<LanePair>(v.inertia, j.omega, j.omega_dot);
    for (int lane = 0; lane < 2; ++lane) {
        const Eigen::Vector3d tau(torque.x().x(lane), torque.y().x(lane), torque.z().x(lane));
        (lane == 0 ? wa : wb) = rotor_speeds_from_wrench(v, v.mass * j.specific_thrust.x(lane), tau);
    }
}

}  // namespace detail

Eigen::Vector3d yaw_derivatives(const Eigen::Matrix3d& R, const Eigen::Vector3d& omega,
                                const Eigen::Vector3d& omega_dot) {
    // psi = atan2(b, a) with a = R00, b = R10; R' = R [w]x, R'' = R ([w]x^2 + [w']x).
    const Eigen::Matrix3d W = hat(omega);
    const Eigen::Matrix3d dR = R * W;
    const Eigen::Matrix3d ddR = R * (W * W + hat(omega_dot));
    const double a = R(0, 0), b = R(1, 0);
    const double da = dR(0, 0), db = dR(1, 0), dda = ddR(0, 0), ddb = ddR(1, 0);
    const double r2 = a * a + b * b;
    if (!(r2 > kMinNormOfXb * kMinNormOfXb))
        throw SingularConfiguration("yaw: x_B is vertical, the Z-Y-X yaw is undefined");
    const double yaw_rate = (a * db - b * da) / r2;
    const double yaw_acc = (a * ddb - b * dda) / r2 - 2.0 * yaw_rate * (a * da + b * db) / r2;
    return {std::atan2(b, a), yaw_rate, yaw_acc};
}

FlatState flat_state_from_boundary(const BoundaryState& x, const VehicleParams& v) {
    for (int i = 0; i < 3; ++i) {
        require_finite(x.position[i], "position");
        require_finite(x.velocity[i], "velocity");
        require_finite(x.omega[i], "omega");
    }
    for (int i = 0; i < 9; ++i) require_finite(x.attitude(i), "attitude");
    require_finite(x.thrust, "thrust");
    require_finite(x.thrust_rate, "thrust_rate");
    const Eigen::Matrix3d& R = x.attitude;
    if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 || R.determinant() < 0.0)
        throw InvalidParameter("attitude", "must be a rotation matrix (orthonormal, det = +1)");
    if (!(x.thrust > 0.0)) throw SingularConfiguration("boundary: thrust must be > 0 to define the flat state");
    const Eigen::Vector3d z = R.col(2);
    if (!(z.z() > 0.0))
        throw SingularConfiguration("boundary: z_B points downwards; the yaw convention cannot represent it");

    FlatState s;
    s.position = x.position;
    s.velocity = x.velocity;
    s.acceleration = x.thrust / v.mass * z - v.gravity * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d dz = R * x.omega.cross(Eigen::Vector3d::UnitZ());  // z_B' = R ([w]x e3)
    s.jerk = (x.thrust_rate * z + x.thrust * dz) / v.mass;
    const Eigen::Vector3d yaw = yaw_derivatives(R, x.omega, Eigen::Vector3d::Zero());
    s.yaw = yaw[0];
    s.yaw_rate = yaw[1];
    return s;
}

BoundaryState boundary_from_full_state(const FullState& x) {
    BoundaryState b;
    b.position = x.position;
    b.velocity = x.velocity;
    b.attitude = x.attitude;
    b.omega = x.omega;
    b.thrust = x.thrust;
    b.thrust_rate = x.thrust_rate;
    return b;
}

Eigen::Matrix3d attitude_from_thrust_direction_and_yaw(const Eigen::Vector3d& z_body, double yaw) {
    if (!(z_body.norm() > 0.0)) throw SingularConfiguration("attitude: the thrust direction is zero");
    const Eigen::Vector3d z = z_body.normalized();
    const Eigen::Vector3d y_c(-std::sin(yaw), std::cos(yaw), 0.0);
    const Eigen::Vector3d n = y_c.cross(z);
    if (!(n.norm() > kMinNormOfXb))
        throw SingularConfiguration("attitude: the thrust direction is parallel to the yaw reference y_C");
    Eigen::Matrix3d R;
    R.col(0) = n.normalized();
    R.col(1) = z.cross(R.col(0));
    R.col(2) = z;
    return R;
}

}  // namespace aerograsp
