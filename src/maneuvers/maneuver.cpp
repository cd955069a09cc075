#include "aerograsp/maneuvers/maneuver.hpp"

#include <cmath>
#include <sstream>

#include "aerograsp/errors.hpp"

namespace aerograsp {

std::string to_string(ManeuverKind kind) {
    switch (kind) {
        case ManeuverKind::HorizontalCCW: return "horizontal_ccw";
        case ManeuverKind::HorizontalCW: return "horizontal_cw";
        case ManeuverKind::Vertical: return "vertical";
    }
    return "unknown";
}

ManeuverKind maneuver_kind_from_string(const std::string& name) {
    if (name == "horizontal_ccw") return ManeuverKind::HorizontalCCW;
    if (name == "horizontal_cw") return ManeuverKind::HorizontalCW;
    if (name == "vertical") return ManeuverKind::Vertical;
    throw InvalidParameter("planner.maneuvers",
                           "unknown maneuver '" + name + "' (expected horizontal_ccw, horizontal_cw or vertical)");
}

GraspManeuver::GraspManeuver(const VehicleParams& vehicle, const GripperParams& gripper, double start_time,
                             double duration, const TargetMotion& target)
    : vehicle_(vehicle), gripper_(gripper), start_time_(start_time), duration_(duration), target_(target) {
    vehicle_.validate();
    gripper_.validate();
    require_finite(start_time, "start_time");
    require_finite(duration, "duration");
    for (int i = 0; i < 3; ++i) {
        require_finite(target.position[i], "target.position");
        require_finite(target.velocity[i], "target.velocity");
    }
    if (duration < gripper.grasp_time_min * (1.0 - 1e-12)) {
        std::ostringstream msg;
        msg << "must be >= gripper.grasp_time_min = " << gripper.grasp_time_min << " s, got " << duration;
        throw InvalidParameter("duration", msg.str());
    }
}

double GraspManeuver::local_time(double t) const {
    require_finite(t, "t");
    constexpr double kSlack = 1e-9;  // s: lets callers sample exactly at computed end times
    if (t < start_time_ - kSlack || t > end_time() + kSlack) {
        std::ostringstream msg;
        msg << "must lie in the maneuver window [" << start_time_ << ", " << end_time() << "] s, got " << t;
        throw InvalidParameter("t", msg.str());
    }
    return std::min(std::max(t - start_time_, 0.0), duration_);
}

Eigen::Vector3d GraspManeuver::target_position(double t) const {
    return target_.position + target_.velocity * local_time(t);
}

bool GraspManeuver::respects_rotor_bounds() const {
    const Eigen::Vector2d range = rotor_speed_range();
    return range[0] >= vehicle_.rotor_speed_min && range[1] <= vehicle_.rotor_speed_max;
}

// Two frames related by R: in B the pair (e3, g_perp) with g_perp = (cos a, sin a, 0), in W
// the pair (z_B, d_perp) with d the unit vector from O_B to O_T. Both pairs span the same
// angle beta with the gripper, so R = [z_B d_perp z_B x d_perp] [e3 g_perp e3 x g_perp]^T
// maps e3 to z_B and r_G^B to rho d exactly.
Eigen::Matrix3d grasp_attitude(const GripperParams& gripper, double zeta, double xi, double yaw_if_free) {
    const double beta = gripper.beta;
    const Eigen::Vector3d e_rho(std::cos(zeta), std::sin(zeta), 0.0);
    const Eigen::Vector3d e3 = Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d z_body = -std::sin(xi + beta) * e_rho - std::cos(xi + beta) * e3;
    if (std::sin(beta) < 1e-9) return attitude_from_thrust_direction_and_yaw(z_body, yaw_if_free);

    const Eigen::Vector3d d = -(std::sin(xi) * e_rho + std::cos(xi) * e3);
    const Eigen::Vector3d d_perp = (d - d.dot(z_body) * z_body).normalized();
    const Eigen::Vector3d g_perp(std::cos(gripper.alpha), std::sin(gripper.alpha), 0.0);
    Eigen::Matrix3d world, body;
    world << z_body, d_perp, z_body.cross(d_perp);
    body << e3, g_perp, e3.cross(g_perp);
    return world * body.transpose();
}

}  // namespace aerograsp
