// Gripper geometry of Sec. II: the grasp point O_G rigidly attached to the body.
#pragma once

#include <Eigen/Dense>

namespace aerograsp {

/// Position of O_G in B in spherical coordinates, and the closure time of the gripper.
struct GripperParams {
    double alpha = 0.7853981633974483;  ///< rad, azimuth of O_G in B
    double beta = 2.6;                  ///< rad, zenith distance of O_G from z_B, in [0, pi]
    double rho = 0.35;                  ///< m, distance |O_B O_G| > 0
    double grasp_time_min = 0.5;        ///< s, T_g^min > 0: time the gripper needs to close

    /// Throws InvalidParameter (field "gripper.<name>") unless every value is finite,
    /// beta in [0, pi], rho > 0 and grasp_time_min > 0.
    void validate() const;

    /// r_G^B = rho (sin b cos a, sin b sin a, cos b), m.
    Eigen::Vector3d offset_body() const;

    /// O_G in W for the body at `position` with attitude R, eq. (5).
    Eigen::Vector3d position_world(const Eigen::Vector3d& position, const Eigen::Matrix3d& R) const;

    /// Velocity of O_G in W, eq. (4)/(6); omega is the body rate in B.
    Eigen::Vector3d velocity_world(const Eigen::Vector3d& velocity, const Eigen::Matrix3d& R,
                                   const Eigen::Vector3d& omega) const;
};

}  // namespace aerograsp
