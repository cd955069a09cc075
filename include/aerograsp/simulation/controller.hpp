// Geometric tracking controller on SE(3) (Lee, Leok and McClamroch, CDC 2010), written
// for the z-up world frame of docs/conventions.md, with flatness feed-forward.
#pragma once

#include <Eigen/Dense>

#include "aerograsp/model/flatness.hpp"
#include "aerograsp/model/vehicle.hpp"

namespace aerograsp {

/// Gains of the geometric controller. The defaults suit the default vehicle: position
/// loop at ~7.7 rad/s with damping 0.9, roll/pitch loop at ~26 rad/s with damping 1.3
/// (over three times the position loop, and well damped over a 20 ms motor lag), yaw at
/// ~11 rad/s; GeometricControllerGains::
/// for_vehicle rescales them by mass and inertia so that other vehicles keep the same
/// closed-loop dynamics. Chosen by sweeping gains on paper example (a) with 5 % mass
/// error, 20 ms motor lag and sensor noise, and on the recovery from a 30 deg tilt.
struct GeometricControllerGains {
    Eigen::Vector3d position{60.0, 60.0, 60.0};        ///< k_x, N/m
    Eigen::Vector3d velocity{14.0, 14.0, 14.0};        ///< k_v, N s/m
    Eigen::Vector3d attitude{8.0, 8.0, 2.9};           ///< k_R, N m/rad
    Eigen::Vector3d angular_rate{0.80, 0.80, 0.40};    ///< k_Omega, N m s/rad
    /// k_I, N/(m s): integral action on the position error (a geometric PID, as in Goodarzi,
    /// Lee and Lee 2013), which removes the offset a mass error leaves. >= 0.
    Eigen::Vector3d position_integral{10.0, 10.0, 10.0};
    /// |integral of e_x| is clamped to this (m s) so that saturation cannot wind it up.
    double integral_limit = 0.5;
    /// Throws InvalidParameter ("controller.<name>") unless every gain is finite and > 0
    /// (position_integral >= 0).
    void validate() const;
    /// The default gains rescaled from the default vehicle to `vehicle` (mass and inertia).
    static GeometricControllerGains for_vehicle(const VehicleParams& vehicle);
};

/// Output of one controller evaluation.
struct ControlOutput {
    double thrust = 0.0;                                         ///< u1, N (before saturation)
    Eigen::Vector3d torque = Eigen::Vector3d::Zero();            ///< (u2, u3, u4), N m (before saturation)
    Eigen::Vector4d rotor_speeds = Eigen::Vector4d::Zero();      ///< allocation, clamped to [w_min, w_max]
    bool saturated = false;                                      ///< true when the clamp changed a rotor speed
    Eigen::Matrix3d desired_attitude = Eigen::Matrix3d::Identity();  ///< R_d
    Eigen::Vector3d position_error = Eigen::Vector3d::Zero();    ///< e_x = r - r_d, m
    Eigen::Vector3d attitude_error = Eigen::Vector3d::Zero();    ///< e_R, rad
};

/// The controller. `vehicle` is the model the controller believes in (it may differ from
/// the simulated one); the reference is a flat state (r up to snap, psi up to psi''),
/// whose flatness map supplies the feed-forward body rates and angular acceleration.
class GeometricController {
public:
    explicit GeometricController(const VehicleParams& vehicle,
                                 const GeometricControllerGains& gains = GeometricControllerGains{});

    /// Thrust and torques that track `reference` from the measured `state`, given the
    /// running integral of the position error (m s; zero for the plain controller of Lee
    /// et al.). The caller owns that integral: see integrate_position_error.
    ControlOutput compute(const RigidBodyState& state, const FlatState& reference,
                          const Eigen::Vector3d& position_error_integral = Eigen::Vector3d::Zero()) const;

    /// The integral advanced by dt (s) with the error e_x = r - r_d, clamped per axis to
    /// gains().integral_limit (anti-windup).
    Eigen::Vector3d integrate_position_error(const Eigen::Vector3d& integral, const Eigen::Vector3d& position_error,
                                             double dt) const;

    const VehicleParams& vehicle() const { return vehicle_; }
    const GeometricControllerGains& gains() const { return gains_; }

private:
    VehicleParams vehicle_;
    GeometricControllerGains gains_;
};

}  // namespace aerograsp
