#include "aerograsp/simulation/controller.hpp"

#include <cmath>

#include "aerograsp/errors.hpp"

namespace aerograsp {
namespace {

void require_positive_gains(const Eigen::Vector3d& k, const std::string& field) {
    for (int i = 0; i < 3; ++i) {
        require_finite(k[i], field);
        if (!(k[i] > 0.0)) throw InvalidParameter(field, "every gain must be > 0");
    }
}

// Feed-forward body rates and angular acceleration of the reference, from the flatness
// map; a singular reference (free fall) has none, and the feedback alone acts.
void feed_forward(const FlatState& reference, const VehicleParams& v, Eigen::Vector3d& omega,
                  Eigen::Vector3d& omega_dot) {
    try {
        const FullState x = flat_to_full_state(reference, v);
        omega = x.omega;
        omega_dot = x.omega_dot;
    } catch (const SingularConfiguration&) {
        omega.setZero();
        omega_dot.setZero();
    }
}

}  // namespace

void GeometricControllerGains::validate() const {
    require_positive_gains(position, "controller.position");
    require_positive_gains(velocity, "controller.velocity");
    require_positive_gains(attitude, "controller.attitude");
    require_positive_gains(angular_rate, "controller.angular_rate");
    for (int i = 0; i < 3; ++i) {
        require_finite(position_integral[i], "controller.position_integral");
        if (position_integral[i] < 0.0) throw InvalidParameter("controller.position_integral", "must be >= 0");
    }
    require_finite(integral_limit, "controller.integral_limit");
    if (!(integral_limit > 0.0)) throw InvalidParameter("controller.integral_limit", "must be > 0");
}

GeometricControllerGains GeometricControllerGains::for_vehicle(const VehicleParams& vehicle) {
    const VehicleParams reference = default_vehicle();
    GeometricControllerGains g;
    g.position *= vehicle.mass / reference.mass;
    g.velocity *= vehicle.mass / reference.mass;
    g.position_integral *= vehicle.mass / reference.mass;
    const Eigen::Vector3d scale = vehicle.inertia.diagonal().cwiseQuotient(reference.inertia.diagonal());
    g.attitude = g.attitude.cwiseProduct(scale);
    g.angular_rate = g.angular_rate.cwiseProduct(scale);
    return g;
}

GeometricController::GeometricController(const VehicleParams& vehicle, const GeometricControllerGains& gains)
    : vehicle_(vehicle), gains_(gains) {
    vehicle_.validate();
    gains_.validate();
}

Eigen::Vector3d GeometricController::integrate_position_error(const Eigen::Vector3d& integral,
                                                              const Eigen::Vector3d& position_error, double dt) const {
    const double limit = gains_.integral_limit;
    return (integral + position_error * dt).cwiseMax(-limit).cwiseMin(limit);
}

ControlOutput GeometricController::compute(const RigidBodyState& x, const FlatState& r,
                                           const Eigen::Vector3d& position_error_integral) const {
    const VehicleParams& v = vehicle_;
    const Eigen::Vector3d e3 = Eigen::Vector3d::UnitZ();
    ControlOutput out;
    out.position_error = x.position - r.position;
    const Eigen::Vector3d velocity_error = x.velocity - r.velocity;

    // Translational loop: the desired force, its projection on the current thrust axis.
    const Eigen::Vector3d force = -gains_.position.cwiseProduct(out.position_error) -
                                  gains_.velocity.cwiseProduct(velocity_error) -
                                  gains_.position_integral.cwiseProduct(position_error_integral) +
                                  v.mass * (r.acceleration + v.gravity * e3);
    out.thrust = force.dot(x.attitude.col(2));

    // Desired attitude: thrust axis along the desired force, heading from the reference
    // yaw with the same construction as the flatness map (CONVENTIONS.md).
    const Eigen::Vector3d b3 = force.norm() > 1e-9 ? Eigen::Vector3d(force.normalized()) : e3;
    try {
        out.desired_attitude = attitude_from_thrust_direction_and_yaw(b3, r.yaw);
    } catch (const SingularConfiguration&) {  // b3 along the yaw reference: keep the heading
        out.desired_attitude = attitude_from_thrust_direction_and_yaw(b3, r.yaw + 1e-3);
    }
    const Eigen::Matrix3d& Rd = out.desired_attitude;
    const Eigen::Matrix3d& R = x.attitude;

    Eigen::Vector3d omega_d, omega_dot_d;
    feed_forward(r, v, omega_d, omega_dot_d);
    out.attitude_error = 0.5 * vee(Rd.transpose() * R - R.transpose() * Rd);
    const Eigen::Matrix3d RtRd = R.transpose() * Rd;
    const Eigen::Vector3d rate_error = x.omega - RtRd * omega_d;
    const Eigen::Vector3d& w = x.omega;
    out.torque = -gains_.attitude.cwiseProduct(out.attitude_error) - gains_.angular_rate.cwiseProduct(rate_error) +
                 w.cross(v.inertia * w) - v.inertia * (hat(w) * RtRd * omega_d - RtRd * omega_dot_d);

    // Allocation with per-rotor saturation of the squared speeds.
    const Eigen::Vector4d squared = squared_rotor_speeds(v, out.thrust, out.torque);
    const double lo = v.rotor_speed_min * v.rotor_speed_min, hi = v.rotor_speed_max * v.rotor_speed_max;
    const Eigen::Vector4d clamped = squared.cwiseMax(lo).cwiseMin(hi);
    out.saturated = (clamped - squared).cwiseAbs().maxCoeff() > 0.0;
    out.rotor_speeds = clamped.cwiseSqrt();
    return out;
}

}  // namespace aerograsp
