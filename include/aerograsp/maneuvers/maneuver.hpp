// Gripper-closure maneuvers (Sec. III): the common interface of Class I and Class II.
//
// During a maneuver O_G coincides with the target O_T, which moves at constant velocity,
// so O_B stays on the sphere of radius rho around O_T: O_B = O_T + rho s(zeta, xi) with
// s = (sin xi cos zeta, sin xi sin zeta, cos xi) (docs/conventions.md).
#pragma once

#include <memory>
#include <string>

#include <Eigen/Dense>

#include "aerograsp/model/flatness.hpp"
#include "aerograsp/model/gripper.hpp"
#include "aerograsp/model/vehicle.hpp"

namespace aerograsp {

/// Target motion during the grasp: O_T(t) = position + velocity (t - t_g).
struct TargetMotion {
    Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< m, O_T at the grasp start t_g
    Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< m/s, constant
};

/// The three cases of Algorithm 1.
enum class ManeuverKind {
    HorizontalCCW,  ///< Class I, Omega >= 0 ("horizontal_ccw")
    HorizontalCW,   ///< Class I, Omega < 0 ("horizontal_cw")
    Vertical,       ///< Class II ("vertical")
};

/// Scenario-file name of a maneuver kind, and back (InvalidParameter on an unknown name).
std::string to_string(ManeuverKind kind);
ManeuverKind maneuver_kind_from_string(const std::string& name);

/// Inputs that the paper gives in closed form for a maneuver.
struct ManeuverInputs {
    double thrust = 0.0;                                     ///< u1, N: eq. (9) or Sec. III-B
    Eigen::Vector3d torque = Eigen::Vector3d::Zero();        ///< (u2, u3, u4), N m: eq. (11) / (14), general inertia
    Eigen::Vector4d rotor_speeds = Eigen::Vector4d::Zero();  ///< rad/s, eq. (12) / (15) (signed as in signed_sqrt)
};

/// A gripper-closure maneuver over [start_time, start_time + duration].
class GraspManeuver {
public:
    virtual ~GraspManeuver() = default;

    virtual ManeuverKind kind() const = 0;
    double start_time() const { return start_time_; }  ///< t_g, s
    double duration() const { return duration_; }      ///< T_g, s
    double end_time() const { return start_time_ + duration_; }
    const TargetMotion& target() const { return target_; }

    /// Flat outputs of the body with derivatives up to snap at time t (throws
    /// InvalidParameter "t" outside [t_g, t_g + T_g], up to 1e-9 s).
    virtual FlatState flat_state(double t) const = 0;
    /// Thrust, torques and rotor speeds from the closed forms of Sec. III.
    virtual ManeuverInputs closed_form_inputs(double t) const = 0;
    /// Attitude R(t) fixed by the grasp geometry.
    virtual Eigen::Matrix3d attitude(double t) const = 0;
    /// Body rates omega(t) in B.
    virtual Eigen::Vector3d body_rates(double t) const = 0;

    /// The end-point flat states: the boundary conditions of the two transfers.
    FlatState start_flat_state() const { return flat_state(start_time_); }
    FlatState end_flat_state() const { return flat_state(end_time()); }

    /// O_T(t).
    Eigen::Vector3d target_position(double t) const;

    /// Minimum and maximum rotor speed over the whole maneuver (rad/s).
    virtual Eigen::Vector2d rotor_speed_range() const = 0;
    /// True when every rotor speed stays in [w_min, w_max] for the whole maneuver.
    bool respects_rotor_bounds() const;

    const VehicleParams& vehicle() const { return vehicle_; }
    const GripperParams& gripper() const { return gripper_; }

protected:
    GraspManeuver(const VehicleParams& vehicle, const GripperParams& gripper, double start_time,
                  double duration, const TargetMotion& target);
    /// Seconds since t_g, after checking t against the window.
    double local_time(double t) const;

    VehicleParams vehicle_;
    GripperParams gripper_;
    double start_time_;
    double duration_;
    TargetMotion target_;
};

/// Attitude that puts the gripper (alpha, beta) on the target for O_B at spherical
/// coordinates (zeta, xi) around O_T: z_B = -sin(xi+beta) e_rho - cos(xi+beta) e3 and
/// R r_G^B = -rho s(zeta, xi). For beta in {0, pi} the rotation about z_B is free and
/// is fixed by `yaw_if_free`.
Eigen::Matrix3d grasp_attitude(const GripperParams& gripper, double zeta, double xi, double yaw_if_free);

}  // namespace aerograsp
