#include "aerograsp/maneuvers/horizontal_maneuver.hpp"

#include <cmath>
#include <sstream>

#include "aerograsp/errors.hpp"

namespace aerograsp {
namespace {

constexpr double kAngleTolerance = 1e-12;  // rad: xi_g "at" an interval end

bool is_beta_pi(double beta) { return std::abs(beta - M_PI) <= kAngleTolerance; }

std::string interval_text(const Eigen::Vector2d& iv) {
    std::ostringstream s;
    s << "(" << iv[0] << ", " << iv[1] << "]";
    return s.str();
}

void check_admissible_xi(double xi_g, double beta) {
    const Eigen::Vector2d iv = HorizontalCircularManeuver::admissible_xi_interval(beta);
    std::ostringstream got;
    got << ", got " << xi_g;
    if (is_beta_pi(beta)) {
        if (std::abs(xi_g) > kAngleTolerance)
            throw InvalidParameter("xi_g", "with beta = pi only hovering (xi_g = 0) is admissible" + got.str());
        return;
    }
    if (!(xi_g > iv[0] && xi_g <= iv[1] + kAngleTolerance))
        throw InvalidParameter("xi_g", "must lie in the admissible interval " + interval_text(iv) + " of eq. (16)" +
                                           got.str());
}

// Eq. (10); zero on the hovering end of eq. (16), where tan(xi + beta) = 0.
double angular_rate(const VehicleParams& v, const GripperParams& g, double xi_g, int omega_sign) {
    const double upper = M_PI - g.beta;
    if (is_beta_pi(g.beta) || std::abs(xi_g - upper) <= kAngleTolerance) return 0.0;
    const double omega2 = -v.gravity * std::tan(xi_g + g.beta) / (g.rho * std::sin(xi_g));
    return (omega_sign >= 0 ? 1.0 : -1.0) * std::sqrt(std::max(omega2, 0.0));
}

Eigen::Matrix3d rotation_about_z(double angle) {
    return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

}  // namespace

HorizontalCircularManeuver::HorizontalCircularManeuver(const VehicleParams& vehicle, const GripperParams& gripper,
                                                       double zeta_g, double xi_g, int omega_sign,
                                                       double duration, double start_time,
                                                       const TargetMotion& target)
    : GraspManeuver(vehicle, gripper, start_time, duration, target), zeta_g_(zeta_g), xi_g_(xi_g) {
    require_finite(zeta_g, "zeta_g");
    require_finite(xi_g, "xi_g");
    check_admissible_xi(xi_g, gripper.beta);
    omega_ = angular_rate(vehicle, gripper, xi_g, omega_sign);
    attitude_at_start_ = grasp_attitude(gripper, zeta_g, xi_g, zeta_g);
    yaw_at_start_ = yaw_derivatives(attitude_at_start_, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero())[0];

    // The body turns rigidly about the world vertical at Omega, so omega = Omega R^T e3 is
    // constant in B, omega_dot = 0 and eq. (3) leaves only the gyroscopic term: this is
    // eq. (11) for a general inertia. The thrust is eq. (9).
    const Eigen::Vector3d w = body_rates(start_time);
    inputs_.thrust = -vehicle.mass * vehicle.gravity / std::cos(xi_g + gripper.beta);
    inputs_.torque = w.cross(vehicle.inertia * w);
    inputs_.rotor_speeds = rotor_speeds_from_wrench(vehicle, inputs_.thrust, inputs_.torque);
}

Eigen::Vector2d HorizontalCircularManeuver::admissible_xi_interval(double beta) {
    if (is_beta_pi(beta)) return {0.0, 0.0};
    return {std::max(0.0, M_PI / 2.0 - beta), M_PI - beta};
}

ManeuverKind HorizontalCircularManeuver::kind() const {
    return omega_ < 0.0 ? ManeuverKind::HorizontalCW : ManeuverKind::HorizontalCCW;
}

FlatState HorizontalCircularManeuver::flat_state(double t) const {
    const double tau = local_time(t);
    const double zeta = zeta_g_ + omega_ * tau;
    const Eigen::Vector3d e_rho(std::cos(zeta), std::sin(zeta), 0.0);
    const Eigen::Vector3d e_zeta(-std::sin(zeta), std::cos(zeta), 0.0);
    const double r = gripper_.rho * std::sin(xi_g_);  // radius of the horizontal circle
    const double w = omega_;

    FlatState s;
    s.position = target_.position + target_.velocity * tau + r * e_rho +
                 gripper_.rho * std::cos(xi_g_) * Eigen::Vector3d::UnitZ();
    s.velocity = target_.velocity + r * w * e_zeta;
    s.acceleration = -r * w * w * e_rho;
    s.jerk = -r * w * w * w * e_zeta;
    s.snap = r * w * w * w * w * e_rho;
    s.yaw = yaw_at_start_ + w * tau;  // continuous (not wrapped) so the transfers meet it smoothly
    s.yaw_rate = w;
    s.yaw_acc = 0.0;
    return s;
}

ManeuverInputs HorizontalCircularManeuver::closed_form_inputs(double t) const {
    local_time(t);
    return inputs_;
}

Eigen::Matrix3d HorizontalCircularManeuver::attitude(double t) const {
    return rotation_about_z(omega_ * local_time(t)) * attitude_at_start_;
}

Eigen::Vector3d HorizontalCircularManeuver::body_rates(double t) const {
    local_time(t);
    return omega_ * attitude_at_start_.transpose() * Eigen::Vector3d::UnitZ();
}

Eigen::Vector2d HorizontalCircularManeuver::rotor_speed_range() const {
    return {inputs_.rotor_speeds.minCoeff(), inputs_.rotor_speeds.maxCoeff()};
}

}  // namespace aerograsp
