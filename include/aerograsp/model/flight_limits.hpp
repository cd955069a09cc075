// The flight envelope a plan must stay inside (issue 10): the ground and a geofence for the
// position, bounds on speed, tilt, acceleration, body rate and jerk for the motion.
//
// They describe the vehicle (what its autopilot accepts: ArduPilot's ANGLE_MAX, PX4's
// MPC_TILTMAX_AIR, ...) and its environment (the ground, a geofence), so a problem carries
// them next to its vehicle (GraspProblem::limits), and a vehicle preset may carry the
// envelope of the autopilot it is flown with (vehicle_presets.hpp).
//
// "Off" is spelled +infinity (and -infinity for a geofence minimum): every bound is then
// an ordinary comparison, and a partial geofence (only a ceiling, say) needs no extra flag.
// The ground is the one limit that is on by default: a plan that goes underground is a bug.
#pragma once

#include <limits>
#include <string>

#include <Eigen/Dense>

namespace aerograsp {

/// Default FlightLimits::ground_clearance, m. The vehicle's centre O_B must stay this far
/// above the ground, because the vehicle is not a point: the default vehicle's rotor tips
/// are about l + r_prop ~ 0.35 m from its centre, so at the 30 deg tilt that ArduPilot
/// allows by default (ANGLE_MAX) they hang ~0.18 m below it, and a landed quadrotor of this
/// size stands with its centre ~0.1-0.2 m above the ground on its landing gear. 0.2 m keeps
/// the frame and props clear in those attitudes; the gripper point has its own check (it
/// keeps above the ground itself, except during the closure, where it is at the target).
constexpr double kDefaultGroundClearance = 0.2;

/// How far below the ground (m) a target may be and still count as resting on it: a
/// ground-transported object sits at z = ground, and the estimates of such a target that
/// re-planning passes in scatter by millimetres.
constexpr double kTargetOnGroundTolerance = 0.01;

/// The flight envelope (SI units, radians). Every bound except the ground is off
/// (infinite) by default.
struct FlightLimits {
    static constexpr double kOff = std::numeric_limits<double>::infinity();

    double ground = 0.0;  ///< m, height of the ground plane z = ground in W (finite: always on)
    /// m, >= 0: O_B keeps z >= ground + ground_clearance; the gripper point O_G keeps
    /// z >= ground outside the closure (during it, O_G is at the target).
    double ground_clearance = kDefaultGroundClearance;
    /// m, box O_B stays inside, per axis; -inf / +inf on an axis: no bound on that side.
    Eigen::Vector3d geofence_min = Eigen::Vector3d::Constant(-kOff);
    Eigen::Vector3d geofence_max = Eigen::Vector3d::Constant(kOff);
    double max_speed = kOff;                       ///< m/s, |r'|
    double max_tilt = kOff;                        ///< rad, angle between z_B and e3, in (0, pi]
    double max_horizontal_acceleration = kOff;     ///< m/s^2, |(r''_x, r''_y)|
    double max_vertical_acceleration_up = kOff;    ///< m/s^2, r''_z <= this
    double max_vertical_acceleration_down = kOff;  ///< m/s^2, -r''_z <= this
    double max_body_rate = kOff;                   ///< rad/s, |omega|
    double max_jerk = kOff;                        ///< m/s^3, |r'''|
    /// s, >= 0 (0: off): the calm approach. Over the last approach_duration of every transfer
    /// into a closure (the transfer in, and in a mission the transfer into each task), the
    /// two bounds below hold as well: a plan that reaches the target's motion this long before
    /// the gripper closes leaves a tracking autopilot that long to settle onto it
    /// (docs/flight-envelope.md, "The calm approach").
    double approach_duration = 0.0;
    double approach_max_acceleration = kOff;       ///< m/s^2, |r''| over the approach
    double approach_max_jerk = kOff;               ///< m/s^3, |r'''| over the approach

    /// Throws InvalidParameter naming the field ("limits.max_tilt", ...) unless ground and
    /// ground_clearance are finite with clearance >= 0, every bound is > 0 (or +inf), the
    /// geofence has min < max on every axis with ground + clearance below its z maximum,
    /// max_tilt <= pi, approach_duration finite and >= 0, and the approach's bounds set
    /// exactly when its duration is > 0 (at least one of them).
    void validate() const;

    /// Whether any bound beyond the ground and the geofence is set (speed, tilt, ..., the approach).
    bool limits_motion() const;
    /// Whether the calm approach is on (a duration > 0 with a bound).
    bool has_approach() const;
    /// Whether the geofence bounds any axis.
    bool has_geofence() const;
    /// Lowest admissible height of O_B, m: ground + ground_clearance.
    double lowest_body_height() const { return ground + ground_clearance; }
};

}  // namespace aerograsp
