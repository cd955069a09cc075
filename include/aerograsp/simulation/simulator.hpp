// Rigid-body simulation of the quadrotor, eq. (2)-(3), with rotor saturation and the
// imperfections a physical test needs: motor lag, model mismatch, rotor drag, a wind gust.
#pragma once

#include <Eigen/Dense>

#include "aerograsp/model/vehicle.hpp"

namespace aerograsp {

/// A constant force on the body over [start, start + duration] (W frame).
struct WindGust {
    double start = 0.0;                                  ///< s
    double duration = 0.0;                               ///< s (0: no gust)
    Eigen::Vector3d force = Eigen::Vector3d::Zero();     ///< N
};

/// Options of the physical model.
struct SimulatorOptions {
    double motor_time_constant = 0.0;  ///< s, first-order rotor lag (0: none)
    double mass_scale = 1.0;           ///< true mass / nominal mass (model mismatch)
    double inertia_scale = 1.0;        ///< true inertia / nominal inertia
    /// Linear rotor drag (d_x, d_y, d_z), 1/s, >= 0: the drag acceleration -R diag(d) R^T v
    /// of Faessler et al. (RA-L 2018), the body's velocity resisted along each body axis.
    Eigen::Vector3d drag = Eigen::Vector3d::Zero();
    WindGust gust;
    /// Throws InvalidParameter ("simulation.<name>") on non-finite or out-of-range values.
    void validate() const;
};

/// The simulated vehicle: integrates eq. (2)-(3) with classic RK4 (the attitude is
/// re-orthonormalized after every step), rotor speeds saturated to [w_min, w_max] and,
/// when motor_time_constant > 0, lagging behind the commanded speeds.
class QuadrotorSimulator {
public:
    /// `vehicle` is the nominal model; the true mass and inertia are the nominal ones
    /// scaled by the options. The rotors start at `initial_rotor_speeds` (clamped).
    QuadrotorSimulator(const VehicleParams& vehicle, const SimulatorOptions& options, const RigidBodyState& initial,
                       const Eigen::Vector4d& initial_rotor_speeds, double start_time = 0.0);

    /// Advance by dt (s, > 0) holding the rotor-speed command (rad/s; saturated here).
    void step(const Eigen::Vector4d& rotor_speed_command, double dt);

    double time() const { return time_; }                         ///< s
    const RigidBodyState& state() const { return state_; }
    const Eigen::Vector4d& rotor_speeds() const { return rotor_speeds_; }  ///< actual, rad/s
    double mass() const { return true_vehicle_.mass; }            ///< kg, including payload
    /// Adds (or, negative, removes) a point mass at the centre of mass (a grasped payload).
    void add_payload(double mass);
    const VehicleParams& true_vehicle() const { return true_vehicle_; }

private:
    VehicleParams true_vehicle_;
    SimulatorOptions options_;
    RigidBodyState state_;
    Eigen::Vector4d rotor_speeds_;
    double time_;
};

}  // namespace aerograsp
