// Class II: vertical circular gripper-closure maneuver (Sec. III-B, eq. 13-15).
#pragma once

#include <vector>

#include "aerograsp/maneuvers/maneuver.hpp"

namespace aerograsp {

/// Class II: O_B stays in the vertical plane of azimuth zeta_g through O_T while its
/// zenith distance xi(t) obeys eq. (13), rho (xi'^2 sin b + xi'' cos b) = g sin(xi + b),
/// from xi(t_g) = xi_g, xi'(t_g) = xi_dot_g. Eq. (13) is integrated with Boost.Odeint's
/// Dormand-Prince stepper under error control.
class VerticalCircularManeuver final : public GraspManeuver {
public:
    /// Throws InvalidParameter for a non-finite value, beta = pi/2 (eq. 13 is then not
    /// an ODE: "gripper.beta"), duration < T_g^min ("duration"), or a duration longer
    /// than the thrust stays positive ("duration"; see max_admissible_duration).
    VerticalCircularManeuver(const VehicleParams& vehicle, const GripperParams& gripper,
                             double zeta_g, double xi_g, double xi_dot_g, double duration,
                             double start_time, const TargetMotion& target);

    /// Longest duration from (xi_g, xi_dot_g) over which u1 > 0 and, when
    /// `keep_rotor_bounds`, every rotor speed stays in [w_min, w_max]; searched up to
    /// `horizon` seconds (returned when nothing is violated before). 0 when the start
    /// itself violates a bound.
    static double max_admissible_duration(const VehicleParams& vehicle, const GripperParams& gripper,
                                          double xi_g, double xi_dot_g, bool keep_rotor_bounds = true,
                                          double horizon = 10.0);

    ManeuverKind kind() const override { return ManeuverKind::Vertical; }
    FlatState flat_state(double t) const override;
    ManeuverInputs closed_form_inputs(double t) const override;
    Eigen::Matrix3d attitude(double t) const override;
    Eigen::Vector3d body_rates(double t) const override;
    Eigen::Vector2d rotor_speed_range() const override;

    /// (xi, xi', xi'', xi''', xi'''') at time t.
    Eigen::Matrix<double, 5, 1> xi_derivatives(double t) const;
    double zeta_g() const { return zeta_g_; }
    double xi_g() const { return xi_g_; }
    double xi_dot_g() const { return xi_dot_g_; }

private:
    double zeta_g_, xi_g_, xi_dot_g_;
    double yaw_if_free_;
    // (tau, xi, xi') at every accepted step of the integration over [0, T_g]: evaluation
    // restarts the controlled stepper from the nearest checkpoint, so every sample has
    // the integrator's error control rather than an interpolant's.
    std::vector<Eigen::Vector3d> checkpoints_;
    Eigen::Vector2d rotor_speed_range_;  // over the checkpoints (at most 5 ms apart)
};

}  // namespace aerograsp
