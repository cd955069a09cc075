// Geometric tracking controller on SE(3) (Lee, Leok and McClamroch, CDC 2010), written
// for the z-up world frame of docs/conventions.md, with flatness feed-forward.
#pragma once

#include <Eigen/Dense>

#include <optional>

#include "aerograsp/model/flatness.hpp"
#include "aerograsp/model/vehicle.hpp"
#include "aerograsp/simulation/allocation.hpp"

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

/// What the controller does beyond the gains: how it allocates at the rotor limits, whether
/// its integral stops there, and the feed-forward of what the plan's model leaves out.
struct ControllerOptions {
    /// How a wrench the rotors cannot produce is brought within [w_min, w_max].
    AllocationMode allocation = AllocationMode::Prioritized;
    /// Conditional integration: the position-error integral is held while the allocation
    /// had to give up collective thrust or roll/pitch torque (the loop does not get what it
    /// asks for, so integrating the error there only winds the integral up).
    bool anti_windup = true;
    /// Linear rotor-drag coefficients (d_x, d_y, d_z), 1/s, that the feed-forward assumes:
    /// a drag acceleration -R diag(d) R^T v (Faessler et al., RA-L 2018). Zero: none.
    Eigen::Vector3d drag = Eigen::Vector3d::Zero();
    /// s: the rotors' first-order time constant the feed-forward assumes. > 0: the
    /// feed-forward wrench leads the plan by this time (the reference `ahead` of compute).
    double motor_time_constant = 0.0;
    /// Throws InvalidParameter ("controller.<name>") on a non-finite or negative value.
    void validate() const;
};

/// Output of one controller evaluation.
struct ControlOutput {
    double thrust = 0.0;                                         ///< u1, N (before saturation)
    Eigen::Vector3d torque = Eigen::Vector3d::Zero();            ///< (u2, u3, u4), N m (before saturation)
    Eigen::Vector4d rotor_speeds = Eigen::Vector4d::Zero();      ///< allocation, within [w_min, w_max]
    bool saturated = false;            ///< the wrench asked for left [w_min, w_max] (allocate_wrench)
    bool thrust_limited = false;       ///< the allocation changed the collective thrust
    bool attitude_limited = false;     ///< the allocation scaled the roll/pitch torque down
    bool yaw_limited = false;          ///< the allocation scaled the yaw torque down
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
                                 const GeometricControllerGains& gains = GeometricControllerGains{},
                                 const ControllerOptions& options = ControllerOptions{});

    /// Thrust and torques that track `reference` from the measured `state`, given the
    /// running integral of the position error (m s; zero for the plain controller of Lee
    /// et al.). The caller owns that integral: see integrate_position_error. `ahead` is
    /// the reference at t + options().motor_time_constant (used only when that is > 0; the
    /// caller has the plan): the feed-forward wrench then leads by the difference of the
    /// two, so that lagging rotors produce the planned wrench on time.
    ControlOutput compute(const RigidBodyState& state, const FlatState& reference,
                          const Eigen::Vector3d& position_error_integral = Eigen::Vector3d::Zero(),
                          const std::optional<FlatState>& ahead = std::nullopt) const;

    /// The integral advanced by dt (s) with the error e_x = r - r_d, clamped per axis to
    /// gains().integral_limit (anti-windup).
    Eigen::Vector3d integrate_position_error(const Eigen::Vector3d& integral, const Eigen::Vector3d& position_error,
                                             double dt) const;
    /// The same, held unchanged after an output `last` whose allocation gave up thrust or
    /// roll/pitch torque when options().anti_windup is on (conditional integration).
    Eigen::Vector3d integrate_position_error(const Eigen::Vector3d& integral, const Eigen::Vector3d& position_error,
                                             double dt, const ControlOutput& last) const;

    const VehicleParams& vehicle() const { return vehicle_; }
    const GeometricControllerGains& gains() const { return gains_; }
    const ControllerOptions& options() const { return options_; }

private:
    VehicleParams vehicle_;
    GeometricControllerGains gains_;
    ControllerOptions options_;
};

}  // namespace aerograsp
