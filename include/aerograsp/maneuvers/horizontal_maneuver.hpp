// Class I: horizontal circular gripper-closure maneuver (Sec. III-A, eq. 9-12, 16).
#pragma once

#include "aerograsp/maneuvers/maneuver.hpp"

namespace aerograsp {

/// Class I: O_B turns about the vertical through O_T at a constant rate Omega with
/// constant zenith distance xi_g; zeta(t) = zeta_g + Omega (t - t_g).
class HorizontalCircularManeuver final : public GraspManeuver {
public:
    /// `omega_sign` >= 0 picks Omega >= 0 (counter-clockwise seen from above), < 0 the
    /// other branch of eq. (10). Throws InvalidParameter when xi_g is outside the
    /// admissible interval of eq. (16) ("xi_g"), when duration < T_g^min ("duration"),
    /// or when any parameter is not finite. With beta = pi only hovering (xi_g = 0) is
    /// admissible; zeta_g then fixes the yaw of the grasp.
    HorizontalCircularManeuver(const VehicleParams& vehicle, const GripperParams& gripper,
                               double zeta_g, double xi_g, int omega_sign, double duration,
                               double start_time, const TargetMotion& target);

    /// Admissible xi_g of eq. (16): (lower, upper] with lower = max(0, pi/2 - beta) and
    /// upper = pi - beta. For beta = pi the set is the single hovering point {0}.
    static Eigen::Vector2d admissible_xi_interval(double beta);

    ManeuverKind kind() const override;
    FlatState flat_state(double t) const override;
    ManeuverInputs closed_form_inputs(double t) const override;
    Eigen::Matrix3d attitude(double t) const override;
    Eigen::Vector3d body_rates(double t) const override;
    Eigen::Vector2d rotor_speed_range() const override;

    double omega() const { return omega_; }  ///< Omega, rad/s, eq. (10)
    double zeta_g() const { return zeta_g_; }
    double xi_g() const { return xi_g_; }

private:
    double zeta_g_, xi_g_, omega_;
    Eigen::Matrix3d attitude_at_start_;  // R(t_g); R(t) = Rz(Omega (t - t_g)) R(t_g)
    double yaw_at_start_;
    ManeuverInputs inputs_;  // constant over the maneuver
};

}  // namespace aerograsp
