#include "aerograsp/simulation/controller.hpp"

#include <cmath>

#include "aerograsp/errors.hpp"
#include "aerograsp/model/drag_flatness.hpp"

namespace aerograsp {
namespace {

void require_positive_gains(const Eigen::Vector3d& k, const std::string& field) {
    for (int i = 0; i < 3; ++i) {
        require_finite(k[i], field);
        if (!(k[i] > 0.0)) throw InvalidParameter(field, "every gain must be > 0");
    }
}

// The reference's feed-forward: body rates and angular acceleration, and the drag
// acceleration R D R^T v the thrust must also overcome, from the flatness map (with rotor
// drag when the options assume some). A singular reference (free fall) has none, and the
// feedback alone acts.
struct FeedForward {
    Eigen::Vector3d omega = Eigen::Vector3d::Zero(), omega_dot = Eigen::Vector3d::Zero();
    Eigen::Vector3d drag_acceleration = Eigen::Vector3d::Zero();
    double thrust = 0.0;
    Eigen::Vector3d torque = Eigen::Vector3d::Zero();
    bool valid = false;
};

FeedForward feed_forward(const FlatState& reference, const VehicleParams& v, const Eigen::Vector3d& drag) {
    FeedForward f;
    try {
        const FullState x = flat_to_full_state_with_drag(reference, v, drag);
        f.omega = x.omega;
        f.omega_dot = x.omega_dot;
        f.drag_acceleration = x.attitude * drag.asDiagonal() * x.attitude.transpose() * reference.velocity;
        f.thrust = x.thrust;
        f.torque = x.torque;
        f.valid = true;
    } catch (const SingularConfiguration&) {
    }
    return f;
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

void ControllerOptions::validate() const {
    for (int i = 0; i < 3; ++i) {
        require_finite(drag[i], "controller.drag");
        if (drag[i] < 0.0) throw InvalidParameter("controller.drag", "every coefficient must be >= 0");
    }
    require_finite(motor_time_constant, "controller.motor_time_constant");
    if (motor_time_constant < 0.0) throw InvalidParameter("controller.motor_time_constant", "must be >= 0");
}

GeometricController::GeometricController(const VehicleParams& vehicle, const GeometricControllerGains& gains,
                                         const ControllerOptions& options)
    : vehicle_(vehicle), gains_(gains), options_(options) {
    vehicle_.validate();
    gains_.validate();
    options_.validate();
}

Eigen::Vector3d GeometricController::integrate_position_error(const Eigen::Vector3d& integral,
                                                              const Eigen::Vector3d& position_error, double dt) const {
    const double limit = gains_.integral_limit;
    return (integral + position_error * dt).cwiseMax(-limit).cwiseMin(limit);
}

Eigen::Vector3d GeometricController::integrate_position_error(const Eigen::Vector3d& integral,
                                                              const Eigen::Vector3d& position_error, double dt,
                                                              const ControlOutput& last) const {
    if (options_.anti_windup && (last.thrust_limited || last.attitude_limited)) return integral;
    return integrate_position_error(integral, position_error, dt);
}

ControlOutput GeometricController::compute(const RigidBodyState& x, const FlatState& r,
                                           const Eigen::Vector3d& position_error_integral,
                                           const std::optional<FlatState>& ahead) const {
    const VehicleParams& v = vehicle_;
    const Eigen::Vector3d e3 = Eigen::Vector3d::UnitZ();
    ControlOutput out;
    out.position_error = x.position - r.position;
    const Eigen::Vector3d velocity_error = x.velocity - r.velocity;
    const FeedForward ff = feed_forward(r, v, options_.drag);

    // Translational loop: the desired force, its projection on the current thrust axis.
    const Eigen::Vector3d force = -gains_.position.cwiseProduct(out.position_error) -
                                  gains_.velocity.cwiseProduct(velocity_error) -
                                  gains_.position_integral.cwiseProduct(position_error_integral) +
                                  v.mass * (r.acceleration + v.gravity * e3 + ff.drag_acceleration);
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

    const Eigen::Vector3d& omega_d = ff.omega;
    const Eigen::Vector3d& omega_dot_d = ff.omega_dot;
    out.attitude_error = 0.5 * vee(Rd.transpose() * R - R.transpose() * Rd);
    const Eigen::Matrix3d RtRd = R.transpose() * Rd;
    const Eigen::Vector3d rate_error = x.omega - RtRd * omega_d;
    const Eigen::Vector3d& w = x.omega;
    out.torque = -gains_.attitude.cwiseProduct(out.attitude_error) - gains_.angular_rate.cwiseProduct(rate_error) +
                 w.cross(v.inertia * w) - v.inertia * (hat(w) * RtRd * omega_d - RtRd * omega_dot_d);

    // Motor-lag feed-forward: rotors that lag by tau produce at t what was commanded about
    // tau earlier, so the feed-forward part of the wrench is commanded as the plan's wrench
    // at t + tau (the feedback reacts to what is measured now and is not shifted).
    if (options_.motor_time_constant > 0.0 && ahead && ff.valid) {
        const FeedForward later = feed_forward(*ahead, v, options_.drag);
        if (later.valid) {
            out.thrust += later.thrust - ff.thrust;
            out.torque += later.torque - ff.torque;
        }
    }

    const Allocation a = allocate_wrench(v, out.thrust, out.torque, options_.allocation);
    out.rotor_speeds = a.rotor_speeds;
    out.saturated = a.saturated;
    out.thrust_limited = a.thrust_limited;
    out.attitude_limited = a.attitude_limited;
    out.yaw_limited = a.yaw_limited;
    return out;
}

}  // namespace aerograsp
