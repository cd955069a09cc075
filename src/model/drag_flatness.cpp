#include "aerograsp/model/drag_flatness.hpp"

#include <cmath>

#include "aerograsp/errors.hpp"

namespace aerograsp {
namespace {

constexpr double kStep = 1e-3;  // s, of the central differences
constexpr double kMinNorm = 1e-6;

// The flat state h seconds later along the Taylor expansion at sigma (snap held).
FlatState taylor(const FlatState& s, double h) {
    FlatState o = s;
    o.position = s.position + h * (s.velocity + h / 2 * (s.acceleration + h / 3 * (s.jerk + h / 4 * s.snap)));
    o.velocity = s.velocity + h * (s.acceleration + h / 2 * (s.jerk + h / 3 * s.snap));
    o.acceleration = s.acceleration + h * (s.jerk + h / 2 * s.snap);
    o.jerk = s.jerk + h * s.snap;
    o.yaw = s.yaw + h * (s.yaw_rate + h / 2 * s.yaw_acc);
    o.yaw_rate = s.yaw_rate + h * s.yaw_acc;
    return o;
}

Eigen::Vector3d skew_vee(const Eigen::Matrix3d& m) { return vee(0.5 * (m - m.transpose())); }

void require_drag(const Eigen::Vector3d& d) {
    for (int i = 0; i < 3; ++i) {
        require_finite(d[i], "drag");
        if (d[i] < 0.0) throw InvalidParameter("drag", "every coefficient must be >= 0");
    }
}

}  // namespace

Eigen::Matrix3d drag_attitude(const FlatState& s, const VehicleParams& v, const Eigen::Vector3d& d) {
    const Eigen::Vector3d specific = s.acceleration + v.gravity * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d alpha = specific + d.x() * s.velocity, beta = specific + d.y() * s.velocity;
    if (!(alpha.norm() > kMinNorm) || !(beta.norm() > kMinNorm))
        throw SingularConfiguration("drag flatness: no thrust direction (free fall)");
    const Eigen::Vector3d y_c(-std::sin(s.yaw), std::cos(s.yaw), 0.0);
    const Eigen::Vector3d x_b = y_c.cross(alpha);
    if (!(x_b.norm() > kMinNorm)) throw SingularConfiguration("drag flatness: alpha parallel to the yaw reference y_C");
    Eigen::Matrix3d R;
    R.col(0) = x_b.normalized();
    const Eigen::Vector3d y_b = beta.cross(R.col(0));
    if (!(y_b.norm() > kMinNorm)) throw SingularConfiguration("drag flatness: beta parallel to x_B");
    R.col(1) = y_b.normalized();
    R.col(2) = R.col(0).cross(R.col(1));
    return R;
}

FullState flat_to_full_state_with_drag(const FlatState& s, const VehicleParams& v, const Eigen::Vector3d& d) {
    require_drag(d);
    if (d.isZero(0.0)) return flat_to_full_state(s, v);
    FullState x;
    x.position = s.position;
    x.velocity = s.velocity;
    x.acceleration = s.acceleration;
    x.attitude = drag_attitude(s, v, d);
    const Eigen::Matrix3d ahead = drag_attitude(taylor(s, kStep), v, d);
    const Eigen::Matrix3d behind = drag_attitude(taylor(s, -kStep), v, d);
    const Eigen::Matrix3d Rt = x.attitude.transpose();
    // R^T R' = [omega]x and R^T R'' = [omega]x^2 + [omega']x, whose skew part is [omega']x.
    x.omega = skew_vee(Rt * (ahead - behind)) / (2.0 * kStep);
    x.omega_dot = skew_vee(Rt * (ahead - 2.0 * x.attitude + behind)) / (kStep * kStep);
    const Eigen::Vector3d specific = s.acceleration + v.gravity * Eigen::Vector3d::UnitZ();
    auto thrust_at = [&](const FlatState& f, const Eigen::Matrix3d& R) {
        return v.mass * R.col(2).dot(f.acceleration + v.gravity * Eigen::Vector3d::UnitZ() + d.z() * f.velocity);
    };
    x.thrust = v.mass * x.attitude.col(2).dot(specific + d.z() * s.velocity);
    x.thrust_rate = (thrust_at(taylor(s, kStep), ahead) - thrust_at(taylor(s, -kStep), behind)) / (2.0 * kStep);
    x.torque = v.inertia * x.omega_dot + x.omega.cross(v.inertia * x.omega);
    x.rotor_speeds = rotor_speeds_from_wrench(v, x.thrust, x.torque);
    return x;
}

}  // namespace aerograsp
