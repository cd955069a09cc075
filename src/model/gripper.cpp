#include "aerograsp/model/gripper.hpp"

#include <cmath>
#include <sstream>

#include "aerograsp/errors.hpp"

namespace aerograsp {
namespace {

std::string got(double value) {
    std::ostringstream s;
    s << "got " << value;
    return s.str();
}

}  // namespace

void GripperParams::validate() const {
    require_finite(alpha, "gripper.alpha");
    require_finite(beta, "gripper.beta");
    require_finite(rho, "gripper.rho");
    require_finite(grasp_time_min, "gripper.grasp_time_min");
    if (beta < 0.0 || beta > M_PI) throw InvalidParameter("gripper.beta", "must be in [0, pi], " + got(beta));
    if (rho <= 0.0) throw InvalidParameter("gripper.rho", "must be > 0, " + got(rho));
    if (grasp_time_min <= 0.0)
        throw InvalidParameter("gripper.grasp_time_min", "must be > 0, " + got(grasp_time_min));
}

Eigen::Vector3d GripperParams::offset_body() const {
    return rho * Eigen::Vector3d(std::sin(beta) * std::cos(alpha), std::sin(beta) * std::sin(alpha), std::cos(beta));
}

Eigen::Vector3d GripperParams::position_world(const Eigen::Vector3d& position, const Eigen::Matrix3d& R) const {
    return position + R * offset_body();
}

Eigen::Vector3d GripperParams::velocity_world(const Eigen::Vector3d& velocity, const Eigen::Matrix3d& R,
                                              const Eigen::Vector3d& omega) const {
    return velocity + R * omega.cross(offset_body());
}

}  // namespace aerograsp
